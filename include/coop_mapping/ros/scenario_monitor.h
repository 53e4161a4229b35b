// The scenario's referee (issue 10): watches every robot of the two-master / n-slave run,
// logs progress (explored %, tasks done / total, sim-time factor), decides when the run is
// complete (masters done, every task scanned and fused), asks map_fusion to save, and writes
// out_dir/summary.json, landmarks.yaml, exploration.png, model_top.png and
// model_perspective.png. It is the launch file's required node: when it exits, roslaunch ends.
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json_fwd.hpp>
#include <set>
#include <string>
#include <vector>

#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/ProtocolMetrics.h"
#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/TaskList.h"
#include "coop_mapping/TeamStatus.h"
#include "coop_mapping/eval/model_eval.h"
#include "coop_mapping/scenario/report.h"
#include "coop_mapping/sim/world.h"

namespace coop_mapping {

class ScenarioMonitor {
 public:
  ScenarioMonitor(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool ok() const { return ok_; }
  /// @brief Exit code for main(): 0 when the run completed, 2 on timeout, 1 on error.
  int exitCode() const { return exit_code_; }

 private:
  struct RobotInfo {
    std::string name;
    bool master = true;
    RobotStatus status;
    bool has_status = false;
    std::vector<Eigen::Vector2d> path;  ///< ground truth, map frame
    ros::Subscriber status_sub, pose_sub, grid_sub, fmap_sub, tasks_sub, scans_sub;
  };

  // Steps of the constructor.
  bool loadWorld(const std::vector<std::string>& masters);
  void addRobot(const std::string& name, bool master);
  void subscribeCoordinator(const std::string& c);
  void onTimer(const ros::WallTimerEvent&);
  void finish(bool completed, const std::string& reason);
  void writeSummary(bool completed, const std::string& reason);
  // Steps of writeSummary() (mutex_ held): each adds its figures to the summary *j.
  eval::CoverageStats summaryCoverage(const scenario::Grid2D& merged, nlohmann::json* j) const;
  std::vector<scenario::Track> summaryTracks(nlohmann::json* j) const;
  scenario::TaskTally summaryTasks(nlohmann::json* j) const;
  std::vector<scenario::MapLandmark> summaryLandmarks(nlohmann::json* j) const;
  eval::ModelStats summaryModel(nlohmann::json* j, std::vector<scenario::ColoredPoint>* pts) const;
  void summaryProtocol(nlohmann::json* j) const;
  void writePictures(const scenario::Grid2D& merged, const std::vector<scenario::Track>& tracks,
                     const std::vector<scenario::MapLandmark>& mapped_world,
                     const std::vector<scenario::ColoredPoint>& pts) const;
  Eigen::Vector2d mapToWorld(const Eigen::Vector2d& p) const;
  scenario::Grid2D mergedGrid() const;
  /// Every task of the masters' task lists by identity (owner master, id); mutex_ held.
  std::set<std::pair<std::string, uint32_t>> allTasks() const;
  /// Tasks a master marked FAILED and nobody scanned (owner master, id). Call with mutex_ held.
  std::set<std::pair<std::string, uint32_t>> failedTasks() const;
  double coverage(const scenario::Grid2D& g, double threshold) const;
  double coverageAllFree(const scenario::Grid2D& g) const;

  ros::NodeHandle nh_, pnh_;
  bool ok_ = false;
  int exit_code_ = 1;
  bool finished_ = false;
  std::mutex mutex_;
  std::shared_ptr<sim::World> world_;
  sim::Pose2 anchor_;  ///< master1's start pose in world coordinates (the map frame origin)
  cv::Mat reachable_;  ///< CV_8U on the floor plan (row = bottom): free and connected to a start
  std::unique_ptr<eval::ModelEvaluator> evaluator_;  ///< the truth-side figures (doc/eval.md)
  std::map<std::string, RobotInfo> robots_;
  std::map<std::string, nav_msgs::OccupancyGrid::ConstPtr>
      grids_;  // shared, not copied (0.4 MB each)
  std::map<std::string, FeatureMap> feature_maps_;
  std::map<std::string, TaskList> task_lists_;
  std::set<std::pair<std::string, uint32_t>> scanned_;                  ///< (owner master, task id)
  std::map<std::pair<std::string, uint32_t>, std::string> scanned_by_;  ///< task -> slave
  std::vector<Eigen::Vector2d> scan_places_;
  std::map<std::string, size_t> tasks_per_slave_;
  std::map<std::string, ProtocolMetrics> metrics_;
  std::map<std::string, std::map<std::string, bool>> down_;  ///< coordinator -> robot -> down
  std::vector<ros::Subscriber> subs_;
  ros::WallTimer timer_;
  ros::WallTime wall_start_;
  ros::Time sim_start_, sim_exploration_done_;
  ros::WallTime last_progress_;

  std::string out_dir_, world_name_, master_strategy_, slave_strategy_, fusion_save_service_;
  double timeout_s_ = 3600.0, progress_period_s_ = 5.0, settle_s_ = 2.0;
  bool require_tasks_ = true;
  ros::WallTime complete_since_;
};

}  // namespace coop_mapping
