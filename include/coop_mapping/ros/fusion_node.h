// map_fusion node (thesis 6.5.4, 7.3): thin ROS wrapper over fusion::MapFusion. Subscribes
// the masters' scan_results (ScanResult) and grid (OccupancyGrid) topics, publishes the
// global cloud, occupied voxels, mesh markers and the global grid (throttled by a timer),
// offers the `save` service and writes every export on shutdown if asked to.
#pragma once

#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

#include <memory>
#include <string>
#include <vector>

#include "coop_mapping/SaveMap.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/fusion/map_fusion.h"
#include "coop_mapping/fusion/model_error.h"

namespace coop_mapping {

class MapFusionNode {
 public:
  MapFusionNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  /// @brief Writes the exports to out_dir when save_on_shutdown is set (call after spin()).
  void shutdown();

 private:
  void onScan(const ScanResult::ConstPtr& msg, const std::string& topic);
  void onGrid(const nav_msgs::OccupancyGrid::ConstPtr& msg, const std::string& topic);
  void onPublishTimer(const ros::TimerEvent&);
  bool onSave(SaveMap::Request& req, SaveMap::Response& res);
  bool save(const std::string& dir, std::vector<std::string>* files, std::string* message);

  ros::NodeHandle nh_, pnh_;
  std::unique_ptr<fusion::MapFusion> fusion_;
  std::unique_ptr<fusion::ModelErrorEvaluator> truth_;
  fusion::ExportOptions export_options_;
  std::string map_frame_, out_dir_;
  bool save_on_shutdown_ = false;
  bool markers_cut_ceiling_ = true;
  int mesh_marker_max_triangles_ = 200000;
  uint64_t map_version_ = 0, cloud_sent_ = 0, voxels_sent_ = 0, mesh_sent_ = 0;
  uint64_t grid_version_ = 0, grid_sent_ = 0;
  size_t rejected_ = 0, duplicates_ = 0;
  std::vector<ros::Subscriber> subs_;
  ros::Publisher cloud_pub_, voxel_pub_, mesh_pub_, grid_pub_;
  ros::ServiceServer save_srv_;
  ros::Timer timer_;
};

}  // namespace coop_mapping
