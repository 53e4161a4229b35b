// The master's exploration loop (Figs. 4.6 / 4.7, 5.2): see master_exploration_loop.h.
#include "coop_mapping/exploration/master_exploration_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "coop_mapping/allocation/allocation.h"
#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/frontier.h"
#include "coop_mapping/exploration/path_centring.h"

namespace coop_mapping {
namespace exploration {

const char* masterStateName(MasterState s) {
  static const char* names[] = {"wait_input", "sweeping", "planning",
                                "navigating", "waiting",  "done"};
  return names[static_cast<int>(s)];
}

/// What the master knows about a peer master.
struct MasterExplorationLoop::Peer {
  bool up = true;
  bool seen_up = false;  ///< reported up once: a peer not started yet is not "down" (3.2)
  bool has_target = false;
  Point2D target;
  bool has_pose = false;
  Pose2D pose;
  double pose_stamp = 0.0;
  bool has_ack = false;
  double ack_stamp = 0.0;     ///< sender's stamp of the newest acknowledgement applied
  double ack_received = 0.0;  ///< when it arrived (reservations expire without refresh)
};

/// What the master adds to the NavigationSupervisor of one navigation (beyond the thesis): the
/// regional checks every second, the blocked-path replans of one target and the back-off after
/// getting stuck. Times are the loop's clock.
struct MasterExplorationLoop::NavSupervision {
  explicit NavSupervision(const MasterNavParams& p) : params(p) {}
  MasterNavParams params;
  double last_check = 0.0;
  double backup_until = 0.0;
  bool backup = false;
  // Blocked-path replans per target (within 2 m) since the last progress: a master that
  // alternates between targets whose paths are all blocked in turn (a wall seen and then
  // cleared again by rays through a thin or broken wall) gives each of them up, instead of
  // driving between them for ever (seen on willow in coop_sim: 10,000 s).
  struct BlockedTarget {
    Point2D target;
    int replans = 0;
  };
  std::vector<BlockedTarget> blocked;

  void shift(double gap) {
    last_check += gap;
    if (backup) backup_until += gap;
  }
  /// A replan because the path ran into an obstacle: true when the target is to be given up.
  bool blockedReplan(const Point2D& target) {
    for (auto it = blocked.begin(); it != blocked.end(); ++it) {
      if (distance(target, it->target) > 2.0) continue;
      it->target = target;
      if (++it->replans < params.max_blocked_replans) return false;
      blocked.erase(it);
      return true;
    }
    blocked.push_back(BlockedTarget{target, 1});
    return blocked.back().replans >= params.max_blocked_replans;
  }
  /// Progress (a target reached or seen on the way, failures forgiven): the counts start again.
  void clearBlocked() { blocked.clear(); }
};

navigation::SupervisorParams masterSupervisorParams(const FollowerParams& follower,
                                                    const MasterNavParams& nav) {
  navigation::SupervisorParams p;
  p.follower = follower;
  p.stuck_time = nav.stuck_timeout;
  p.progress_distance = 0.3;
  p.progress_turn = 1e9;         // turning on the spot is no progress towards the target
  p.blocked_is_progress = true;  // stopped for an obstacle / robot is not stuck
  p.stuck_backs_off = false;     // the loop gives the target up, then backs off
  p.replan_after = 0.0;          // blocked: wait (a peer moves on) until blocked_timeout
  p.blocked_timeout = nav.blocked_timeout;
  p.budget = 0.0;  // per path: start()
  return p;
}

MasterExplorationLoop::MasterExplorationLoop(const MasterLoopParams& params, LogSink log)
    : params_(params), log_(std::move(log)) {
  speed_ = params_.follower.max_linear;
  grid_ = std::make_unique<OccupancyGrid>(params_.grid);
  std::string err;
  auto strategy = makeStrategy(params_.strategy, &err);
  if (!strategy) {
    this->log(LogLevel::ERROR, err + ": the frontier strategy instead");
    StrategyParams sp = params_.strategy;
    sp.name = "frontier";
    strategy = makeStrategy(sp, &err);
  }
  planner_ = std::make_unique<ExplorationPlanner>(params_.planner, std::move(strategy));
  supervisor_ =
      navigation::NavigationSupervisor(masterSupervisorParams(params_.follower, params_.nav));
  inflation_ = inflationOffsets(*grid_, params_.planner.traversability);
  scan_planning_ = std::make_unique<MasterScanPlanning>(params_.scan_planning, params_.robot, log_);
  nav_ = std::make_unique<NavSupervision>(params_.nav);
  for (const auto& p : params_.peers)
    if (p != params_.robot) peers_[p] = Peer{};
}

MasterExplorationLoop::~MasterExplorationLoop() = default;

void MasterExplorationLoop::log(LogLevel level, const std::string& text, double throttle,
                                const char* key) {
  if (log_) log_(LogLine{level, text, throttle, key});
}

MasterOutbox MasterExplorationLoop::takeOutbox() {
  MasterOutbox o = std::move(out_);
  out_ = MasterOutbox{};
  return o;
}

bool MasterExplorationLoop::peerUp(const std::string& peer) const {
  auto it = peers_.find(peer);
  return it != peers_.end() && it->second.up;
}

std::vector<std::string> MasterExplorationLoop::peersUp() const {
  std::vector<std::string> out;
  for (const auto& kv : peers_)
    if (kv.second.up) out.push_back(kv.first);
  return out;
}

// ---------------------------------------------------------------------------------------- inputs
void MasterExplorationLoop::onOdometry(const Pose2D& p, double stamp, double now) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta) ||
      !std::isfinite(stamp)) {
    log(LogLevel::WARN, "odometry with a non-finite pose ignored", 5.0, "odom_nan");
    return;
  }
  odom_pose_ = p;
  have_odom_ = true;
  // Driven time: the sim time the driver integrated motion over (it steps at most
  // driver_max_step per odometry message, odete_sim 0.2 s). A driver the loaded machine starves
  // steps rarely and its robot falls behind the clock; the stuck and navigation timeouts count
  // this time, not the clock's, so a slow driver is not a robot that is stuck.
  if (odom_stamped_ && stamp > last_odom_stamp_)
    driven_s_ += std::min(stamp - last_odom_stamp_, params_.nav.driver_max_step);
  if (!odom_stamped_ || stamp > last_odom_stamp_) last_odom_stamp_ = stamp;
  odom_stamped_ = true;
  last_odom_received_ = now;
}

