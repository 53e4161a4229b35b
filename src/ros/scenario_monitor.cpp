#include "coop_mapping/ros/scenario_monitor.h"

#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "coop_mapping/LandmarkObservation.h"
#include "coop_mapping/SaveMap.h"
#include "coop_mapping/fusion/grid.h"
#include "coop_mapping/ros/launch_end.h"
#include "coop_mapping/scenario/model_pictures.h"

namespace coop_mapping {
namespace {

using eval::compose;
using eval::inverse;

eval::MappedLandmark::Family family(int mapped_class) {
  if (mapped_class == LandmarkObservation::CLASS_DOOR ||
      mapped_class == LandmarkObservation::CLASS_DOOR_CORNER)
    return eval::MappedLandmark::DOOR;
  if (mapped_class == LandmarkObservation::CLASS_EXTINGUISHER)
    return eval::MappedLandmark::EXTINGUISHER;
  return eval::MappedLandmark::OTHER;
}

fusion::OccupancyGrid2D toGrid(const nav_msgs::OccupancyGrid& m) {
  fusion::OccupancyGrid2D g;
  g.resolution = m.info.resolution;
  g.origin_x = m.info.origin.position.x;
  g.origin_y = m.info.origin.position.y;
  g.width = m.info.width;
  g.height = m.info.height;
  g.data = m.data;
  return g;
}

}  // namespace

// The world, the map anchor (master1's start), the explorable area and the evaluator; false
// (with a ROS_FATAL line) when one is missing.
bool ScenarioMonitor::loadWorld(const std::vector<std::string>& masters) {
  std::string err;
  auto w = sim::World::load(world_name_, &err);
  if (!w) {
    ROS_FATAL("scenario_monitor: cannot load world: %s", err.c_str());
    return false;
  }
  world_ = std::make_shared<sim::World>(std::move(*w));
  auto a = world_->startPose("master1");
  if (!a) {
    ROS_FATAL("scenario_monitor: world %s has no start pose for master1", world_name_.c_str());
    return false;
  }
  anchor_ = *a;
  // The explorable area of coverage_ratio: free floor-plan cells 4-connected to a master's
  // start. Free cells enclosed by solid outlines (the lab's bench interiors) can be neither
  // reached nor seen by the planar laser, so counting them would cap coverage below 1.
  {
    std::vector<sim::Pose2> starts;
    for (const auto& m : masters)
      if (const auto sp = world_->startPose(m)) starts.push_back(*sp);
    reachable_ = eval::connectedFreeCells(world_->plan(), starts);
    ROS_INFO("scenario_monitor: %d of %zu free cells are reachable from the starts",
             cv::countNonZero(reachable_), world_->freeCellCount());
  }
  // The independent evaluator (doc/eval.md): the area the master's footprint reaches, wall
  // completeness and model error against the true floor plan.
  eval::EvalParams ep;
  pnh_.param("footprint_radius", ep.footprint_radius, ep.footprint_radius);
  evaluator_ = std::make_unique<eval::ModelEvaluator>(*world_, ep);
  if (!evaluator_->valid()) {
    ROS_FATAL("scenario_monitor: evaluator: %s", evaluator_->error().c_str());
    return false;
  }
  ROS_INFO(
      "scenario_monitor: reachable free area %.1f m^2 (footprint radius %.2f m), wall faces %.1f m",
      evaluator_->reachableAreaM2(), ep.footprint_radius, evaluator_->wallFaceLengthM());

  return true;
}

// The subscriptions of one robot (status and true pose; a master's grid, feature map, task
// list and scan results too).
void ScenarioMonitor::addRobot(const std::string& name, bool master) {
  RobotInfo& r = robots_[name];
  r.name = name;
  r.master = master;
  const std::string ns = name + "/";  // relative: the monitor's namespace holds the robots
  r.status_sub =
      nh_.subscribe<RobotStatus>(ns + "status", 10, [this, name](const RobotStatus::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex_);
        robots_[name].status = *m;
        robots_[name].has_status = true;
      });
  r.pose_sub = nh_.subscribe<geometry_msgs::PoseStamped>(
      ns + "ground_truth/pose", 10, [this, name](const geometry_msgs::PoseStamped::ConstPtr& m) {
        const Eigen::Vector2d p(m->pose.position.x, m->pose.position.y);
        if (!p.allFinite()) return;
        std::lock_guard<std::mutex> lock(mutex_);
        auto& path = robots_[name].path;
        if (path.empty() || (path.back() - p).norm() > 0.05) path.push_back(p);
      });
  if (master) {
    r.grid_sub = nh_.subscribe<nav_msgs::OccupancyGrid>(
        ns + "grid", 2, [this, name](const nav_msgs::OccupancyGrid::ConstPtr& m) {
          if (m->data.size() != size_t(m->info.width) * m->info.height) {
            ROS_WARN_THROTTLE(10, "scenario_monitor: malformed grid from %s ignored", name.c_str());
            return;
          }
          std::lock_guard<std::mutex> lock(mutex_);
          grids_[name] = m;
        });
    r.fmap_sub = nh_.subscribe<FeatureMap>(ns + "feature_map", 2,
                                           [this, name](const FeatureMap::ConstPtr& m) {
                                             std::lock_guard<std::mutex> lock(mutex_);
                                             feature_maps_[name] = *m;
                                           });
    r.tasks_sub =
        nh_.subscribe<TaskList>(ns + "task_list", 10, [this, name](const TaskList::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          task_lists_[name] = *m;
        });
    r.scans_sub = nh_.subscribe<ScanResult>(
        ns + "scan_results", 20, [this, name](const ScanResult::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          // The task's identity is (owner master, id): after a takeover the survivor relays
          // the scans of the failed master's tasks (ScanResult.master names the owner).
          const std::string owner = m->master.empty() ? name : m->master;
          if (scanned_.insert({owner, m->task_id}).second) {
            scanned_by_[{owner, m->task_id}] = m->slave;
            scan_places_.emplace_back(m->scan_pose.position.x, m->scan_pose.position.y);
            ++tasks_per_slave_[m->slave];
          }
        });
  }
}

