#include "coop_mapping/ros/sim_common.h"

#include <ros/names.h>
#include <ros/package.h>
#include <tf2/utils.h>

#include <cmath>

namespace coop_mapping {
namespace sim_ros {

std::string robotTypeFromName(const std::string& name) {
  return name.compare(0, 6, "master") == 0 ? "master" : "slave";
}

std::string defaultUrdfPath(const std::string& type) {
  return ros::package::getPath("coop_mapping") + "/config/urdf/odete2_" + type + ".urdf";
}

sim::Pose2 MapAnchor::toMap(const sim::Pose2& w) const {
  const double c = std::cos(origin.theta), s = std::sin(origin.theta);
  const double dx = w.x - origin.x, dy = w.y - origin.y;
  return sim::Pose2{c * dx + s * dy, -s * dx + c * dy, sim::wrapAngle(w.theta - origin.theta)};
}

sim::Pose2 MapAnchor::toWorld(const sim::Pose2& m) const {
  const double c = std::cos(origin.theta), s = std::sin(origin.theta);
  return sim::Pose2{origin.x + c * m.x - s * m.y, origin.y + s * m.x + c * m.y,
                    sim::wrapAngle(m.theta + origin.theta)};
}

bool loadWorld(ros::NodeHandle& pnh, std::shared_ptr<sim::World>* world, MapAnchor* anchor) {
  std::string name, anchor_robot;
  pnh.param<std::string>("world", name, "corridor_30x10");
  pnh.param<std::string>("map_anchor_robot", anchor_robot, "master1");
  std::string err;
  auto w = sim::World::load(name, &err);
  if (!w) {
    ROS_FATAL("%s: cannot load world: %s", pnh.getNamespace().c_str(), err.c_str());
    return false;
  }
  const auto a = w->startPose(anchor_robot);
  if (!a) {
    ROS_FATAL("%s: world %s has no start pose for the map anchor %s", pnh.getNamespace().c_str(),
              name.c_str(), anchor_robot.c_str());
    return false;
  }
  anchor->origin = *a;
  if (w->featureReport().requested) {
    ROS_INFO("%s: world %s: %s", pnh.getNamespace().c_str(), w->name().c_str(),
             w->featureReport().summary().c_str());
  }
  *world = std::make_shared<sim::World>(std::move(*w));
  return true;
}

geometry_msgs::Pose toPoseMsg(const sim::Pose2& p, double z) {
  geometry_msgs::Pose m;
  m.position.x = p.x;
  m.position.y = p.y;
  m.position.z = z;
  m.orientation.z = std::sin(0.5 * p.theta);
  m.orientation.w = std::cos(0.5 * p.theta);
  return m;
}

bool fromPoseMsg(const geometry_msgs::Pose& m, sim::Pose2* p) {
  const auto& q = m.orientation;
  if (!std::isfinite(m.position.x) || !std::isfinite(m.position.y) || !std::isfinite(q.x) ||
      !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) {
    return false;
  }
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (n < 1e-9) return false;
  p->x = m.position.x;
  p->y = m.position.y;
  p->theta = tf2::getYaw(q);
  return true;
}

bool OtherRobots::init(ros::NodeHandle& nh, ros::NodeHandle& pnh, const MapAnchor& anchor,
                       const std::string& self) {
  anchor_ = anchor;
  std::vector<std::string> names;
  node_name_ = pnh.getNamespace();
  pnh.param("other_robots", names, std::vector<std::string>{});
  for (const std::string type : {"master", "slave"}) {
    std::string path;
    pnh.param<std::string>(type + "_urdf", path, defaultUrdfPath(type));
    std::string err;
    auto s = sim::RobotShape::fromUrdfFile(path, &err);
    if (!s) {
      ROS_FATAL("%s: %s", pnh.getNamespace().c_str(), err.c_str());
      return false;
    }
    shape_by_type_[type] = *s;
  }
  const std::string parent = ros::names::parentNamespace(nh.getNamespace());
  for (const auto& n : names) {
    if (n == self || n.empty()) continue;
    const size_t i = names_.size();
    names_.push_back(n);
    shapes_.push_back(&shape_by_type_[robotTypeFromName(n)]);
    known_.push_back(false);
    poses_.emplace_back();
    const std::string topic =
        ros::names::append(ros::names::append(parent, n), "ground_truth/pose");
    subs_.push_back(nh.subscribe<geometry_msgs::PoseStamped>(
        topic, 5, [this, i](const geometry_msgs::PoseStamped::ConstPtr& m) { onPose(i, m); }));
  }
  return true;
}

void OtherRobots::onPose(size_t i, const geometry_msgs::PoseStamped::ConstPtr& msg) {
  sim::Pose2 p;
  if (!fromPoseMsg(msg->pose, &p)) {
    ROS_WARN_THROTTLE(5.0, "%s: ignoring non-finite ground_truth/pose of %s", node_name_.c_str(),
                      names_[i].c_str());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  poses_[i] = anchor_.toWorld(p);
  known_[i] = true;
}

std::vector<sim::Primitive> OtherRobots::primitives() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<sim::Primitive> out;
  for (size_t i = 0; i < names_.size(); ++i) {
    if (known_[i]) shapes_[i]->appendPlaced(poses_[i], static_cast<int>(i), &out);
  }
  return out;
}

std::vector<std::pair<Eigen::Vector2d, double>> OtherRobots::discs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::pair<Eigen::Vector2d, double>> out;
  for (size_t i = 0; i < names_.size(); ++i) {
    if (known_[i])
      out.emplace_back(shapes_[i]->collisionCentre(poses_[i]), shapes_[i]->collision_radius);
  }
  return out;
}

bool OtherRobots::pose(const std::string& name, sim::Pose2* p) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name && known_[i]) {
      *p = poses_[i];
      return true;
    }
  }
  return false;
}

}  // namespace sim_ros
}  // namespace coop_mapping