bool MasterExplorationLoop::odomFresh(double now) const {
  return have_odom_ && now - last_odom_received_ < 5.0;
}

double MasterExplorationLoop::elapsed(double since, double driven_since, double now) const {
  const double sim = now - since;
  // odometry heard within the last 5 s: the driven time (never more than the clock's)
  return odomFresh(now) ? std::min(sim, driven_s_ - driven_since) : sim;
}

Pose2D MasterExplorationLoop::progressPose(const Pose2D& pose, double now) const {
  // Progress is measured on the odometry (the same messages as the driven time) while it is
  // heard: the caller's pose of a starved node may be seconds old, and a frozen pose looked
  // like a robot that does not move ("stuck").
  return odomFresh(now) ? odom_pose_ : pose;
}

void MasterExplorationLoop::onScan(const Pose2D& lp, const LaserScan2D& scan,
                                   const std::optional<Pose2D>& base_pose, double now) {
  if (!std::isfinite(lp.x) || !std::isfinite(lp.y) || !std::isfinite(lp.theta)) {
    log(LogLevel::WARN, "scan with a non-finite sensor pose ignored", 5.0, "scan_nan");
    return;
  }
  if (scan.ranges.empty()) {
    log(LogLevel::WARN, "scan without beams ignored", 5.0, "scan_empty");
    return;
  }
  const double r = params_.max_insert_range;
  ensureGridContains(Point2D{lp.x - r, lp.y - r}, Point2D{lp.x + r, lp.y + r});
  grid_->insertScan(lp, scan);
  have_scan_ = true;
  // obstacles in the base frame for the follower's stop check
  if (base_pose && std::isfinite(base_pose->x) && std::isfinite(base_pose->y) &&
      std::isfinite(base_pose->theta)) {
    const Pose2D& base = *base_pose;
    grid_->clearDisc(Point2D{base.x, base.y}, params_.planner.traversability.robot_radius);
    if (own_trail_.empty() || distance(own_trail_.back(), Point2D{base.x, base.y}) >= 0.3) {
      own_trail_.push_back(Point2D{base.x, base.y});
      while (own_trail_.size() > 400) own_trail_.pop_front();  // the last ~120 m
    }
    obstacles_base_.clear();
    const double c = std::cos(base.theta), s = std::sin(base.theta);
    for (size_t i = 0; i < scan.ranges.size(); ++i) {
      const double d = scan.ranges[i];
      if (!std::isfinite(d) || d < scan.range_min) continue;
      const double a = lp.theta + scan.angle_min + i * scan.angle_increment;
      const double wx = lp.x + d * std::cos(a) - base.x, wy = lp.y + d * std::sin(a) - base.y;
      obstacles_base_.push_back(Point2D{c * wx + s * wy, -s * wx + c * wy});
    }
    obstacle_memory_.add(base, obstacles_base_, now);
  }
  // edge maps (map ID 0): the sweep's scans from the scanning position; while driving the
  // latest scan with its own pose
  if (state_ == MasterState::SWEEPING) {
    sweep_edges_.scan_pose = lp;
    appendScanToEdgeMap(lp, scan, grid_->resolution(), &sweep_edges_);
  } else if (state_ == MasterState::NAVIGATING) {
    drive_edges_ = EdgeMapData{};
    drive_edges_.scan_pose = lp;
    appendScanToEdgeMap(lp, scan, grid_->resolution(), &drive_edges_);
  }
}

bool MasterExplorationLoop::setGrid(const OccupancyGrid& grid) {
  if (grid.size() == 0 || !(grid.resolution() > 0.0)) {  // (OccupancyGrid holds >= 1 cell)
    log(LogLevel::WARN, "grid without cells rejected: the map is kept");
    return false;
  }
  *grid_ = grid;
  inflation_ = inflationOffsets(*grid_, params_.planner.traversability);
  have_scan_ = true;
  return true;
}

void MasterExplorationLoop::onLandmarks(const std::vector<Landmark2D>& landmarks, double now) {
  landmarks_ = landmarks;
  if (!have_landmarks_) log(LogLevel::INFO, "feature map received, E^l (eq. 4.3) in use");
  have_landmarks_ = true;
  // each newly extracted feature is an event of the dynamic strategy (5.4.3)
  std::vector<StrategyEvent> events;
  for (size_t i = landmarks_seen_; i < landmarks_.size(); ++i)
    events.push_back(StrategyEvent{StrategyEventType::FEATURE_EXTRACTED, params_.robot,
                                   Point2D{landmarks_[i].x, landmarks_[i].y}, -1, now});
  landmarks_seen_ = std::max(landmarks_seen_, landmarks_.size());
  if (!events.empty()) {
    for (const auto& e : events) planner_->strategy().onEvent(e);
    sendAcknowledgement(events, now);
  }
}

// -------------------------------------------------------------------------------- master approach
bool MasterExplorationLoop::isSlave(const std::string& name) const {
  if (std::find(params_.slaves.begin(), params_.slaves.end(), name) != params_.slaves.end())
    return true;
  return std::any_of(params_.peer_slaves.begin(), params_.peer_slaves.end(), [&](const auto& kv) {
    return std::find(kv.second.begin(), kv.second.end(), name) != kv.second.end();
  });
}

bool MasterExplorationLoop::isPeer(const std::string& name) const { return peers_.count(name) > 0; }

void MasterExplorationLoop::onSlavePosition(const std::string& slave, const Point2D& p) {
  if (!isSlave(slave) || !std::isfinite(p.x) || !std::isfinite(p.y)) return;
  slave_positions_[slave] = p;
  clearRobotTrail(slave, p);
}

void MasterExplorationLoop::onSlaveReport(const std::string& slave,
                                          const std::vector<ScanTask>& tasks) {
  if (!isSlave(slave)) return;
  // A slave's acknowledgement with a task FAILED: it gave the task up after its retries and
  // no live peer took it (slave_agent). Marked failed in our list: the task list tells the
  // slaves and the monitor that nobody will scan it (the run ends instead of waiting for it).
  for (const auto& t : tasks) {
    if (t.state != ScanTask::FAILED || (!t.master.empty() && t.master != params_.robot)) continue;
    auto mine =
        std::find_if(tasks_.begin(), tasks_.end(), [&](const ScanTask& m) { return m.id == t.id; });
    if (mine == tasks_.end()) {
      log(LogLevel::WARN,
          formatString("%s reports task %u failed, which is not in our list: ignored",
                       slave.c_str(), t.id),
          10.0, "unknown_task");
      continue;
    }
    if (mine->state == ScanTask::FAILED) continue;
    mine->state = ScanTask::FAILED;
    tasks_dirty_ = true;
    log(LogLevel::WARN,
        formatString("%s reports task %u at (%.2f, %.2f) failed for good: not scanned",
                     slave.c_str(), mine->id, mine->place.x, mine->place.y));
  }
}

