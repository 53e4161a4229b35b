// Every C++ node of a run as a nodelet (launch/*.launch manager:=/coop_nodelets): the same node
// classes the executables construct, given the nodelet's node handles (its namespace and
// remappings; its private namespace = the node's name) on the node's own callback queue and
// thread (below). One manager process for the whole simulated team replaces ~30 processes:
// /clock arrives once instead of ~30 times per step, and the drivers' odom, tf, scans and the
// grids go between nodelets inside one process instead of over loopback TCP (make demo:
// doc/scenario.md "Nodelets").
#include <nodelet/nodelet.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <ros/spinner.h>

#include <memory>
#include <pluginlib/class_list_macros.hpp>

#include "coop_mapping/ros/coordinator_responder.h"
#include "coop_mapping/ros/exploration_master_explorer.h"
#include "coop_mapping/ros/features_stereo_node.h"
#include "coop_mapping/ros/fusion_node.h"
#include "coop_mapping/ros/robot_description_publisher.h"
#include "coop_mapping/ros/rosi_capture.h"
#include "coop_mapping/ros/sim_odete.h"
#include "coop_mapping/ros/sim_rosi.h"
#include "coop_mapping/ros/slam_ekf_node.h"
#include "coop_mapping/ros/slave_agent.h"

namespace coop_mapping {
namespace nodelets {

namespace {
// A node whose parameters or files are bad exits 1 as a process (required: the launch ends);
// a nodelet cannot exit, so it ends the manager (required in the launch files) the same way.
void failed(const std::string& name) {
  ROS_FATAL("%s: could not start (see the lines above): shutting the nodelet manager down",
            name.c_str());
  ros::requestShutdown();
}
template <class T>
bool okOf(const T& node) {
  return node.ok();
}
bool okOf(const MapFusionNode&) { return true; }
void finish(MapFusionNode* node) { node->shutdown(); }
template <class T>
void finish(T*) {}
}  // namespace

// The node object lives as long as the nodelet. Its callbacks run on its own queue and thread
// (ros::AsyncSpinner with one thread), one at a time, exactly as ros::spin() ran them in its
// process. Not on the manager's shared worker pool: the pool pins a single-threaded nodelet
// queue to one worker, and a node blocked in a service call to another nodelet (slave_agent ->
// rosi_capture rosi/scan -> rosi_sim rosi/start) could find the server's callback queued
// behind itself on the same worker: the first nodelet demo deadlocked that way (slave3
// "declared down", its thread waiting in ServiceServerLink::call forever).
template <class T>
class NodeletOf : public nodelet::Nodelet {
 public:
  ~NodeletOf() override {
    if (spinner_) spinner_->stop();
    if (node_) finish(node_.get());
    node_.reset();
  }

 private:
  void onInit() override {
    queue_ = std::make_unique<ros::CallbackQueue>();
    ros::NodeHandle nh = getNodeHandle();
    ros::NodeHandle pnh = getPrivateNodeHandle();
    nh.setCallbackQueue(queue_.get());
    pnh.setCallbackQueue(queue_.get());
    node_ = std::make_unique<T>(nh, pnh);
    if (!okOf(*node_)) {
      failed(getName());
      return;
    }
    spinner_ = std::make_unique<ros::AsyncSpinner>(1, queue_.get());
    spinner_->start();
  }
  std::unique_ptr<ros::CallbackQueue> queue_;
  std::unique_ptr<T> node_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
};

class OdeteSim : public NodeletOf<sim_ros::OdeteSim> {};
class RosiSim : public NodeletOf<sim_ros::RosiSim> {};
class MasterExplorer : public NodeletOf<exploration_ros::MasterExplorer> {};
class SlaveAgent : public NodeletOf<coop_mapping::SlaveAgent> {};
class RosiCapture : public NodeletOf<coop_mapping::RosiCapture> {};
class RobotDescriptionPublisher : public NodeletOf<coop_mapping::RobotDescriptionPublisher> {};
class Coordinator : public NodeletOf<CoordinatorResponder> {};
class MapFusion : public NodeletOf<MapFusionNode> {};
class EkfSlam : public NodeletOf<EkfSlamNode> {};
class StereoFeatures : public NodeletOf<StereoFeaturesNode> {};

}  // namespace nodelets
}  // namespace coop_mapping

PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::OdeteSim, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::RosiSim, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::MasterExplorer, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::SlaveAgent, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::RosiCapture, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::RobotDescriptionPublisher, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::Coordinator, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::MapFusion, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::EkfSlam, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(coop_mapping::nodelets::StereoFeatures, nodelet::Nodelet)
