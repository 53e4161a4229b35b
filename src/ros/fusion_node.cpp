// map_fusion node: see fusion_node.h. Params are read once (defaults of config/map_fusion.yaml).
#include "coop_mapping/ros/fusion_node.h"

#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "coop_mapping/ros/fusion_conversions.h"

namespace coop_mapping {

MapFusionNode::MapFusionNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  const fusion::FusionOptions options = readFusionOptions(pnh_);
  fusion_ = std::make_unique<fusion::MapFusion>(options);
  pnh_.param<std::string>("map_frame", map_frame_, "map");
  pnh_.param<std::string>("out_dir", out_dir_, "/tmp/coop_mapping_fusion");
  pnh_.param("save_on_shutdown", save_on_shutdown_, false);
  pnh_.param("ceiling_cut_height", export_options_.ceiling_cut_height,
             export_options_.ceiling_cut_height);
  pnh_.param("export_prefix", export_options_.prefix, export_options_.prefix);
  pnh_.param("markers_cut_ceiling", markers_cut_ceiling_, true);
  pnh_.param("mesh_marker_max_triangles", mesh_marker_max_triangles_, 200000);
  double period = 2.0;
  pnh_.param("publish_period", period, period);
  if (!(period > 0)) {
    ROS_WARN("map_fusion: publish_period %.3f is not positive; using 2.0 s", period);
    period = 2.0;
  }

  // Ground truth for the model error (thesis 7.4), optional.
  std::string truth_map;
  double wall_height = 3.0, floor_z = 0.0;
  pnh_.param<std::string>("truth_map", truth_map, "");
  pnh_.param("wall_height", wall_height, wall_height);
  pnh_.param("floor_z", floor_z, floor_z);
  if (!truth_map.empty()) {
    fusion::OccupancyGrid2D g;
    std::string err;
    if (fusion::loadMapServer(truth_map, &g, &err)) {
      truth_ = std::make_unique<fusion::ModelErrorEvaluator>(g, wall_height, floor_z);
      if (!truth_->valid()) {
        ROS_WARN("map_fusion: truth_map %s has no walls; model error disabled", truth_map.c_str());
        truth_.reset();
      }
    } else {
      ROS_WARN("map_fusion: cannot load truth_map: %s; model error disabled", err.c_str());
    }
  }

  std::vector<std::string> scan_topics = {"master1/scan_results", "master2/scan_results"};
  std::vector<std::string> grid_topics = {"master1/grid", "master2/grid"};
  pnh_.param("scan_topics", scan_topics, scan_topics);
  pnh_.param("grid_topics", grid_topics, grid_topics);
  for (const auto& t : scan_topics)
    subs_.push_back(nh_.subscribe<ScanResult>(
        t, 20, [this, t](const ScanResult::ConstPtr& m) { onScan(m, t); }));
  for (const auto& t : grid_topics)
    subs_.push_back(nh_.subscribe<nav_msgs::OccupancyGrid>(
        t, 2, [this, t](const nav_msgs::OccupancyGrid::ConstPtr& m) { onGrid(m, t); }));

  cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("global_cloud", 1, true);
  voxel_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("occupied_voxels", 1, true);
  mesh_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("mesh_markers", 1, true);
  grid_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("global_grid", 1, true);
  save_srv_ = nh_.advertiseService("save", &MapFusionNode::onSave, this);
  timer_ = nh_.createTimer(ros::Duration(period), &MapFusionNode::onPublishTimer, this);
  ROS_INFO(
      "map_fusion: %zu scan topics, %zu grid topics, OctoMap %.3f m, cloud voxel %.3f m, "
      "registration %s, out_dir %s",
      scan_topics.size(), grid_topics.size(), options.octomap_resolution, options.cloud_voxel,
      options.registration ? fusion::registrationMethodName(options.registration_options.method)
                           : "off",
      out_dir_.c_str());
}

void MapFusionNode::onScan(const ScanResult::ConstPtr& msg, const std::string& topic) {
  fusion::Scan scan;
  std::string err;
  if (!scanFromMsg(*msg, &scan, &err)) {
    ++rejected_;
    ROS_WARN("map_fusion: ignored scan of task %u from '%s' on %s: %s", msg->task_id,
             msg->slave.c_str(), topic.c_str(), err.c_str());
    return;
  }
  if (scan.source.empty()) scan.source = topic;
  // The task's owner: named by the scan (slave_agent copies Task.master), else the master
  // whose scan_results topic relayed it ("/master1/scan_results" -> "master1").
  if (scan.master.empty()) {
    const size_t b = topic.find_first_not_of('/');
    const size_t e = topic.find('/', b);
    scan.master = b == std::string::npos
                      ? topic
                      : topic.substr(b, e == std::string::npos ? std::string::npos : e - b);
  }
  const fusion::FuseReport r = fusion_->addScan(scan);
  switch (r.status) {
    case fusion::FuseStatus::DUPLICATE:
      ++duplicates_;
      ROS_INFO("map_fusion: %s", r.message.c_str());
      return;
    case fusion::FuseStatus::REJECTED:
      ++rejected_;
      ROS_WARN("map_fusion: %s", r.message.c_str());
      return;
    case fusion::FuseStatus::FUSED:
      break;
  }
  ++map_version_;
  ROS_INFO(
      "map_fusion: %s (registration %.0f ms, OctoMap %.0f ms); map: %zu scans, %zu points, "
      "%zu occupied voxels",
      r.message.c_str(), r.register_ms, r.insert_ms, fusion_->scanCount(), fusion_->pointCount(),
      fusion_->occupiedVoxelCount());
}