void MasterExplorationLoop::onPeerPose(const std::string& source, const Pose2D& pose, double now) {
  auto it = peers_.find(source);
  if (it == peers_.end()) return;
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y)) {
    log(LogLevel::WARN, formatString("position from %s is not finite: ignored", source.c_str()));
    return;
  }
  Peer& peer = it->second;
  peer.up = true;
  peer.pose = Pose2D{pose.x, pose.y, std::isfinite(pose.theta) ? pose.theta : 0.0};
  peer.has_pose = true;
  peer.pose_stamp = now;
  planner_->strategy().updateMember(TeamMember{source, peer.pose, speed_, true});
  clearRobotTrail(source, Point2D{pose.x, pose.y});
}

void MasterExplorationLoop::onPeerAcknowledgement(const std::string& source,
                                                  const Acknowledgement& ack, double now) {
  auto it = peers_.find(source);
  if (it == peers_.end()) return;
  if (!std::isfinite(ack.target.x) || !std::isfinite(ack.target.y)) {
    log(LogLevel::WARN, formatString("position from %s is not finite: ignored", source.c_str()));
    return;
  }
  Peer& peer = it->second;
  peer.up = true;
  // The responder may re-order after a reschedule: only the newest acknowledgement counts.
  if (peer.has_ack && ack.stamp < peer.ack_stamp) {
    log(LogLevel::INFO, formatString("stale acknowledgement from %s ignored", source.c_str()));
    return;
  }
  peer.has_ack = true;
  peer.ack_stamp = ack.stamp;
  peer.ack_received = now;
  // Receive acknowledgement (Fig. 5.2 step 2a): the sender's next target; the E^cor exclusion
  // deletes it and every target in its sensor range from our list at the next evaluation.
  for (auto e : ack.events) {
    e.robot = source;
    planner_->strategy().onEvent(e);
  }
  if (!ack.events.empty())
    log(LogLevel::DEBUG,
        formatString("%zu strategy events from %s", ack.events.size(), source.c_str()));
  if (ack.release) {
    log(LogLevel::INFO, formatString("%s holds no target now", source.c_str()));
    peer.has_target = false;
    return;
  }
  peer.has_target = true;
  peer.target = ack.target;
  log(LogLevel::INFO, formatString("%s acknowledged target (%.2f, %.2f)", source.c_str(),
                                   ack.target.x, ack.target.y));
  // both chose neighbouring targets at the same time: the larger name yields and replans
  if (has_target_ && (state_ == MasterState::NAVIGATING || state_ == MasterState::PLANNING) &&
      params_.robot > source && distance(peer.target, target_) <= params_.coordination_range) {
    log(LogLevel::INFO, formatString("%s acknowledged a target %.1f m from ours: replanning",
                                     source.c_str(), distance(peer.target, target_)));
    stop();
    has_target_ = false;
    setState(MasterState::PLANNING, "target taken by " + source);
  }
}

void MasterExplorationLoop::onPeerScanPlaces(const std::string& peer,
                                             const std::vector<ScanTask>& tasks) {
  if (!isPeer(peer)) return;
  scan_planning_->onPeerTasks(peer, tasks);
}

void MasterExplorationLoop::onScanResult(const std::string& master, uint32_t task_id) {
  scan_planning_->onScanResult(master, task_id);
}

void MasterExplorationLoop::onPeerEdgeMap(const std::string& source, const EdgeMapData& d) {
  if (!isPeer(source)) return;
  if (!std::isfinite(d.scan_pose.x) || !std::isfinite(d.scan_pose.y)) {
    log(LogLevel::WARN,
        formatString("edge map from %s rejected: scanning position not finite", source.c_str()));
    return;
  }
  // Receive edge map + scanning position: reconstruct by ray casting and fuse (5.2.1).
  Point2D lo{d.scan_pose.x, d.scan_pose.y}, hi = lo;
  for (const auto* pts : {&d.obstacles, &d.free_ends})
    for (const auto& q : *pts) {
      if (!std::isfinite(q.x) || !std::isfinite(q.y)) continue;
      lo = Point2D{std::min(lo.x, q.x), std::min(lo.y, q.y)};
      hi = Point2D{std::max(hi.x, q.x), std::max(hi.y, q.y)};
    }
  ensureGridContains(lo, hi);
  grid_->insertEdgeMap(Point2D{d.scan_pose.x, d.scan_pose.y}, d.obstacles, d.free_ends);
  // The peer's laser saw our body where it stood: that floor is free (its range + our radius).
  clearOwnTrail(Point2D{d.scan_pose.x, d.scan_pose.y},
                (std::isfinite(d.sensor_range) ? std::min(d.sensor_range, 30.0) : 8.0) + 1.0);
}

void MasterExplorationLoop::ensureGridContains(const Point2D& lo, const Point2D& hi) {
  if (!params_.grid_grow) return;
  const double margin =
      1.0;  // a cell ring of unknown around everything seen keeps frontiers closed
  const auto g = grid_->growToContain(Point2D{lo.x - margin, lo.y - margin},
                                      Point2D{hi.x + margin, hi.y + margin}, params_.growth_chunk,
                                      params_.max_size);
  if (g.grew) {
    const auto& p = grid_->params();
    log(LogLevel::INFO,
        formatString("grid grown to %.0f x %.0f m (origin %.1f, %.1f)", p.width * p.resolution,
                     p.height * p.resolution, p.origin_x, p.origin_y));
  }
  if (g.clipped && !grid_clipped_warned_) {
    grid_clipped_warned_ = true;
    log(LogLevel::WARN,
        formatString("the map reaches ~max_size (%.0f m per side): the grid stops growing there",
                     params_.max_size));
  }
}