// The protocol metrics and team status of one coordinator.
void ScenarioMonitor::subscribeCoordinator(const std::string& c) {
  subs_.push_back(nh_.subscribe<ProtocolMetrics>(c + "/metrics", 5,
                                                 [this, c](const ProtocolMetrics::ConstPtr& m) {
                                                   std::lock_guard<std::mutex> lock(mutex_);
                                                   metrics_[c] = *m;
                                                 }));
  subs_.push_back(
      nh_.subscribe<TeamStatus>(c + "/team_status", 5, [this, c](const TeamStatus::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex_);
        auto& d = down_[c];
        for (const auto& r : m->robots) d[r.robot] = !r.up;
      }));
}

ScenarioMonitor::ScenarioMonitor(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  std::vector<std::string> masters, slaves, coordinators;
  pnh_.param<std::string>("world", world_name_, "computer_center_60x20");
  pnh_.param("masters", masters, std::vector<std::string>{"master1", "master2"});
  pnh_.param("slaves", slaves, std::vector<std::string>{});
  pnh_.param("coordinators", coordinators, std::vector<std::string>{"team1", "team2"});
  pnh_.param<std::string>("out_dir", out_dir_, "out/demo");
  pnh_.param<std::string>("master_strategy", master_strategy_, "dynamic");
  pnh_.param<std::string>("slave_strategy", slave_strategy_, "distributed");
  pnh_.param<std::string>("fusion_save_service", fusion_save_service_, "fusion/save");
  pnh_.param("timeout", timeout_s_, 3600.0);
  pnh_.param("progress_period", progress_period_s_, 5.0);
  pnh_.param("settle_time", settle_s_, 2.0);
  // This run's summary is written at its end: drop one of an earlier run in the same out_dir.
  std::error_code ec;
  std::filesystem::create_directories(out_dir_, ec);
  std::filesystem::remove(out_dir_ + "/summary.json", ec);
  if (masters.empty()) {
    ROS_FATAL("scenario_monitor: ~masters is empty");
    return;
  }
  if (!loadWorld(masters)) return;
  for (const auto& m : masters) addRobot(m, true);
  for (const auto& s : slaves) addRobot(s, false);
  for (const auto& c : coordinators) subscribeCoordinator(c);
  wall_start_ = ros::WallTime::now();
  last_progress_ = wall_start_;
  timer_ = nh_.createWallTimer(ros::WallDuration(0.5), &ScenarioMonitor::onTimer, this);
  ROS_INFO("scenario_monitor: world %s, %zu masters, %zu slaves, timeout %.0f s sim, out_dir %s",
           world_name_.c_str(), masters.size(), slaves.size(), timeout_s_, out_dir_.c_str());
  ok_ = true;
}

