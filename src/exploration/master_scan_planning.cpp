// Scan places for the slaves inside the master's exploration loop: see master_scan_planning.h.
#include "coop_mapping/exploration/master_scan_planning.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace coop_mapping {
namespace exploration {

std::string formatString(const char* fmt, ...) {
  va_list args, copy;
  va_start(args, fmt);
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  std::string out(n > 0 ? static_cast<size_t>(n) : 0u, '\0');
  if (n > 0) std::vsnprintf(&out[0], out.size() + 1, fmt, args);
  va_end(args);
  return out;
}

std::string validateScanPlanningParams(const ScanPlanningParams& p) {
  const std::string err = validateViewPlannerParams(p.view);
  if (!err.empty()) return err;
  if (!(p.period > 0.0) || p.max_total < 0 || !(p.robot_body_radius >= 0.0) ||
      p.min_new_cells_exploring < 0)
    return "~view_period must be positive, ~view_max_scans, ~view_robot_body_radius and "
           "~view_min_new_cells_exploring >= 0";
  return "";
}

MasterScanPlanning::MasterScanPlanning(const ScanPlanningParams& params, const std::string& robot,
                                       LogSink log)
    : params_(params), robot_(robot), log_(std::move(log)) {}

void MasterScanPlanning::log(LogLevel level, const std::string& text, double throttle,
                             const char* key) {
  if (log_) log_(LogLine{level, text, throttle, key});
}

void MasterScanPlanning::onScanResult(const std::string& master, uint32_t task_id) {
  if (!master.empty() && master != robot_) return;  // the peer's task: its list says so
  if (done_.insert(task_id).second) peer_dirty_ = true;
}

void MasterScanPlanning::onPeerTasks(const std::string& source, const std::vector<ScanTask>& in) {
  std::vector<ScanTask> tasks;
  for (const auto& t : in)
    if (std::isfinite(t.place.x) && std::isfinite(t.place.y) && std::isfinite(t.place.theta))
      tasks.push_back(t);
  if (tasks.size() != in.size())
    log(LogLevel::WARN, formatString("%zu of %s's planned tasks have a non-finite place: ignored",
                                     in.size() - tasks.size(), source.c_str()));
  peer_[source] = std::move(tasks);
}

std::vector<ScanTask> MasterScanPlanning::peerMessage(const std::vector<ScanTask>& tasks) const {
  std::vector<ScanTask> out = tasks;
  for (auto& t : out)
    if (done_.count(t.id)) t.state = ScanTask::DONE;
  return out;
}

bool MasterScanPlanning::peerMessageDue(double now) const {
  return peer_dirty_ || !peer_sent_ || now - last_peer_msg_ >= params_.period;
}

void MasterScanPlanning::peerMessageSent(double now) {
  peer_dirty_ = false;
  peer_sent_ = true;
  last_peer_msg_ = now;
}

bool MasterScanPlanning::update(const OccupancyGrid& grid_in, const std::vector<Point2D>& starts,
                                const std::vector<Point2D>& robots,
                                const std::vector<Landmark2D>& landmarks, int step, double now,
                                std::vector<ScanTask>* tasks, uint32_t* next_id, bool exploring) {
  if (!params_.enabled || step < params_.min_step) return false;  // the start area is crowded
  if (planned_ && now - last_plan_ < params_.period) return false;
  planned_ = true;
  last_plan_ = now;
  // The robots' bodies are no walls: Occupied cells within robot_body_radius of a robot are
  // planned as free space (they move; a scan planned for them would be skipped later).
  OccupancyGrid grid = grid_in;
  const int rb = static_cast<int>(std::ceil(params_.robot_body_radius / grid.resolution()));
  for (const auto& r : robots) {
    const Cell c = grid.worldToCell(r);
    for (int dy = -rb; dy <= rb; ++dy)
      for (int dx = -rb; dx <= rb; ++dx)
        if (dx * dx + dy * dy <= rb * rb && grid.inBounds(c.x + dx, c.y + dy) &&
            grid.classify(c.x + dx, c.y + dy) == CellClass::OCCUPIED)
          grid.setLogOdds(c.x + dx, c.y + dy, -0.1f);
  }

  // Existing scans: ours (FAILED ones too, so a place no slave reached is not planned again)
  // and the peers'.
  std::vector<ExistingScan> existing;
  for (const auto& t : *tasks)
    existing.push_back({{t.place.x, t.place.y, t.place.theta}, done_.count(t.id) > 0});
  for (const auto& kv : peer_)
    for (const auto& t : kv.second)
      existing.push_back({{t.place.x, t.place.y, t.place.theta}, t.state == ScanTask::DONE});
  const size_t own = tasks->size();
  ViewPlannerParams pp = params_.view;
  pp.max_scans = std::max(0, params_.max_total - static_cast<int>(own));
  pp.min_new_cells_unsettled = exploring ? params_.min_new_cells_exploring : 0;
  const ViewPlanner planner(pp);
  const auto t0 = std::chrono::steady_clock::now();
  const ViewPlanResult r = planner.plan(grid, starts, existing, landmarks);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!r.ok) {
    log(LogLevel::WARN, r.error, 30.0, "view_plan_failed");
    return false;
  }
  bool changed = false;
  // Our tasks not scanned yet whose walls done scans cover now: skipped. Below half the gain
  // a new scan needs (hysteresis: a place planned with just the minimum gain is not dropped
  // and planned again as the grid changes by a few cells).
  const int min_gain = (planner.minGain(r.wall_cells) + 1) / 2;
  std::vector<ScanTask> kept;
  for (size_t k = 0; k < own; ++k) {
    const ScanTask& t = (*tasks)[k];
    const bool open =
        !done_.count(t.id) && t.state != ScanTask::FAILED && t.state != ScanTask::DONE;
    if (open && r.existing_remaining[k] < min_gain) {
      log(LogLevel::INFO,
          formatString("task %u at (%.2f, %.2f) skipped: done scans cover its walls (%d new "
                       "wall cells left, < %d)",
                       t.id, t.place.x, t.place.y, r.existing_remaining[k], min_gain));
      changed = true;
      continue;
    }
    kept.push_back(t);
  }
  for (const auto& s : r.scans) {
    ScanTask t;
    t.id = (*next_id)++;
    t.place = s.pose;
    t.group = static_cast<uint32_t>(step);  // exploration step of detection (Alg. 5.3 groups)
    t.detection_time = now;
    t.master = robot_;
    t.state = ScanTask::OPEN;
    kept.push_back(t);
    changed = true;
    log(LogLevel::INFO,
        formatString("scan place %u at (%.2f, %.2f) heading %.2f: %d new wall cells%s", t.id,
                     t.place.x, t.place.y, t.place.theta, s.new_cells,
                     s.landmarks ? ", faces a landmark" : ""));
  }
  if (changed) {
    *tasks = std::move(kept);
    peer_dirty_ = true;
    log(LogLevel::INFO,
        formatString("view plan: %d wall cells, %d covered by %zu existing scans, %d after %zu "
                     "new (%d places, %.0f ms)",
                     r.wall_cells, r.covered_before, existing.size(), r.covered_after,
                     r.scans.size(), r.candidates, ms));
  }
  return changed;
}

}  // namespace exploration
}  // namespace coop_mapping