void MasterExplorationLoop::clearRobotTrail(const std::string& robot, const Point2D& p) {
  if (!(params_.trail_clear_radius > 0.0)) return;
  auto it = last_reported_.find(robot);
  if (it == last_reported_.end()) {
    last_reported_[robot] = p;
    return;
  }
  // The way from the trail's start to the reported position, but not the robot's body there
  // now (keep radius: body 0.40 m + a cell); a robot standing still clears nothing. A jump of
  // more than 5 m between two reports (a lost position, a restart) is no trail.
  const double d = distance(it->second, p);
  if (d >= 5.0) {
    it->second = p;
    return;
  }
  const double r = params_.trail_clear_radius;
  grid_->clearTrail(it->second, p, r, r + 0.35);
  // The trail starts anew once the robot is clear of its start (its cells there are cleared).
  if (d >= 2.0 * r + 0.35) it->second = p;
}

void MasterExplorationLoop::clearOwnTrail(const Point2D& near, double range) {
  if (!(params_.trail_clear_radius > 0.0)) return;
  for (size_t i = 1; i < own_trail_.size(); ++i)
    if (distance(own_trail_[i], near) <= range)
      grid_->clearTrail(own_trail_[i - 1], own_trail_[i], params_.trail_clear_radius);
}

void MasterExplorationLoop::onTeamStatus(const std::vector<std::pair<std::string, bool>>& robots,
                                         double now) {
  for (const auto& r : robots) {
    auto it = peers_.find(r.first);
    if (it == peers_.end()) continue;
    Peer& peer = it->second;
    if (r.second) peer.seen_up = true;
    // A peer that was never up has not started yet (a large launch takes a while): only one
    // that was up and went silent is taken over.
    if (peer.up && !r.second && peer.seen_up) {
      // 3.2: the survivor explores what is left, including the other's share, and takes over
      // its slaves.
      log(LogLevel::WARN,
          formatString("coordinator declared %s down: taking over its share and slaves",
                       r.first.c_str()));
      peer.up = false;
      peer.has_target = false;
      planner_->strategy().onEvent(
          StrategyEvent{StrategyEventType::ROBOT_DOWN, r.first, {}, -1, now});
      planner_->strategy().updateMember(TeamMember{r.first, peer.pose, speed_, false});
      for (const auto& sl : params_.peer_slaves[r.first])
        if (std::find(params_.slaves.begin(), params_.slaves.end(), sl) == params_.slaves.end())
          params_.slaves.push_back(sl);
      tasks_dirty_ = true;
      if (state_ == MasterState::DONE || state_ == MasterState::WAITING)
        setState(MasterState::PLANNING, r.first + " down");
    } else if (!peer.up && r.second) {
      log(LogLevel::INFO, formatString("%s is up again", r.first.c_str()));
      peer.up = true;
      planner_->strategy().updateMember(TeamMember{r.first, peer.pose, speed_, true});
    }
  }
}

std::vector<Reservation> MasterExplorationLoop::reservations(double now) const {
  std::vector<Reservation> out;
  for (const auto& kv : peers_)
    if (kv.second.up && kv.second.has_target &&
        now - kv.second.ack_received <= params_.reservation_timeout)
      out.push_back(Reservation{kv.first, kv.second.target, params_.coordination_range});
  return out;
}

void MasterExplorationLoop::sendAcknowledgement(const std::vector<StrategyEvent>& events,
                                                double now) {
  last_ack_sent_ = now;
  Acknowledgement a;
  a.stamp = now;
  if (has_target_)
    a.target = target_;
  else if (have_pose_)
    a.target = Point2D{pose_.x, pose_.y};
  a.events = events;
  a.release = !has_target_;
  out_.acks.emplace_back(std::move(a), peersUp());
}

void MasterExplorationLoop::sendEdgeMap() {
  if (sweep_edges_.obstacles.empty() && sweep_edges_.free_ends.empty()) return;
  out_.edge_maps.emplace_back(sweep_edges_, peersUp());
}

void MasterExplorationLoop::onPositionTimer(double now) {
  if (have_pose_) out_.actual_position = std::make_pair(pose_, peersUp());
  // refresh the acknowledgement so that the peer's reservation of our target does not expire
  if (now - last_ack_sent_ >= params_.ack_refresh) sendAcknowledgement({}, now);
}

void MasterExplorationLoop::onEdgeMapTimer(double /*now*/) {
  if (state_ != MasterState::NAVIGATING ||
      (drive_edges_.obstacles.empty() && drive_edges_.free_ends.empty()))
    return;
  out_.edge_maps.emplace_back(drive_edges_, peersUp());
  drive_edges_ = EdgeMapData{};
}

void MasterExplorationLoop::onTaskTimer(double now) {
  planScanPlaces(now);
  sendTasksToSlaves(now);
}

void MasterExplorationLoop::sendTasksIfDirty(double now) {
  if (tasks_dirty_) sendTasksToSlaves(now);
}

void MasterExplorationLoop::recordTask(double now) {
  if (scan_planning_->enabled()) return;  // the view planner chooses the places
  if (!have_pose_) return;
  for (const auto& t : tasks_)
    if (std::hypot(t.place.x - pose_.x, t.place.y - pose_.y) < params_.task_spacing) return;
  ScanTask t;
  t.id = next_task_id_++;
  t.place = pose_;
  t.group = static_cast<uint32_t>(step_);  // exploration step of detection
  t.detection_time = now;
  t.master = params_.robot;
  t.state = ScanTask::OPEN;
  tasks_.push_back(t);
  tasks_dirty_ = true;
}

void MasterExplorationLoop::planScanPlaces(double now) {
  // View planning (master_scan_planning.h): places reachable from us and every slave we know.
  if (!scan_planning_->enabled()) return;
  std::vector<Point2D> starts;
  if (have_pose_) starts.push_back({pose_.x, pose_.y});
  for (const auto& kv : slave_positions_) starts.push_back(kv.second);
  std::vector<Point2D> robots = starts;
  for (const auto& kv : peers_)
    if (kv.second.has_pose) robots.push_back({kv.second.pose.x, kv.second.pose.y});
  if (scan_planning_->update(*grid_, starts, robots, landmarks_, step_, now, &tasks_,
                             &next_task_id_, state_ != MasterState::DONE))
    tasks_dirty_ = true;
  if (!have_pose_ || !scan_planning_->peerMessageDue(now)) return;
  out_.scan_places = std::make_pair(pose_, scan_planning_->peerMessage(tasks_));
  out_.scan_places_to = peersUp();
  scan_planning_->peerMessageSent(now);
}