Eigen::Vector2d ScenarioMonitor::mapToWorld(const Eigen::Vector2d& p) const {
  sim::Pose2 m;
  m.x = p.x();
  m.y = p.y();
  const sim::Pose2 w = compose(anchor_, m);
  return {w.x, w.y};
}

namespace {
// A task's identity: its owner master (the list's master when the task does not say) and id.
std::pair<std::string, uint32_t> taskKey(const std::string& list_master, const Task& t) {
  return {t.master.empty() ? list_master : t.master, t.id};
}
}  // namespace

std::set<std::pair<std::string, uint32_t>> ScenarioMonitor::allTasks() const {
  // Every task of every master's last task list (a master that went down keeps its last,
  // latched list: its tasks still count), by identity (owner master, id).
  std::set<std::pair<std::string, uint32_t>> all;
  for (const auto& kv : task_lists_)
    for (const auto& t : kv.second.tasks) all.insert(taskKey(kv.first, t));
  return all;
}

std::set<std::pair<std::string, uint32_t>> ScenarioMonitor::failedTasks() const {
  // Tasks a master marked FAILED (a slave gave one up after its retries and no peer took it)
  // and that were not scanned after all: nobody will scan them, the run must not wait.
  std::set<std::pair<std::string, uint32_t>> failed;
  for (const auto& kv : task_lists_)
    for (const auto& t : kv.second.tasks)
      if (t.state == Task::STATE_FAILED && !scanned_.count(taskKey(kv.first, t)))
        failed.insert(taskKey(kv.first, t));
  return failed;
}

double ScenarioMonitor::coverage(const scenario::Grid2D& g, double threshold) const {
  // Explored = known to a master's grid. A truth-free cell the 20 cm grid marks occupied
  // (cells straddling a wall face, the other robots' bodies) has been observed too; with
  // threshold 50 only the cells classified free count (coverage_free_ratio).
  const auto& plan = world_->plan();
  return scenario::coverageRatio(
      g,
      [this, &plan](double x, double y) {
        const int cx = static_cast<int>(std::floor((x - plan.origin.x()) / plan.resolution));
        const int cy = static_cast<int>(std::floor((y - plan.origin.y()) / plan.resolution));
        return cx >= 0 && cy >= 0 && cx < reachable_.cols && cy < reachable_.rows &&
               reachable_.at<uint8_t>(cy, cx) != 0;
      },
      threshold);
}

double ScenarioMonitor::coverageAllFree(const scenario::Grid2D& g) const {
  return scenario::coverageRatio(g, [this](double x, double y) { return world_->isFree(x, y); });
}

