// Scan places for the slaves inside master_explorer: see master_scan_planning.h.
#include "coop_mapping/ros/master_scan_planning.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace coop_mapping {
namespace exploration_ros {

namespace ex = coop_mapping::exploration;

MasterScanPlanning::MasterScanPlanning(ros::NodeHandle pnh, const std::string& robot)
    : robot_(robot) {
  enabled_ = pnh.param("view_planning", true);
  period_ = pnh.param("view_period", 5.0);
  robot_body_radius_ = pnh.param("view_robot_body_radius", 0.6);
  min_step_ = pnh.param("view_min_step", 2);
  max_total_ = pnh.param("view_max_scans", 60);
  params_.range = pnh.param("view_range", params_.range);
  params_.min_range = pnh.param("view_min_range", params_.min_range);
  params_.half_cone = pnh.param("view_half_cone", params_.half_cone);
  params_.sensor_height = pnh.param("view_sensor_height", params_.sensor_height);
  params_.wall_z_min = pnh.param("view_wall_z_min", params_.wall_z_min);
  params_.wall_z_max = pnh.param("view_wall_z_max", params_.wall_z_max);
  params_.min_height_fraction = pnh.param("view_min_height_fraction", params_.min_height_fraction);
  params_.max_incidence = pnh.param("view_max_incidence", params_.max_incidence);
  params_.candidate_spacing = pnh.param("view_candidate_spacing", params_.candidate_spacing);
  params_.headings = pnh.param("view_headings", params_.headings);
  params_.min_clearance = pnh.param("view_min_clearance", params_.min_clearance);
  params_.min_new_cells = pnh.param("view_min_new_cells", params_.min_new_cells);
  params_.min_new_fraction = pnh.param("view_min_new_fraction", params_.min_new_fraction);
  params_.landmark_bonus = pnh.param("view_landmark_bonus", params_.landmark_bonus);
  const std::string err = ex::validateViewPlannerParams(params_);
  if (!err.empty()) {
    ROS_ERROR("master_explorer: ~view_*: %s", err.c_str());
    return;
  }
  if (!(period_ > 0.0) || max_total_ < 0 || !(robot_body_radius_ >= 0.0)) {
    ROS_ERROR(
        "master_explorer: ~view_period must be positive, ~view_max_scans and "
        "~view_robot_body_radius >= 0");
    return;
  }
  ok_ = true;
}

void MasterScanPlanning::onScanResult(const ScanResult& r) {
  if (!r.master.empty() && r.master != robot_) return;  // the peer's task: its list says so
  if (done_.insert(r.task_id).second) peer_dirty_ = true;
}

void MasterScanPlanning::onPeerTasks(const std::string& source, const Position& p) {
  std::vector<Task> tasks;
  for (const auto& t : p.tasks)
    if (std::isfinite(t.place.x) && std::isfinite(t.place.y) && std::isfinite(t.place.theta))
      tasks.push_back(t);
  if (tasks.size() != p.tasks.size())
    ROS_WARN("master_explorer %s: %zu of %s's planned tasks have a non-finite place: ignored",
             robot_.c_str(), p.tasks.size() - tasks.size(), source.c_str());
  peer_[source] = std::move(tasks);
}

Position MasterScanPlanning::peerMessage(const std::vector<Task>& tasks,
                                         const ex::Pose2D& me) const {
  Position p;
  p.header.stamp = ros::Time::now();
  p.pose.x = me.x;
  p.pose.y = me.y;
  p.pose.theta = me.theta;
  p.tasks = tasks;
  for (auto& t : p.tasks)
    if (done_.count(t.id)) t.state = Task::STATE_DONE;
  return p;
}

bool MasterScanPlanning::peerMessageDue() const {
  return peer_dirty_ || last_peer_msg_.isZero() ||
         (ros::Time::now() - last_peer_msg_).toSec() >= period_;
}

void MasterScanPlanning::peerMessageSent() {
  peer_dirty_ = false;
  last_peer_msg_ = ros::Time::now();
}

bool MasterScanPlanning::update(const ex::OccupancyGrid& grid_in,
                                const std::vector<ex::Point2D>& starts,
                                const std::vector<ex::Point2D>& robots,
                                const std::vector<ex::Landmark2D>& landmarks, int step,
                                std::vector<Task>* tasks, uint32_t* next_id) {
  if (!ok_ || !enabled_ || step < min_step_) return false;  // the start area is crowded at first
  const ros::Time now = ros::Time::now();
  if (!last_plan_.isZero() && (now - last_plan_).toSec() < period_) return false;
  last_plan_ = now;
  // The robots' bodies are no walls: Occupied cells within robot_body_radius of a robot are
  // planned as free space (they move; a scan planned for them would be skipped later).
  ex::OccupancyGrid grid = grid_in;
  const int rb = static_cast<int>(std::ceil(robot_body_radius_ / grid.resolution()));
  for (const auto& r : robots) {
    const ex::Cell c = grid.worldToCell(r);
    for (int dy = -rb; dy <= rb; ++dy)
      for (int dx = -rb; dx <= rb; ++dx)
        if (dx * dx + dy * dy <= rb * rb && grid.inBounds(c.x + dx, c.y + dy) &&
            grid.classify(c.x + dx, c.y + dy) == ex::CellClass::OCCUPIED)
          grid.setLogOdds(c.x + dx, c.y + dy, -0.1f);
  }

  // Existing scans: ours (FAILED ones too, so a place no slave reached is not planned again)
  // and the peers'.
  std::vector<ex::ExistingScan> existing;
  for (const auto& t : *tasks)
    existing.push_back({{t.place.x, t.place.y, t.place.theta}, done_.count(t.id) > 0});
  for (const auto& kv : peer_)
    for (const auto& t : kv.second)
      existing.push_back({{t.place.x, t.place.y, t.place.theta}, t.state == Task::STATE_DONE});
  size_t own = tasks->size();
  ex::ViewPlannerParams pp = params_;
  pp.max_scans = std::max(0, max_total_ - static_cast<int>(own));
  const ex::ViewPlanner planner(pp);
  const auto t0 = std::chrono::steady_clock::now();
  const ex::ViewPlanResult r = planner.plan(grid, starts, existing, landmarks);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!r.ok) {
    ROS_WARN_THROTTLE(30.0, "master_explorer %s: %s", robot_.c_str(), r.error.c_str());
    return false;
  }
  bool changed = false;
  // Our tasks not scanned yet whose walls done scans cover now: skipped. Below half the gain
  // a new scan needs (hysteresis: a place planned with just the minimum gain is not dropped
  // and planned again as the grid changes by a few cells).
  const int min_gain = (planner.minGain(r.wall_cells) + 1) / 2;
  std::vector<Task> kept;
  for (size_t k = 0; k < own; ++k) {
    const Task& t = (*tasks)[k];
    const bool open =
        !done_.count(t.id) && t.state != Task::STATE_FAILED && t.state != Task::STATE_DONE;
    if (open && r.existing_remaining[k] < min_gain) {
      ROS_INFO(
          "master_explorer %s: task %u at (%.2f, %.2f) skipped: done scans cover its walls (%d new "
          "wall cells "
          "left, < %d)",
          robot_.c_str(), t.id, t.place.x, t.place.y, r.existing_remaining[k], min_gain);
      changed = true;
      continue;
    }
    kept.push_back(t);
  }
  for (const auto& s : r.scans) {
    Task t;
    t.id = (*next_id)++;
    t.place.x = s.pose.x;
    t.place.y = s.pose.y;
    t.place.theta = s.pose.theta;
    t.group = static_cast<uint32_t>(step);  // exploration step of detection (Alg. 5.3 groups)
    t.detection_time = now;
    t.master = robot_;
    t.state = Task::STATE_OPEN;
    kept.push_back(t);
    changed = true;
    ROS_INFO("master_explorer %s: scan place %u at (%.2f, %.2f) heading %.2f: %d new wall cells%s",
             robot_.c_str(), t.id, t.place.x, t.place.y, t.place.theta, s.new_cells,
             s.landmarks ? ", faces a landmark" : "");
  }
  if (changed) {
    *tasks = std::move(kept);
    peer_dirty_ = true;
    ROS_INFO(
        "master_explorer %s: view plan: %d wall cells, %d covered by %zu existing scans, %d after "
        "%zu new "
        "(%d places, %.0f ms)",
        robot_.c_str(), r.wall_cells, r.covered_before, existing.size(), r.covered_after,
        r.scans.size(), r.candidates, ms);
  }
  return changed;
}

}  // namespace exploration_ros
}  // namespace coop_mapping