void MasterExplorationLoop::allocateCentralized(TaskListOut* list) {
  // Alg. 5.2 (allocation library): the master computes every slave's list itself.
  const auto& slaves = params_.slaves;
  std::vector<allocation::AllocTask> at;
  for (const auto& t : tasks_)
    if (t.state != ScanTask::FAILED)
      at.push_back(allocation::AllocTask{t.id, {t.place.x, t.place.y}, t.group, t.detection_time});
  std::vector<allocation::AllocSlave> as;
  for (const auto& s : slaves) {
    auto it = slave_positions_.find(s);
    allocation::Point2 p =
        it != slave_positions_.end()
            ? allocation::Point2{it->second.x, it->second.y}
            : allocation::Point2{have_pose_ ? pose_.x : 0.0, have_pose_ ? pose_.y : 0.0};
    as.push_back(allocation::AllocSlave{s, p, 0.5});
  }
  allocation::AllocationParams ap;
  ap.exploration_start = allocation::Point2{params_.start_pose.x, params_.start_pose.y};
  const auto asg = allocation::allocateCentralized(at, as, ap);
  if (!asg.ok()) {
    log(LogLevel::WARN, formatString("centralized allocation failed: %s", asg.error.c_str()));
    return;
  }
  for (size_t i = 0; i < slaves.size(); ++i)
    for (uint32_t id : asg.lists[i])
      for (auto& t : list->tasks)
        if (t.id == id) {
          t.assigned_slave = slaves[i];
          t.state = ScanTask::ASSIGNED;
          list->commands[i].tasks.push_back(t);
        }
}

void MasterExplorationLoop::sendTasksToSlaves(double now) {
  if (!tasks_dirty_) return;
  tasks_dirty_ = false;
  TaskListOut list;
  list.stamp = now;
  list.tasks = tasks_;
  if (have_pose_) list.master_position = Point2D{pose_.x, pose_.y};
  for (const auto& s : params_.slaves) list.commands.push_back(SlaveCommand{s, {}});
  if (params_.centralized && !params_.slaves.empty()) {
    allocateCentralized(&list);
  } else {
    for (auto& c : list.commands) c.tasks = tasks_;
  }
  out_.task_list = std::move(list);
}

// ------------------------------------------------------------------------------ Fig. 4.6 loop
void MasterExplorationLoop::setState(MasterState s, const std::string& detail) {
  if (s != MasterState::DONE) parking_ = false;
  if (s != state_) {
    log(LogLevel::INFO, formatString("%s -> %s%s%s", masterStateName(state_), masterStateName(s),
                                     detail.empty() ? "" : ": ", detail.c_str()));
    out_.state_changes.push_back(StateChange{state_, s, detail});
  }
  state_ = s;
  detail_ = detail;
}

void MasterExplorationLoop::startSweep(double now) {
  if (!have_pose_) return;
  sweep_turned_ = 0.0;
  sweep_last_yaw_ = pose_.theta;
  captures_done_ = 0;
  sweep_start_ = now;
  sweep_dir_ = 1.0;
  sweep_check_time_ = now;
  sweep_check_driven_ = driven_s_;
  sweep_check_turned_ = 0.0;
  sweep_edges_ = EdgeMapData{};
  sweep_edges_.scan_pose = pose_;
  setState(MasterState::SWEEPING, "step " + std::to_string(step_));
}

void MasterExplorationLoop::shiftTimers(double gap) {
  // Time in which the caller did not run (the clock went on while the machine was busy) is not
  // time in which the robot was commanded: the drivers stop on stale commands.
  nav_->shift(gap);
  supervisor_.shift(gap);
  sweep_start_ += gap;
  sweep_check_time_ += gap;
  ++control_gaps_;
  control_gap_total_ += gap;
  log(LogLevel::INFO,
      formatString("control loop late by %.1f s sim (%d times, %.0f s in all): not counted "
                   "towards the timeouts",
                   gap, control_gaps_, control_gap_total_),
      10.0, "control_gap");
}

void MasterExplorationLoop::tick(double now, const std::optional<Pose2D>& pose) {
  if (controlled_ && now > last_control_) {
    const double gap = (now - last_control_) - 0.1;
    if (gap > params_.nav.control_gap) shiftTimers(gap);
  }
  controlled_ = true;
  last_control_ = now;
  have_pose_ = false;
  if (pose) {
    if (std::isfinite(pose->x) && std::isfinite(pose->y) && std::isfinite(pose->theta)) {
      pose_ = *pose;
      have_pose_ = true;
    } else {
      log(LogLevel::WARN, "robot pose not finite: ignored (the robot stops until a valid one)", 5.0,
          "pose_nan");
    }
  }
  if (!have_scan_ || !have_pose_) {
    if (state_ != MasterState::WAIT_INPUT) stop();
    return;
  }
  switch (state_) {
    case MasterState::WAIT_INPUT:
      startSweep(now);
      break;
    case MasterState::SWEEPING:
      sweep(now);
      break;
    case MasterState::PLANNING:
      if (nav_->backup && now < nav_->backup_until) {  // recovery after getting stuck: back off
        out_.cmd = Velocity{-0.1, 0.0};
        break;
      }
      plan(now);
      break;
    case MasterState::NAVIGATING:
      navigate(now);
      break;
    case MasterState::WAITING:
      stop();
      if (now >= wait_until_) setState(MasterState::PLANNING, "");
      break;
    case MasterState::DONE:
      if (parking_)
        parkStep(now);
      else
        stop();
      if (now >= wait_until_) {  // new regions may arrive with the other's edge maps
        wait_until_ = now + 10.0;
        plan(now);
      }
      break;
  }
}