scenario::Grid2D ScenarioMonitor::mergedGrid() const {
  // The masters' grids resampled onto the world's floor plan (so coverage counts exactly the
  // ground-truth free cells): occupied if any master says occupied, free if any says free.
  // The floor plan -> map transform is rigid, so a cell centre's map position is computed
  // incrementally along a row (no trigonometry per cell: this runs for every progress line).
  const auto& plan = world_->plan();
  scenario::Grid2D g;
  g.width = plan.width;
  g.height = plan.height;
  g.resolution = plan.resolution;
  g.origin_x = plan.origin.x();
  g.origin_y = plan.origin.y();
  g.data.assign(size_t(g.width) * g.height, -1);
  const sim::Pose2 to_map = inverse(anchor_);
  const double c = std::cos(to_map.theta), s = std::sin(to_map.theta);
  const double step_x = c * g.resolution, step_y = s * g.resolution;  // map step per plan column
  struct Src {
    const nav_msgs::OccupancyGrid* g;
    double ox, oy, inv_res;
    int w, h;
  };
  std::vector<Src> srcs;
  for (const auto& kv : grids_) {
    if (!kv.second || !(kv.second->info.resolution > 0)) continue;
    const auto& info = kv.second->info;
    srcs.push_back(Src{kv.second.get(), info.origin.position.x, info.origin.position.y,
                       1.0 / info.resolution, static_cast<int>(info.width),
                       static_cast<int>(info.height)});
  }
  for (int cy = 0; cy < g.height; ++cy) {
    sim::Pose2 w;
    w.x = g.origin_x + 0.5 * g.resolution;
    w.y = g.origin_y + (cy + 0.5) * g.resolution;
    const sim::Pose2 m0 = compose(to_map, w);
    for (int cx = 0; cx < g.width; ++cx) {
      const double mx = m0.x + cx * step_x, my = m0.y + cx * step_y;
      int8_t best = -1;
      for (const auto& src : srcs) {
        const int gx = static_cast<int>(std::floor((mx - src.ox) * src.inv_res));
        const int gy = static_cast<int>(std::floor((my - src.oy) * src.inv_res));
        if (gx < 0 || gy < 0 || gx >= src.w || gy >= src.h) continue;
        const int8_t v = src.g->data[size_t(gy) * src.w + gx];
        if (v < 0) continue;
        best = std::max<int8_t>(best, v >= 50 ? 100 : 0);
      }
      g.data[size_t(cy) * g.width + cx] = best;
    }
  }
  return g;
}

void ScenarioMonitor::onTimer(const ros::WallTimerEvent&) {
  if (finished_) return;
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;  // waiting for /clock
  if (sim_start_.isZero()) sim_start_ = now;
  const double sim_elapsed = (now - sim_start_).toSec();
  const double wall_elapsed = (ros::WallTime::now() - wall_start_).toSec();

  bool masters_done = true;
  size_t tasks_total = 0, tasks_done = 0, tasks_failed = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& kv : robots_) {
      if (!kv.second.master) continue;
      // A master declared down has finished: the survivor takes over its share and slaves,
      // and its recorded tasks still count. Down only once EVERY coordinator that reports on
      // it says so: the survivor learns it from its own coordinator, and until then it may
      // still be DONE with the failed master's share reserved (the run would end too early).
      bool down = false, listed = false;
      for (const auto& c : down_) {
        const auto it = c.second.find(kv.first);
        if (it == c.second.end()) continue;
        down = listed ? down && it->second : it->second;
        listed = true;
      }
      const bool done = kv.second.has_status && kv.second.status.state == RobotStatus::STATE_DONE;
      if (!done && !down) masters_done = false;
    }
    const auto all = allTasks();
    tasks_total = all.size();
    for (const auto& t : all) tasks_done += scanned_.count(t);
    tasks_failed = failedTasks().size();
  }
  if (!masters_done && !sim_exploration_done_.isZero()) {
    // A master found new frontier after all were done (a peer's late edge map): the
    // exploration time is the end of the last one.
    ROS_INFO("scenario_monitor: a master resumed exploring after %.1f s sim", sim_elapsed);
    sim_exploration_done_ = ros::Time();
  }
  if (masters_done && sim_exploration_done_.isZero()) {
    sim_exploration_done_ = now;
    ROS_INFO("scenario_monitor: exploration finished after %.1f s sim", sim_elapsed);
  }
  if ((ros::WallTime::now() - last_progress_).toSec() >= progress_period_s_) {
    last_progress_ = ros::WallTime::now();
    double cov = 0.0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      cov = coverage(mergedGrid(), 50.0);
    }
    ROS_INFO(
        "scenario_monitor: explored %.1f%% (free), tasks %zu / %zu, sim %.0f s, wall %.0f s, "
        "sim-time factor %.1f",
        100.0 * cov, tasks_done, tasks_total, sim_elapsed, wall_elapsed,
        wall_elapsed > 0 ? sim_elapsed / wall_elapsed : 0.0);
  }
  // Complete: every task scanned or failed for good (summary.json tasks_failed; the tests
  // still require tasks_done == tasks_total).
  const bool complete = masters_done && tasks_done + tasks_failed == tasks_total;
  if (complete) {
    if (complete_since_.isZero()) complete_since_ = ros::WallTime::now();
    if ((ros::WallTime::now() - complete_since_).toSec() >= settle_s_) {
      finish(true, tasks_failed == 0 ? "masters done and every task scanned"
                                     : "masters done, every task scanned but " +
                                           std::to_string(tasks_failed) + " that failed for good");
    }
  } else {
    complete_since_ = ros::WallTime();
  }
  if (!finished_ && sim_elapsed > timeout_s_) {
    finish(false, "timeout after " + std::to_string(static_cast<int>(timeout_s_)) + " s sim");
  }
}

