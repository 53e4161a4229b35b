// Negotiation messages <-> Position (Table 5.2 ids) and Task.msg -> AllocTask, including the
// malformed inputs the node must reject.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coop_mapping/ros/allocation_conversions.h"
#include "coop_mapping/ros/exploration_conversions.h"  // toPathMsg

using namespace coop_mapping;
namespace a = coop_mapping::allocation;

TEST(AllocationConversions, ReserveDoneAckRoundTrip) {
  for (auto type : {a::AllocationMessage::Type::RESERVE, a::AllocationMessage::Type::DONE,
                    a::AllocationMessage::Type::ACK, a::AllocationMessage::Type::HANDOVER}) {
    a::AllocationMessage m;
    m.type = type;
    m.from = "slave2";
    m.to = "slave1";
    m.seq = 77;
    m.epoch =
        type == a::AllocationMessage::Type::RESERVE || type == a::AllocationMessage::Type::HANDOVER
            ? 3
            : 0;
    if (type == a::AllocationMessage::Type::HANDOVER) m.assignee = "slave3";
    m.position = {1.5, -2.0};
    if (type != a::AllocationMessage::Type::ACK) m.task_ids = {4, 9};
    protocol::PositionId id;
    const Position p = toPosition(m, &id);
    EXPECT_EQ(id, type == a::AllocationMessage::Type::ACK
                      ? protocol::PositionId::MASTER_DESTINATION
                      : protocol::PositionId::SLAVE_DESTINATION);
    std::string err;
    const auto back = fromPosition("slave2", "slave1", id, p, &err);
    ASSERT_TRUE(back.has_value()) << err;
    EXPECT_EQ(back->type, m.type);
    EXPECT_EQ(back->seq, 77u);
    EXPECT_EQ(back->epoch, m.epoch);
    EXPECT_EQ(back->task_ids, m.task_ids);
    EXPECT_DOUBLE_EQ(back->position.x, 1.5);
    EXPECT_EQ(back->from, "slave2");
    EXPECT_EQ(back->to, "slave1");
    EXPECT_EQ(back->assignee, m.assignee);
  }
}

TEST(AllocationConversions, MalformedReservationsAreRejected) {
  std::string err;
  Position p;
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, p, &err));
  EXPECT_NE(err.find("without tasks"), std::string::npos);
  Task t;
  t.id = 1;
  t.state = Task::STATE_OPEN;
  p.tasks.push_back(t);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, p, &err));
  EXPECT_NE(err.find("state"), std::string::npos);
  p.tasks[0].state = Task::STATE_RESERVED;
  t.state = Task::STATE_DONE;
  p.tasks.push_back(t);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, p, &err));
  EXPECT_NE(err.find("mixes"), std::string::npos);
  // A handover must name its assignee, the same one for every task.
  Position h;
  Task ht;
  ht.id = 3;
  ht.state = Task::STATE_ASSIGNED;
  h.tasks.push_back(ht);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, h, &err));
  EXPECT_NE(err.find("assignee"), std::string::npos);
  h.tasks[0].assigned_slave = "s1";
  ht.assigned_slave = "s3";
  h.tasks.push_back(ht);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, h, &err));
  EXPECT_NE(err.find("mixes"), std::string::npos);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SCANNING, p, &err));
  EXPECT_NE(err.find("position id 3"), std::string::npos);
}

TEST(AllocationConversions, TaskToAllocTask) {
  Task t;
  t.id = 12;
  t.place.x = 3.0;
  t.place.y = 4.0;
  t.group = 2;
  t.detection_time = ros::Time(17, 500000000);
  const auto at = toAllocTask(t);
  ASSERT_TRUE(at.has_value());
  EXPECT_EQ(at->id, 12u);
  EXPECT_EQ(at->group, 2u);
  EXPECT_DOUBLE_EQ(at->detection_time, 17.5);
  EXPECT_DOUBLE_EQ(at->place.y, 4.0);
  t.place.x = std::nan("");
  EXPECT_FALSE(toAllocTask(t).has_value());
}

TEST(AllocationConversions, PlanarPoseRefusesBadPoses) {
  geometry_msgs::Pose p;
  p.position.x = 2.0;
  p.position.y = -1.0;
  p.orientation.z = std::sin(0.5 * 1.2);
  p.orientation.w = std::cos(0.5 * 1.2);
  std::string err;
  const auto ok = planarPose(p, &err);
  ASSERT_TRUE(ok.has_value()) << err;
  EXPECT_DOUBLE_EQ((*ok)[0], 2.0);
  EXPECT_NEAR((*ok)[2], 1.2, 1e-12);
  geometry_msgs::Pose nan = p;
  nan.position.y = std::nan("");
  EXPECT_FALSE(planarPose(nan, &err).has_value());
  EXPECT_NE(err.find("non-finite"), std::string::npos) << err;
  geometry_msgs::Pose zero = p;
  zero.orientation = geometry_msgs::Quaternion();
  zero.orientation.w = 0.0;
  EXPECT_FALSE(planarPose(zero, &err).has_value());
  EXPECT_NE(err.find("quaternion"), std::string::npos) << err;
}