void MasterExplorationLoop::sweep(double now) {
  sweep_turned_ += std::fabs(normalizeAngle(pose_.theta - sweep_last_yaw_));
  sweep_last_yaw_ = pose_.theta;
  // stereo captures at evenly spaced headings (features for E^l and the FB map)
  const int n = params_.stereo_captures;
  if (n > 0 && captures_done_ < n && sweep_turned_ >= captures_done_ * params_.sweep_angle / n) {
    ++captures_done_;
    ++out_.stereo_captures;
  }
  const double timeout = params_.sweep_angle / params_.sweep_speed * 3.0 + 10.0;
  // Beyond the thesis: the body (its disc is ahead of the wheel axis) can hold the turn on
  // the spot against a door jamb. A turn that does not go on for 2 s goes the other way; held
  // again, the sweep ends there (the laser has seen what it could), not at the timeout.
  // (2 s of driven time: a driver the loaded machine starves is not a held turn)
  bool held = false;
  if (elapsed(sweep_check_time_, sweep_check_driven_, now) >= 2.0) {
    if (sweep_turned_ - sweep_check_turned_ < 0.05) {
      if (sweep_dir_ > 0.0) {
        sweep_dir_ = -1.0;
        log(LogLevel::INFO,
            formatString("sweep: the turn is held at (%.2f, %.2f) after %.0f deg; turning the "
                         "other way",
                         pose_.x, pose_.y, sweep_turned_ * 180.0 / M_PI));
      } else {
        held = true;
        log(LogLevel::WARN,
            formatString("sweep: the turn is held both ways at (%.2f, %.2f); ending the sweep "
                         "after %.0f deg",
                         pose_.x, pose_.y, sweep_turned_ * 180.0 / M_PI));
      }
    }
    sweep_check_time_ = now;
    sweep_check_driven_ = driven_s_;
    sweep_check_turned_ = sweep_turned_;
  }
  if (held || sweep_turned_ >= params_.sweep_angle || now - sweep_start_ > timeout) {
    stop();
    recordTask(now);
    sendEdgeMap();
    setState(MasterState::PLANNING, "");
  } else {
    out_.cmd = Velocity{0.0, sweep_dir_ * params_.sweep_speed};
  }
}

void MasterExplorationLoop::plan(double now) {
  if (!have_pose_) return;
  const bool was_done = state_ == MasterState::DONE;
  StrategyInput in;
  in.self = params_.robot;
  in.time = now;
  in.pose = pose_;
  in.landmarks = have_landmarks_ ? &landmarks_ : nullptr;  // no feature map: E^l neutral
  in.reservations = reservations(now);
  auto& strategy = planner_->strategy();
  for (const auto& kv : peers_)
    if (kv.second.has_pose)
      strategy.updateMember(TeamMember{kv.first, kv.second.pose, speed_, kv.second.up});
  if (step_ == 0 && strategy.team().size() <= 1) {
    std::vector<TeamMember> team{TeamMember{params_.robot, pose_, speed_, true}};
    for (const auto& kv : peers_)
      if (kv.second.has_pose)
        team.push_back(TeamMember{kv.first, kv.second.pose, speed_, kv.second.up});
    strategy.reset(team, params_.robot);
  }
  {
    // The robots' bodies are no walls for the plan (plan_robot_free_radius): their Occupied
    // cells count as free while planning, then are put back (the map keeps what was seen).
    std::vector<std::pair<int, float>> saved;
    const double rf = params_.plan_robot_free_radius;
    if (rf > 0.0) {
      const int r = static_cast<int>(std::ceil(rf / grid_->resolution()));
      for (const Point2D& q : knownRobotPositions(now)) {
        const Cell c = grid_->worldToCell(q);
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const int x = c.x + dx, y = c.y + dy;
            if (!grid_->inBounds(x, y) || grid_->classify(x, y) != CellClass::OCCUPIED ||
                !(distance(grid_->cellToWorld({x, y}), q) < rf))  // cell centre in the disc
              continue;
            saved.emplace_back(grid_->index(x, y), grid_->logOdds(x, y));
            grid_->setLogOdds(x, y, -0.1f);
          }
      }
    }
    last_plan_ = planner_->plan(*grid_, in);
    for (auto it = saved.rbegin(); it != saved.rend(); ++it)
      grid_->setLogOdds(it->first % grid_->width(), it->first / grid_->width(), it->second);
  }
  out_.new_plan = true;
  if (last_plan_.region < 0) {
    if (planNoTarget(now, was_done, in)) plan(now);
    return;
  }
  has_target_ = true;
  target_ = last_plan_.target;
  ++step_;
  sendAcknowledgement(last_plan_.decision.events, now);  // Fig. 4.7: the chosen target
  out_.path = last_plan_.path;
  const navigation::ProgressClock clock = progressClock(now);
  nav_->last_check = now;
  supervisor_.start(
      last_plan_.path, pose_, now,
      last_plan_.path_length_m / params_.follower.max_linear * params_.nav.timeout_factor + 30.0,
      &clock);
  const auto& e = last_plan_.decision.evaluations[last_plan_.region];
  std::ostringstream os;
  os.precision(3);
  os << "target (" << target_.x << ", " << target_.y << ") E^d " << e.e_d << " E^l " << e.e_l
     << " total " << e.total << ", " << last_plan_.reachable_regions << " regions, path "
     << last_plan_.path_length_m << " m";
  setState(MasterState::NAVIGATING, os.str());
}

bool MasterExplorationLoop::planNoTarget(double now, bool was_done, const StrategyInput& in) {
  const auto& events = last_plan_.decision.events;
  const bool had_target = has_target_;
  has_target_ = false;
  if (had_target || !events.empty()) sendAcknowledgement(events, now);
  if (last_plan_.done && !planner_->blacklist().empty() &&
      blacklist_retries_done_ < params_.blacklist_retries) {
    // Beyond the thesis: targets given up after failures (a robot in the way, a slow driver)
    // are the last regions left: they get another chance before the master is done.
    ++blacklist_retries_done_;
    log(LogLevel::WARN,
        formatString("no region left but %zu blacklisted targets: trying them again (%d of %d)",
                     planner_->blacklist().size(), blacklist_retries_done_,
                     params_.blacklist_retries));
    planner_->forgiveFailures();
    nav_->clearBlocked();
    return true;  // plan again
  }
  if (last_plan_.done) {
    // Fig. 4.6 "finished": no frontier this robot can reach is left; what is left is said.
    const std::string left = frontierLeft(last_plan_, *planner_).describe();
    setState(MasterState::DONE, "no reachable frontier: " + left);
    if (!was_done) {
      log(LogLevel::INFO,
          formatString("no reachable frontier left after %d steps: exploration done (%s)", step_,
                       left.c_str()));
      wait_until_ = now + 10.0;
      startParking(now);
    }
    return false;
  }
  wait_until_ = now + params_.wait_period;
  std::string why;
  for (const auto& r : in.reservations)
    why +=
        " " + r.robot + "@(" + std::to_string(r.target.x) + "," + std::to_string(r.target.y) + ")";
  if (!was_done)
    setState(MasterState::WAITING, std::to_string(last_plan_.reachable_regions) +
                                       " regions, none for us now; reserved:" + why);
  return false;
}

void MasterExplorationLoop::fail(const std::string& why) {
  stop();
  planner_->reportFailure(target_);
  log(LogLevel::WARN,
      formatString("navigation to (%.2f, %.2f) failed (%s)%s", target_.x, target_.y, why.c_str(),
                   planner_->isBlacklisted(target_) ? ": blacklisted" : ": next best target"));
  has_target_ = false;
  supervisor_.clear();
  setState(MasterState::PLANNING, why);
}