void ScenarioMonitor::finish(bool completed, const std::string& reason) {
  finished_ = true;
  if (completed)
    ROS_INFO("scenario_monitor: run complete (%s); saving to %s", reason.c_str(), out_dir_.c_str());
  else
    ROS_ERROR("scenario_monitor: run INCOMPLETE (%s); saving to %s", reason.c_str(),
              out_dir_.c_str());
  SaveMap srv;
  srv.request.path = out_dir_;
  if (ros::service::waitForService(fusion_save_service_, ros::Duration(10.0)) &&
      ros::service::call(fusion_save_service_, srv)) {
    ROS_INFO("scenario_monitor: map_fusion saved %zu files: %s", srv.response.files.size(),
             srv.response.message.c_str());
  } else {
    ROS_ERROR("scenario_monitor: map_fusion save service %s unavailable or failed",
              fusion_save_service_.c_str());
  }
  writeSummary(completed, reason);
  exit_code_ = completed ? 0 : 2;
  // ~end_launch (two_masters / single_master.launch: when the monitor is required): a complete
  // run ends the whole launch quietly, as Ctrl-C does; an incomplete one exits with code 2 and
  // roslaunch's "REQUIRED process has died" banner follows the error above.
  std::string why;
  if (completed && pnh_.param("end_launch", false)) {
    if (requestLaunchShutdown(10.0, &why)) {
      ROS_INFO("scenario_monitor: run complete, outputs in %s; ending the launch",
               out_dir_.c_str());
      return;
    }
    ROS_WARN("scenario_monitor: cannot end the launch quietly: %s", why.c_str());
  }
  ros::shutdown();
}

// Coverage of the masters' maps over the explorable (4-connected) free cells: classified
// free by some master (coverage_ratio; an occupied or unknown cell is not explored free
// space), known to some master (coverage_known_ratio), classified free over every free
// cell of the plan (coverage_free_ratio_all_free).
eval::CoverageStats ScenarioMonitor::summaryCoverage(const scenario::Grid2D& merged,
                                                     nlohmann::json* j) const {
  (*j)["coverage_ratio"] = coverage(merged, 50.0);
  (*j)["coverage_free_ratio"] = (*j)["coverage_ratio"];
  (*j)["coverage_known_ratio"] = coverage(merged, 101.0);
  (*j)["coverage_free_ratio_all_free"] = coverageAllFree(merged);
  // The evaluator's coverage of the area the master's footprint reaches, and the overlap of
  // the masters' own grids (each written out as grid_<master>.yaml/pgm for model_eval).
  std::vector<fusion::OccupancyGrid2D> master_grids;
  for (const auto& kv : grids_) {
    if (!kv.second) continue;
    master_grids.push_back(toGrid(*kv.second));
    std::string err;
    if (!fusion::saveMapServer(master_grids.back(), out_dir_ + "/grid_" + kv.first + ".pgm",
                               out_dir_ + "/grid_" + kv.first + ".yaml", &err))
      ROS_WARN("scenario_monitor: %s", err.c_str());
  }
  const eval::CoverageStats cs = evaluator_->coverage({}, master_grids, anchor_);
  (*j)["reachable_area_m2"] = evaluator_->reachableAreaM2();
  (*j)["reachable_coverage"] = cs.coverage;
  (*j)["reachable_coverage_free_only"] = cs.coverage_free_only;
  (*j)["overlap_grid_ratio"] = cs.overlap;
  return cs;
}