void MapFusionNode::onGrid(const nav_msgs::OccupancyGrid::ConstPtr& msg, const std::string& topic) {
  fusion::OccupancyGrid2D g;
  std::string err;
  if (!gridFromMsg(*msg, &g, &err)) {
    ROS_WARN_THROTTLE(10.0, "map_fusion: ignored grid on %s: %s", topic.c_str(), err.c_str());
    return;
  }
  fusion_->setGrid(topic, g);
  ++grid_version_;
}

void MapFusionNode::onPublishTimer(const ros::TimerEvent&) {
  // Throttled: at most once per period, only what changed since it was last sent, and the
  // heavy marker arrays only while someone listens (latched, so late subscribers get them).
  const double cut = markers_cut_ceiling_ ? export_options_.ceiling_cut_height
                                          : std::numeric_limits<double>::infinity();
  const ros::Time now = ros::Time::now();
  if (cloud_sent_ != map_version_) {
    cloud_sent_ = map_version_;
    auto c = cloudToMsg(fusion_->globalCloud(), map_frame_);
    c.header.stamp = now;
    cloud_pub_.publish(c);
  }
  if (voxels_sent_ != map_version_ && voxel_pub_.getNumSubscribers() > 0) {
    voxels_sent_ = map_version_;
    auto v = voxelMarkers(fusion_->occupiedVoxels(cut), map_frame_, "occupied_voxels");
    for (auto& m : v.markers) m.header.stamp = now;
    voxel_pub_.publish(v);
  }
  if (mesh_sent_ != map_version_ && mesh_pub_.getNumSubscribers() > 0) {
    mesh_sent_ = map_version_;
    auto m = meshMarkers(fusion_->globalMesh(cut), map_frame_,
                         static_cast<size_t>(std::max(0, mesh_marker_max_triangles_)));
    for (auto& k : m.markers) k.header.stamp = now;
    mesh_pub_.publish(m);
  }
  if (grid_sent_ != grid_version_) {
    grid_sent_ = grid_version_;
    const fusion::OccupancyGrid2D g = fusion_->globalGrid();
    if (g.valid()) {
      auto m = gridToMsg(g, map_frame_);
      m.header.stamp = now;
      m.info.map_load_time = now;
      grid_pub_.publish(m);
    }
  }
}

bool MapFusionNode::save(const std::string& dir, std::vector<std::string>* files,
                         std::string* message) {
  std::string notes;
  const bool ok = fusion_->saveAll(dir, export_options_, files, &notes);
  // Figures for the scenario's summary (fusion_stats.json).
  nlohmann::json j;
  j["scans_fused"] = fusion_->scanCount();
  j["scans_rejected"] = rejected_;
  j["scans_duplicate"] = duplicates_;
  j["input_points"] = fusion_->inputPointCount();
  j["fused_points"] = fusion_->pointCount();
  j["octomap_occupied_voxels"] = fusion_->occupiedVoxelCount();
  j["octomap_resolution"] = fusion_->options().octomap_resolution;
  j["mesh_triangles"] = fusion_->meshTriangleCount();
  j["grids"] = fusion_->gridCount();
  if (truth_) {
    const auto s = truth_->evaluate(fusion_->globalCloud());
    j["model_error_mean_m"] = s.mean;
    j["model_error_median_m"] = s.median;
    j["model_error_p95_m"] = s.p95;
  }
  if (ok) {
    const std::string stats = dir + "/fusion_stats.json";
    std::ofstream f(stats);
    f << j.dump(2) << "\n";
    if (f) files->push_back(stats);
  }
  std::ostringstream s;
  s << (ok ? "saved " : "nothing saved: ") << files->size() << " files to " << dir << " ("
    << fusion_->scanCount() << " scans, " << fusion_->pointCount() << " points, "
    << fusion_->occupiedVoxelCount() << " occupied voxels)";
  if (!notes.empty()) s << "; " << notes;
  *message = s.str();
  return ok;
}

bool MapFusionNode::onSave(SaveMap::Request& req, SaveMap::Response& res) {
  const std::string dir = req.path.empty() ? out_dir_ : req.path;
  res.success = save(dir, &res.files, &res.message);
  if (res.success)
    ROS_INFO("map_fusion: %s", res.message.c_str());
  else
    ROS_WARN("map_fusion: %s", res.message.c_str());
  return true;
}

void MapFusionNode::shutdown() {
  if (!save_on_shutdown_) return;
  std::vector<std::string> files;
  std::string message;
  if (save(out_dir_, &files, &message))
    ROS_INFO("map_fusion: on shutdown %s", message.c_str());
  else
    ROS_WARN("map_fusion: on shutdown %s", message.c_str());
}

}  // namespace coop_mapping