TEST(AllocationConversions, SensorPoseInMapComposesTheMount) {
  // Base at (1, 2) facing +y; the RoSi frame 0.3 m ahead and 0.6 m up, rotated 10 deg in yaw.
  geometry_msgs::Transform mount;
  mount.translation.x = 0.3;
  mount.translation.z = 0.6;
  mount.rotation.z = std::sin(0.5 * 0.1745);
  mount.rotation.w = std::cos(0.5 * 0.1745);
  const auto s = sensorPoseInMap({1.0, 2.0, M_PI / 2}, mount);
  EXPECT_NEAR(s.position.x, 1.0, 1e-12);
  EXPECT_NEAR(s.position.y, 2.3, 1e-12);
  EXPECT_NEAR(s.position.z, 0.6, 1e-12);
  const auto yaw = planarPose(s);
  ASSERT_TRUE(yaw.has_value());
  EXPECT_NEAR((*yaw)[2], M_PI / 2 + 0.1745, 1e-9);
  // Identity mount: the base pose itself.
  geometry_msgs::Transform id;
  id.rotation.w = 1.0;
  const auto b = sensorPoseInMap({-3.0, 0.5, -2.0}, id);
  EXPECT_NEAR(b.position.x, -3.0, 1e-12);
  EXPECT_NEAR((*planarPose(b))[2], -2.0, 1e-12);
}

TEST(AllocationConversions, TaskToExecTaskAndAck) {
  Task t;
  t.id = 12;
  t.place.x = 1.5;
  t.place.y = -2.0;
  t.place.theta = 0.7;
  t.group = 3;
  t.detection_time = ros::Time(42.5);
  t.assigned_slave = "slave2";
  t.master = "master2";
  t.state = Task::STATE_ASSIGNED;
  const a::ExecTask e = toExecTask(t);
  EXPECT_EQ(e.id, 12u);
  EXPECT_DOUBLE_EQ(e.place.x, 1.5);
  EXPECT_DOUBLE_EQ(e.place.y, -2.0);
  EXPECT_DOUBLE_EQ(e.heading, 0.7);
  EXPECT_EQ(e.group, 3u);
  EXPECT_DOUBLE_EQ(e.detection_time, 42.5);
  EXPECT_EQ(e.assigned_slave, "slave2");
  EXPECT_EQ(e.master, "master2");
  EXPECT_EQ(e.state, a::ExecTask::State::OPEN);
  t.state = Task::STATE_DONE;
  EXPECT_EQ(toExecTask(t).state, a::ExecTask::State::DONE);
  t.state = Task::STATE_FAILED;
  EXPECT_EQ(toExecTask(t).state, a::ExecTask::State::FAILED);

  a::ExecAck ack;
  ack.task = 12;
  ack.done = false;
  ack.position = {3.0, 4.0};
  const Position p = toAckPosition(ack, t, "slave1", "map", ros::Time(7.0));
  EXPECT_EQ(p.header.frame_id, "map");
  EXPECT_DOUBLE_EQ(p.header.stamp.toSec(), 7.0);
  EXPECT_DOUBLE_EQ(p.pose.x, 3.0);
  EXPECT_DOUBLE_EQ(p.pose.y, 4.0);
  ASSERT_EQ(p.tasks.size(), 1u);
  EXPECT_EQ(p.tasks[0].id, 12u);
  EXPECT_EQ(p.tasks[0].assigned_slave, "slave1");
  EXPECT_EQ(p.tasks[0].state, Task::STATE_FAILED);
  EXPECT_EQ(p.tasks[0].master, "master2");  // the rest of the master's message kept
  ack.done = true;
  EXPECT_EQ(toAckPosition(ack, Task(), "slave1", "map", ros::Time(7.0)).tasks[0].state,
            Task::STATE_DONE);
}

TEST(AllocationConversions, PathStatusAndLaserObstacles) {
  const nav_msgs::Path path =
      exploration_ros::toPathMsg({{1.0, 2.0}, {3.0, 4.0}}, "map", ros::Time(5.0));
  ASSERT_EQ(path.poses.size(), 2u);
  EXPECT_EQ(path.header.frame_id, "map");
  EXPECT_EQ(path.poses[1].header.frame_id, "map");
  EXPECT_DOUBLE_EQ(path.poses[1].pose.position.x, 3.0);
  EXPECT_DOUBLE_EQ(path.poses[1].pose.orientation.w, 1.0);

  a::ExecStatus st;
  st.state = a::ExecState::SCANNING;
  st.current_task = 4;
  st.tasks_done = 2;
  st.tasks_total = 5;
  st.detail = "scanning; handed over 0, received 0, retries 0";
  const RobotStatus s = toStatusMsg(st, "slave3");
  EXPECT_EQ(s.robot, "slave3");
  EXPECT_EQ(s.role, RobotStatus::ROLE_SLAVE);
  EXPECT_EQ(s.state, RobotStatus::STATE_SCANNING);
  EXPECT_EQ(s.current_task, 4u);
  EXPECT_EQ(s.tasks_done, 2u);
  EXPECT_EQ(s.tasks_total, 5u);
  EXPECT_EQ(s.detail, st.detail);
  st.state = a::ExecState::DONE;
  EXPECT_EQ(toStatusMsg(st, "slave3").state, RobotStatus::STATE_DONE);

  sensor_msgs::LaserScan scan;
  scan.angle_min = -M_PI / 2;
  scan.angle_increment = M_PI / 2;
  scan.range_min = 0.1f;
  scan.range_max = 8.0f;
  scan.ranges = {1.0f, std::numeric_limits<float>::quiet_NaN(), 2.0f, 8.0f, 0.05f};
  const auto obs = laserObstacles(scan, 0.2);  // float angles: 1e-5 m
  ASSERT_EQ(obs.size(), 2u);                   // NaN, max range and below min range skipped
  EXPECT_NEAR(obs[0].x, 0.2, 1e-5);
  EXPECT_NEAR(obs[0].y, -1.0, 1e-5);
  EXPECT_NEAR(obs[1].x, 0.2, 1e-5);
  EXPECT_NEAR(obs[1].y, 2.0, 1e-5);
}