// Each robot's true path (world frame) and length; each master's own coverage, ray cast from
// its true path with the laser's sensing radius, for overlap_ratio.
std::vector<scenario::Track> ScenarioMonitor::summaryTracks(nlohmann::json* j) const {
  double sensor_range = 4.0;
  pnh_.param("coverage_sensor_range", sensor_range, 4.0);
  std::vector<cv::Mat> masks;
  std::vector<scenario::Track> tracks;
  nlohmann::json path_len;
  for (const auto& kv : robots_) {
    scenario::Track t;
    t.robot = kv.first;
    t.master = kv.second.master;
    for (const auto& p : kv.second.path) t.path.push_back(mapToWorld(p));
    path_len[kv.first] = scenario::pathLength(t.path);
    if (kv.second.master) masks.push_back(eval::rayCastCoverage(*world_, t.path, sensor_range));
    tracks.push_back(std::move(t));
  }
  (*j)["overlap_ratio"] = eval::overlapRatio(masks);
  (*j)["path_length_m"] = path_len;
  return tracks;
}

scenario::TaskTally ScenarioMonitor::summaryTasks(nlohmann::json* j) const {
  const scenario::TaskTally tally = scenario::tallyTasks(allTasks(), scanned_);
  (*j)["tasks_total"] = tally.total;
  (*j)["tasks_done"] = tally.done;
  (*j)["tasks_failed"] = failedTasks().size();
  nlohmann::json per_slave = nlohmann::json::object();
  for (const auto& kv : robots_)
    if (!kv.second.master) per_slave[kv.first] = 0;
  for (const auto& kv : tasks_per_slave_) per_slave[kv.first] = kv.second;
  (*j)["tasks_per_slave"] = per_slave;
  // Robots a coordinator declared down at the end (a killed master / slave), and the tasks of
  // each owner master with how many of them were scanned.
  std::set<std::string> down;
  for (const auto& c : down_)
    for (const auto& r : c.second)
      if (r.second) down.insert(r.first);
  (*j)["robots_down"] = std::vector<std::string>(down.begin(), down.end());
  nlohmann::json per_master = nlohmann::json::object();
  for (const auto& kv : tally.per_master)
    per_master[kv.first] = {{"total", kv.second.first}, {"done", kv.second.second}};
  (*j)["tasks_per_master"] = per_master;
  nlohmann::json scanned = nlohmann::json::array();
  for (const auto& kv : scanned_by_)
    scanned.push_back({{"master", kv.first.first}, {"id", kv.first.second}, {"slave", kv.second}});
  (*j)["tasks_scanned"] = scanned;
  return tally;
}