bool MasterExplorationLoop::pathBlocked(const Pose2D& pose, double now, Point2D* where) {
  // (per path cell: the inflated obstacles of traversabilityMask() at that cell only)
  const Cell here = grid_->worldToCell(Point2D{pose.x, pose.y});
  const auto& path = supervisor_.follower().path();
  // A path the plan led past a robot's body (plan_robot_free_radius) is not blocked by it:
  // the follower stops for the robot (else: plan, "blocked", the same plan, for ever).
  const std::vector<Point2D> robots =
      params_.plan_robot_free_radius > 0.0 ? knownRobotPositions(now) : std::vector<Point2D>{};
  const double near_robot =
      params_.plan_robot_free_radius + params_.planner.traversability.robot_radius + 0.2;
  for (size_t k = supervisor_.follower().progressIndex(); k < path.size(); ++k) {
    const Cell c = grid_->worldToCell(path[k]);
    if (std::abs(c.x - here.x) + std::abs(c.y - here.y) <= 3) continue;
    bool by_robot = false;
    for (const Point2D& q : robots) by_robot = by_robot || distance(q, path[k]) < near_robot;
    if (by_robot) continue;
    if (grid_->inBounds(c) && grid_->classify(c.x, c.y) != CellClass::UNKNOWN &&
        inflatedObstacleAt(*grid_, inflation_, c)) {
      if (where) *where = path[k];
      return true;
    }
  }
  return false;
}

void MasterExplorationLoop::blockedByAWall(double now) {
  if (!(params_.nav.no_go_radius > 0.0) || !grid_) return;
  Point2D w;
  if (!nearestFrontReturn(&w)) return;
  const double c = std::cos(pose_.theta), s = std::sin(pose_.theta);
  const Cell g = grid_->worldToCell(w);
  if (!grid_->inBounds(g) || grid_->classify(g.x, g.y) != CellClass::OCCUPIED) return;
  for (const Point2D& q : knownRobotPositions(now))
    if (distance(q, w) < 1.0) return;  // a robot: it moves on
  const Point2D gap{pose_.x + 0.45 * c, pose_.y + 0.45 * s};
  planner_->addNoGo(gap, params_.nav.no_go_radius);
  log(LogLevel::INFO,
      formatString("no paths through (%.2f, %.2f) any more (radius %.2f m): a wall "
                   "the body did not pass (%zu such places)",
                   gap.x, gap.y, params_.nav.no_go_radius, planner_->noGo().size()));
}

const Point2D* MasterExplorationLoop::nearestFrontReturn(Point2D* world) const {
  const Point2D* nearest = nullptr;
  for (const auto& o : obstacles_base_)
    if (o.x > 0.0 && std::fabs(o.y) < params_.follower.front_half_width &&
        (!nearest || o.x < nearest->x))
      nearest = &o;
  if (nearest && world) {
    const double c = std::cos(pose_.theta), s = std::sin(pose_.theta);
    *world = Point2D{pose_.x + c * nearest->x - s * nearest->y,
                     pose_.y + s * nearest->x + c * nearest->y};
  }
  return nearest;
}

std::string MasterExplorationLoop::frontDetail(double now) const {
  Point2D w;
  const Point2D* nearest = nearestFrontReturn(&w);
  if (!nearest) return "nothing in front now";
  std::string cell = "outside the grid";
  if (grid_) {
    const Cell g = grid_->worldToCell(w);
    if (grid_->inBounds(g)) {
      const CellClass k = grid_->classify(g.x, g.y);
      cell = k == CellClass::OCCUPIED ? "occupied" : k == CellClass::OPEN ? "free" : "unknown";
      cell += " in the grid";
    }
  }
  double robot = std::numeric_limits<double>::infinity();
  for (const Point2D& q : knownRobotPositions(now)) robot = std::min(robot, distance(q, w));
  return formatString("front %.2f m: (%.2f, %.2f) lateral %+.2f m, %s", nearest->x, w.x, w.y,
                      nearest->y, cell.c_str()) +
         (std::isfinite(robot) ? formatString(", nearest robot %.2f m from it", robot) : "");
}

navigation::ProgressClock MasterExplorationLoop::progressClock(double now) const {
  // Progress is measured on the odometry, and the stuck and navigation timeouts count its
  // driven time, while it is heard: the caller's pose of a starved node may be seconds old (a
  // frozen pose looked like a robot that does not move), and a slow driver is not a robot that
  // is stuck.
  navigation::ProgressClock c;
  c.pose = progressPose(pose_, now);
  c.driven = driven_s_;
  c.use_driven = odomFresh(now);
  return c;
}

void MasterExplorationLoop::startParking(double now) {
  parking_ = false;
  if (!(params_.nav.park_radius > 0.0) || !have_pose_) return;
  const Cell start = grid_->worldToCell(Point2D{pose_.x, pose_.y});
  if (!grid_->inBounds(start)) return;
  DistanceTransform dt;
  dt.compute(*grid_, params_.planner.traversability, {start});
  const std::vector<float> clear = occupiedClearance(*grid_);
  const double res = grid_->resolution();
  const float limit = static_cast<float>(params_.nav.park_radius / res);
  // what the parking place keeps away from: the robots and our open scan places
  std::vector<Point2D> avoid;
  for (const auto& kv : slave_positions_) avoid.push_back(kv.second);
  for (const auto& kv : peers_)
    if (kv.second.has_pose) avoid.push_back(Point2D{kv.second.pose.x, kv.second.pose.y});
  for (const auto& t : tasks_)
    if (t.state != ScanTask::DONE && t.state != ScanTask::FAILED)
      avoid.push_back(Point2D{t.place.x, t.place.y});
  const double keep2 = params_.nav.park_keep_away * params_.nav.park_keep_away;
  const auto away = [&](const Point2D& q) {
    for (const auto& a : avoid)
      if ((a.x - q.x) * (a.x - q.x) + (a.y - q.y) * (a.y - q.y) < keep2) return false;
    return true;
  };
  // the widest reachable spot within park_radius of path, away from the robots (ties: nearer)
  Cell best = start;
  float best_clear = clear[grid_->index(start.x, start.y)], best_cost = 0.0f;
  for (int y = 0; y < grid_->height(); ++y)
    for (int x = 0; x < grid_->width(); ++x) {
      const float v = dt.value(Cell{x, y});
      if (!(v <= limit)) continue;
      const float c = clear[grid_->index(x, y)];
      if (!(c > best_clear + 1e-3f || (c > best_clear - 1e-3f && v < best_cost))) continue;
      if (!away(grid_->cellToWorld(Cell{x, y}))) continue;
      best = Cell{x, y};
      best_clear = c;
      best_cost = v;
    }
  const double here = clear[grid_->index(start.x, start.y)];
  if (best == start || best_clear < here + 1.0) return;  // no spot a cell wider near
  std::vector<Point2D> path = cellsToWorld(*grid_, dt.pathTo(best, pose_.theta));
  if (path.size() < 2) return;
  PathCentringParams cp;
  cp.max_shift = params_.planner.centre_shift;
  cp.comfort = params_.planner.traversability.comfort_clearance;
  if (cp.max_shift > 0.0) centrePath(*grid_, cp, &path);
  const navigation::ProgressClock clock = progressClock(now);
  supervisor_.start(path, pose_, now, best_cost * res / params_.follower.max_linear * 3.0 + 30.0,
                    &clock);
  out_.path = path;
  parking_ = true;
  log(LogLevel::INFO,
      formatString("done: making room, parking at (%.2f, %.2f) (clearance %.2f m, here %.2f m, "
                   "path %.1f m)",
                   path.back().x, path.back().y, best_clear * res, here * res, best_cost * res));
}

