#include "coop_mapping/ros/robot_description_publisher.h"

#include <geometry_msgs/TransformStamped.h>

#include <algorithm>
#include <vector>

#include "coop_mapping/ros/static_tf.h"

namespace coop_mapping {

RobotDescriptionPublisher::RobotDescriptionPublisher(ros::NodeHandle nh, ros::NodeHandle pnh) {
  std::string xml, file, error;
  pnh.param<std::string>("urdf_file", file, "");
  std::optional<RobotModel> model;
  if (!file.empty()) {
    model = RobotModel::fromFile(file, &error);
  } else if (nh.getParam("robot_description", xml)) {
    model = RobotModel::fromXml(xml, &error);
  } else {
    error = "neither ~urdf_file nor robot_description is set";
  }
  if (!model) {
    ROS_ERROR("robot_description_publisher: %s", error.c_str());
    return;
  }
  std::string prefix;
  pnh.param<std::string>("frame_prefix", prefix, robotNameFromNamespace(nh.getNamespace()));
  std::vector<std::string> skip;
  pnh.param("skip_joints", skip, std::vector<std::string>{});

  std::vector<geometry_msgs::TransformStamped> out;
  const ros::Time now = ros::Time::now();
  for (const auto& j : model->joints()) {
    if (std::find(skip.begin(), skip.end(), j.joint) != skip.end()) continue;
    geometry_msgs::TransformStamped t;
    t.header.stamp = now;
    t.header.frame_id = prefixedFrame(prefix, j.parent);
    t.child_frame_id = prefixedFrame(prefix, j.child);
    const Eigen::Vector3d p = j.transform.translation();
    const Eigen::Quaterniond q(j.transform.rotation());
    t.transform.translation.x = p.x();
    t.transform.translation.y = p.y();
    t.transform.translation.z = p.z();
    t.transform.rotation.x = q.x();
    t.transform.rotation.y = q.y();
    t.transform.rotation.z = q.z();
    t.transform.rotation.w = q.w();
    out.push_back(t);
  }
  sendStaticTransforms(out);  // the process' one /tf_static publisher (nodelets)
  ROS_INFO("robot_description_publisher: %s with %zu frames under prefix '%s'",
           model->name().c_str(), out.size(), prefix.c_str());
  ok_ = true;
}

}  // namespace coop_mapping