// Landmarks: true ones (not distractors) matched by mapped ones of the same family; the
// mapped ones (world frame) are returned and written to landmarks.yaml (map frame).
std::vector<scenario::MapLandmark> ScenarioMonitor::summaryLandmarks(nlohmann::json* j) const {
  std::vector<scenario::MapLandmark> mapped_world;
  YAML::Emitter ly;
  ly << YAML::BeginMap << YAML::Key << "frame" << YAML::Value << "map" << YAML::Key << "landmarks"
     << YAML::Value << YAML::BeginSeq;
  for (const auto& kv : feature_maps_) {
    for (const auto& l : kv.second.landmarks) {
      const Eigen::Vector2d w = mapToWorld({l.position.x, l.position.y});
      mapped_world.push_back({Eigen::Vector3d(w.x(), w.y(), l.position.z), l.landmark_class});
      ly << YAML::Flow << YAML::BeginMap << YAML::Key << "master" << YAML::Value << kv.first
         << YAML::Key << "id" << YAML::Value << l.id << YAML::Key << "class" << YAML::Value
         << int(l.landmark_class) << YAML::Key << "position" << YAML::Value << YAML::Flow
         << YAML::BeginSeq << l.position.x << l.position.y << l.position.z << YAML::EndSeq
         << YAML::Key << "covariance" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (double c : l.covariance) ly << c;
      ly << YAML::EndSeq << YAML::EndMap;
    }
  }
  ly << YAML::EndSeq << YAML::EndMap;
  std::vector<eval::MappedLandmark> mapped;
  for (const auto& m : mapped_world) {
    eval::MappedLandmark e;
    e.position = m.position;
    e.family = family(m.landmark_class);
    mapped.push_back(e);
  }
  const eval::LandmarkMatch lm = eval::matchLandmarks(world_->landmarks(), mapped);
  (*j)["landmarks_true"] = lm.true_landmarks;
  (*j)["landmarks_mapped"] = lm.matched;
  (*j)["landmark_rmse_m"] = lm.rmse_m;
  std::ofstream(out_dir_ + "/landmarks.yaml") << ly.c_str() << "\n";
  return mapped_world;
}

// The fused model written by map_fusion, measured by the evaluator against the true
// surfaces (every point but floor and ceiling; doc/eval.md); *pts: its points, world frame.
eval::ModelStats ScenarioMonitor::summaryModel(nlohmann::json* j,
                                               std::vector<scenario::ColoredPoint>* pts) const {
  std::vector<Eigen::Vector3f> pts_world;
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  if (pcl::io::loadPCDFile(out_dir_ + "/global_map.pcd", cloud) == 0) {
    for (const auto& p : cloud.points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      const Eigen::Vector2d w = mapToWorld({p.x, p.y});
      pts_world.emplace_back(static_cast<float>(w.x()), static_cast<float>(w.y()), p.z);
      scenario::ColoredPoint cp;
      cp.x = static_cast<float>(w.x());
      cp.y = static_cast<float>(w.y());
      cp.z = p.z;
      cp.r = p.r;
      cp.g = p.g;
      cp.b = p.b;
      if (p.r == 0 && p.g == 0 && p.b == 0) cp.r = cp.g = cp.b = 190;
      pts->push_back(cp);
    }
  } else {
    ROS_WARN("scenario_monitor: no fused cloud at %s/global_map.pcd", out_dir_.c_str());
  }
  const eval::ModelStats ms = evaluator_->evaluateCloud(pts_world);
  (*j)["fused_points"] = pts->size();
  (*j)["model_error_mean_m"] = ms.error_mean_m;
  (*j)["model_error_p95_m"] = ms.error_p95_m;
  (*j)["wall_completeness"] = ms.wall_completeness;
  (*j)["wall_points_per_m2"] = ms.wall_points_per_m2;
  size_t voxels = 0;
  octomap::OcTree tree(0.05);
  if (tree.readBinary(out_dir_ + "/global_map.bt")) {
    for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
      if (tree.isNodeOccupied(*it)) ++voxels;
  }
  (*j)["octomap_occupied_voxels"] = voxels;
  return ms;
}

void ScenarioMonitor::summaryProtocol(nlohmann::json* j) const {
  uint64_t sent = 0, delivered = 0, retried = 0, rescheduled = 0, rejected = 0, lost = 0;
  for (const auto& kv : metrics_) {
    sent += kv.second.sent;
    delivered += kv.second.delivered;
    retried += kv.second.retried;
    rescheduled += kv.second.rescheduled;
    rejected += kv.second.rejected;
    lost += kv.second.lost;
  }
  (*j)["protocol"] = {{"sent", sent},         {"delivered", delivered},
                      {"retried", retried},   {"rescheduled", rescheduled},
                      {"rejected", rejected}, {"lost", lost}};
}