std::vector<Point2D> MasterExplorationLoop::recentPeerPositions(double now) const {
  std::vector<Point2D> others;
  for (const auto& kv : peers_)
    if (kv.second.up && kv.second.has_pose && now - kv.second.pose_stamp < 5.0)
      others.push_back(Point2D{kv.second.pose.x, kv.second.pose.y});
  return others;
}

std::vector<Point2D> MasterExplorationLoop::knownRobotPositions(double now) const {
  std::vector<Point2D> out = recentPeerPositions(now);
  for (const auto& kv : slave_positions_) out.push_back(kv.second);
  return out;
}

void MasterExplorationLoop::parkStep(double now) {
  const std::vector<Point2D> others = recentPeerPositions(now);
  const navigation::ProgressClock clock = progressClock(now);
  const navigation::NavStep step = supervisor_.step(pose_, obstacles_base_, others, now, &clock);
  switch (step.event) {
    case navigation::NavEvent::ARRIVED:
    case navigation::NavEvent::STUCK:
    case navigation::NavEvent::BUDGET_EXCEEDED:
    case navigation::NavEvent::BLOCKED_TIMEOUT:
      parking_ = false;
      supervisor_.clear();
      stop();
      log(LogLevel::INFO, step.event == navigation::NavEvent::ARRIVED
                              ? formatString("parked at (%.2f, %.2f)", pose_.x, pose_.y)
                              : formatString("parking given up at (%.2f, %.2f): %s", pose_.x,
                                             pose_.y, step.reason.c_str()));
      return;
    default:
      break;
  }
  last_cmd_ = Velocity{step.linear, step.angular};
  out_.cmd = last_cmd_;
}

void MasterExplorationLoop::navigate(double now) {
  const std::vector<Point2D> others = recentPeerPositions(now);
  const navigation::ProgressClock clock = progressClock(now);
  // the returns of the last seconds: a jamb beside the body is out of the laser's view
  const navigation::NavStep step = supervisor_.step(
      pose_, params_.obstacle_memory > 0.0 ? obstacle_memory_.around(pose_, now) : obstacles_base_,
      others, now, &clock);
  if (step.event == navigation::NavEvent::FOLLOWING && !step.reason.empty())
    log(LogLevel::INFO, step.reason);  // a held turn reversed
  if (step.event == navigation::NavEvent::ARRIVED) {
    nav_->clearBlocked();
    stop();
    supervisor_.clear();
    startSweep(now);
    return;
  }
  if (now - nav_->last_check >= 1.0) {
    nav_->last_check = now;
    // early arrival: the target region has been seen on the way (no frontier cell left there)
    // (regional: the frontier cells around the target only, not the whole grid)
    const Cell tc = grid_->worldToCell(target_);
    const int r = std::max(
        1, static_cast<int>(std::ceil(params_.nav.early_arrival_radius / grid_->resolution())));
    if (!frontierWithin(*grid_, tc, r)) {
      nav_->clearBlocked();
      stop();
      supervisor_.clear();
      setState(MasterState::PLANNING, "target region explored on the way");
      return;
    }
    // the path ahead runs into a newly seen obstacle: plan again (not a failure)
    Point2D where;
    if (pathBlocked(pose_, now, &where)) {
      // Beyond the thesis: a target whose every new path runs into an obstacle (typically a
      // frontier behind a gap narrower than the robot) is given up after a few replans. A path
      // blocked beside a robot (its body in the grid; it moves on) does not count.
      bool by_robot = false;
      for (const Point2D& q : knownRobotPositions(now))
        by_robot = by_robot || distance(q, where) < 1.2;
      if (!by_robot && nav_->blockedReplan(target_)) {
        while (!planner_->isBlacklisted(target_)) planner_->reportFailure(target_);
        return fail("path blocked " + std::to_string(params_.nav.max_blocked_replans) +
                    " times since the last target reached");
      }
      stop();
      supervisor_.clear();
      setState(MasterState::PLANNING, "path blocked by a new obstacle");
      return;
    }
  }
  switch (step.event) {
    case navigation::NavEvent::STUCK: {
      nav_->backup = true;
      nav_->backup_until = now + 2.0;
      log(LogLevel::WARN,
          formatString("stuck: no %.1f m in %.1f s driven, at (%.2f, %.2f), last command %.3f "
                       "m/s %.3f rad/s",
                       supervisor_.params().progress_distance, step.still, pose_.x, pose_.y,
                       last_cmd_.linear, last_cmd_.angular));
      return fail("stuck");
    }
    case navigation::NavEvent::BLOCKED_TIMEOUT:
      log(LogLevel::WARN, step.reason + " (" + frontDetail(now) + ")");
      blockedByAWall(now);
      return fail("blocked");
    case navigation::NavEvent::BUDGET_EXCEEDED:
      log(LogLevel::WARN, step.reason);
      return fail("timeout");
    default:
      break;
  }
  last_cmd_ = Velocity{step.linear, step.angular};
  out_.cmd = last_cmd_;
}

}  // namespace exploration
}  // namespace coop_mapping
