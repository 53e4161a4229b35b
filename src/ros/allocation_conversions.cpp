#include "coop_mapping/ros/allocation_conversions.h"

#include <tf2/utils.h>

#include <Eigen/Geometry>
#include <cmath>

namespace coop_mapping {
namespace a = allocation;

std::optional<a::AllocTask> toAllocTask(const Task& task) {
  if (!std::isfinite(task.place.x) || !std::isfinite(task.place.y)) return std::nullopt;
  a::AllocTask t;
  t.id = task.id;
  t.place = {task.place.x, task.place.y};
  t.group = task.group;
  t.detection_time = task.detection_time.toSec();
  return t;
}

a::ExecTask toExecTask(const Task& task) {
  a::ExecTask e;
  e.id = task.id;
  e.place = {task.place.x, task.place.y};
  e.heading = task.place.theta;
  e.group = task.group;
  e.detection_time = task.detection_time.toSec();
  e.assigned_slave = task.assigned_slave;
  e.master = task.master;
  e.state = task.state == Task::STATE_DONE     ? a::ExecTask::State::DONE
            : task.state == Task::STATE_FAILED ? a::ExecTask::State::FAILED
                                               : a::ExecTask::State::OPEN;
  return e;
}

Position toAckPosition(const a::ExecAck& ack, Task task, const std::string& self,
                       const std::string& frame, const ros::Time& stamp) {
  Position p;
  p.header.stamp = stamp;
  p.header.frame_id = frame;
  p.pose.x = ack.position.x;
  p.pose.y = ack.position.y;
  task.id = ack.task;
  task.assigned_slave = self;
  task.state = ack.done ? Task::STATE_DONE : Task::STATE_FAILED;
  p.tasks.push_back(task);
  return p;
}

RobotStatus toStatusMsg(const a::ExecStatus& status, const std::string& robot) {
  RobotStatus s;
  s.robot = robot;
  s.role = RobotStatus::ROLE_SLAVE;
  switch (status.state) {
    case a::ExecState::IDLE:
      s.state = RobotStatus::STATE_IDLE;
      break;
    case a::ExecState::NAVIGATING:
      s.state = RobotStatus::STATE_NAVIGATING;
      break;
    case a::ExecState::SCANNING:
      s.state = RobotStatus::STATE_SCANNING;
      break;
    case a::ExecState::DONE:
      s.state = RobotStatus::STATE_DONE;
      break;
  }
  s.current_task = status.current_task;
  s.tasks_done = status.tasks_done;
  s.tasks_total = status.tasks_total;
  s.detail = status.detail;
  return s;
}

std::vector<exploration::Point2D> laserObstacles(const sensor_msgs::LaserScan& scan,
                                                 double offset_x) {
  std::vector<exploration::Point2D> out;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min || r >= scan.range_max) continue;
    const double ang = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    out.push_back({offset_x + r * std::cos(ang), r * std::sin(ang)});
  }
  return out;
}

Position toPosition(const a::AllocationMessage& m, protocol::PositionId* id) {
  Position p;
  p.header.seq = static_cast<uint32_t>(m.seq);
  p.header.frame_id = "map";
  p.pose.x = m.position.x;
  p.pose.y = m.position.y;
  if (m.type == a::AllocationMessage::Type::ACK) {
    *id = protocol::PositionId::MASTER_DESTINATION;
    return p;
  }
  *id = protocol::PositionId::SLAVE_DESTINATION;
  for (uint32_t tid : m.task_ids) {
    Task t;
    t.id = tid;
    t.epoch = m.epoch;
    if (m.type == a::AllocationMessage::Type::HANDOVER) {
      t.assigned_slave = m.assignee;
      t.state = Task::STATE_ASSIGNED;
    } else {
      t.assigned_slave = m.from;
      t.state =
          m.type == a::AllocationMessage::Type::DONE ? Task::STATE_DONE : Task::STATE_RESERVED;
    }
    p.tasks.push_back(t);
  }
  return p;
}

std::optional<a::AllocationMessage> fromPosition(const std::string& source, const std::string& self,
                                                 protocol::PositionId id, const Position& p,
                                                 std::string* error) {
  a::AllocationMessage m;
  m.from = source;
  m.to = self;
  m.seq = p.header.seq;
  m.position = {p.pose.x, p.pose.y};
  if (id == protocol::PositionId::MASTER_DESTINATION) {
    m.type = a::AllocationMessage::Type::ACK;
    return m;
  }
  if (id != protocol::PositionId::SLAVE_DESTINATION) {
    if (error)
      *error = "position id " + std::to_string(static_cast<int>(id)) +
               " is not a reservation or acknowledgement";
    return std::nullopt;
  }
  if (p.tasks.empty()) {
    if (error) *error = "reservation without tasks";
    return std::nullopt;
  }
  const uint8_t state = p.tasks.front().state;
  if (state != Task::STATE_RESERVED && state != Task::STATE_DONE && state != Task::STATE_ASSIGNED) {
    if (error) *error = "reservation with task state " + std::to_string(state);
    return std::nullopt;
  }
  m.type = state == Task::STATE_DONE       ? a::AllocationMessage::Type::DONE
           : state == Task::STATE_ASSIGNED ? a::AllocationMessage::Type::HANDOVER
                                           : a::AllocationMessage::Type::RESERVE;
  m.epoch = p.tasks.front().epoch;
  if (m.type == a::AllocationMessage::Type::HANDOVER) {
    m.assignee = p.tasks.front().assigned_slave;
    if (m.assignee.empty()) {
      if (error) *error = "handover without an assignee";
      return std::nullopt;
    }
  }
  for (const Task& t : p.tasks) {
    if (t.state != state || t.epoch != m.epoch ||
        (m.type == a::AllocationMessage::Type::HANDOVER && t.assigned_slave != m.assignee)) {
      if (error) *error = "reservation mixes task states, epochs or assignees";
      return std::nullopt;
    }
    m.task_ids.push_back(t.id);
  }
  return m;
}

std::optional<std::array<double, 3>> planarPose(const geometry_msgs::Pose& pose,
                                                std::string* error) {
  const auto& q = pose.orientation;
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!std::isfinite(pose.position.x) || !std::isfinite(pose.position.y) || !std::isfinite(n)) {
    if (error) *error = "non-finite pose";
    return std::nullopt;
  }
  if (!(n > 0.5 && n < 1.5)) {
    if (error) *error = "quaternion of norm " + std::to_string(n) + " is not a rotation";
    return std::nullopt;
  }
  const double yaw = tf2::getYaw(q);
  return std::array<double, 3>{pose.position.x, pose.position.y, yaw};
}

geometry_msgs::Pose sensorPoseInMap(const std::array<double, 3>& base_in_map,
                                    const geometry_msgs::Transform& base_to_sensor) {
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(base_in_map[0], base_in_map[1], 0.0);
  base.linear() = Eigen::AngleAxisd(base_in_map[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto& r = base_to_sensor.rotation;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(base_to_sensor.translation.x, base_to_sensor.translation.y,
                                        base_to_sensor.translation.z);
  mount.linear() = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
  const Eigen::Isometry3d s = base * mount;
  const Eigen::Quaterniond q(s.linear());
  geometry_msgs::Pose out;
  out.position.x = s.translation().x();
  out.position.y = s.translation().y();
  out.position.z = s.translation().z();
  out.orientation.x = q.x();
  out.orientation.y = q.y();
  out.orientation.z = q.z();
  out.orientation.w = q.w();
  return out;
}

}  // namespace coop_mapping