void ScenarioMonitor::writePictures(const scenario::Grid2D& merged,
                                    const std::vector<scenario::Track>& tracks,
                                    const std::vector<scenario::MapLandmark>& mapped_world,
                                    const std::vector<scenario::ColoredPoint>& pts) const {
  std::vector<Eigen::Vector2d> places;
  for (const auto& p : scan_places_) places.push_back(mapToWorld(p));
  const int ppc = merged.width > 1500 ? 1 : 2;
  cv::imwrite(out_dir_ + "/exploration.png",
              scenario::renderExploration(merged, tracks, mapped_world, places, {}, ppc));
  // The model pictures: the camera fitted to the model's box, ceiling cut, height colours.
  scenario::ModelPictureOptions pic;
  pic.cut_z = world_->wallHeight() - 0.3;
  cv::imwrite(out_dir_ + "/model_top.png", scenario::renderModelTop(pts, pic));
  cv::imwrite(out_dir_ + "/model_perspective.png", scenario::renderModelPerspective(pts, pic));
}

void ScenarioMonitor::writeSummary(bool completed, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  const ros::Time now = ros::Time::now();
  nlohmann::json j;
  j["completed"] = completed;
  j["reason"] = reason;
  j["world"] = world_name_;
  size_t n_masters = 0, n_slaves = 0;
  for (const auto& kv : robots_) (kv.second.master ? n_masters : n_slaves)++;
  j["masters"] = n_masters;
  j["slaves"] = n_slaves;
  j["master_strategy"] = master_strategy_;
  j["slave_strategy"] = slave_strategy_;
  const double total = sim_start_.isZero() ? 0.0 : (now - sim_start_).toSec();
  j["sim_time_total_s"] = total;
  j["sim_time_exploration_s"] =
      sim_exploration_done_.isZero() ? total : (sim_exploration_done_ - sim_start_).toSec();
  const double wall = (ros::WallTime::now() - wall_start_).toSec();
  j["wall_time_s"] = wall;
  j["sim_speed_factor"] = wall > 0 ? total / wall : 0.0;

  const scenario::Grid2D merged = mergedGrid();
  const eval::CoverageStats cs = summaryCoverage(merged, &j);
  const std::vector<scenario::Track> tracks = summaryTracks(&j);
  const scenario::TaskTally tasks = summaryTasks(&j);
  const std::vector<scenario::MapLandmark> mapped_world = summaryLandmarks(&j);
  std::vector<scenario::ColoredPoint> pts;
  const eval::ModelStats ms = summaryModel(&j, &pts);
  summaryProtocol(&j);
  // The pictures first, then summary.json in one rename: whoever waits for the summary (the
  // scenario tests, make bench) finds every output of the run beside it.
  writePictures(merged, tracks, mapped_world, pts);
  const std::string summary = out_dir_ + "/summary.json";
  std::ofstream(summary + ".tmp") << j.dump(2) << "\n";
  std::error_code ec;
  std::filesystem::rename(summary + ".tmp", summary, ec);
  if (ec) ROS_ERROR("scenario_monitor: cannot write %s: %s", summary.c_str(), ec.message().c_str());
  ROS_INFO(
      "scenario_monitor: wrote %s/summary.json (coverage %.3f, reachable coverage %.3f, "
      "tasks %zu/%zu, %zu points, wall completeness %.3f, model error mean %.3f p95 %.3f m)",
      out_dir_.c_str(), j["coverage_ratio"].get<double>(), cs.coverage, tasks.done, tasks.total,
      pts.size(), ms.wall_completeness, ms.error_mean_m, ms.error_p95_m);
}

}  // namespace coop_mapping
