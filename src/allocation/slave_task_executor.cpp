// A slave's work on its task list (see slave_task_executor.h).
#include "coop_mapping/allocation/slave_task_executor.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "coop_mapping/allocation/scan_heading.h"
#include "coop_mapping/exploration/path_centring.h"

namespace coop_mapping {
namespace allocation {
namespace ex = exploration;
using Level = ExecLog::Level;

namespace {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

bool finitePose(const ex::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

/// The reachable cell within `radius` of `goal` with the lowest transform value.
std::optional<ex::Cell> reachableNear(const ex::OccupancyGrid& grid,
                                      const ex::DistanceTransform& dt, const ex::Cell& goal,
                                      double radius) {
  if (dt.reachable(goal)) return goal;
  const int r = static_cast<int>(std::ceil(radius / grid.resolution()));
  std::optional<ex::Cell> best;
  double best_v = 0.0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r * r) continue;
      const ex::Cell c{goal.x + dx, goal.y + dy};
      if (!dt.reachable(c)) continue;
      const double v = dt.value(c) + std::hypot(dx, dy);
      if (!best || v < best_v) {
        best = c;
        best_v = v;
      }
    }
  return best;
}

}  // namespace

const char* execStateName(ExecState s) {
  switch (s) {
    case ExecState::IDLE:
      return "idle";
    case ExecState::NAVIGATING:
      return "navigating";
    case ExecState::SCANNING:
      return "scanning";
    case ExecState::DONE:
      return "done";
  }
  return "?";
}

ExecutorParams slaveAgentDefaults() {
  ExecutorParams e;
  e.negotiation.alloc.sensor_range = 3.0;
  e.traversability.robot_radius = 0.65;
  e.traversability.comfort_clearance = 0.9;
  e.traversability.clearance_cost = 3.0;
  e.traversability.footprint_radius = 0.5;
  return e;
}

void readExecutorParams(const std::function<void(const char* key, double* value)>& get,
                        ExecutorParams* e) {
  NegotiationParams& n = e->negotiation;
  const std::pair<const char*, double*> doubles[] = {
      {"sensor_range", &n.alloc.sensor_range},
      {"grid_wait", &e->grid_wait},
      {"peer_wait", &e->peer_wait},
      {"scan_duration", &e->scan_duration},
      {"scan_timeout", &e->scan_timeout},
      {"task_timeout", &e->nav.budget},
      {"replan_after", &e->nav.replan_after},
      {"goal_search", &e->goal_search},
      {"scan_if_blocked_within", &e->scan_if_blocked_within},
      {"robot_avoid_radius", &e->robot_avoid_radius},
      {"replan_laser_range", &e->replan_laser_range},
      {"path_centre_shift", &e->path_centre_shift},
      {"pass_offset", &e->pass_offset},
      {"position_period", &e->position_period},
      {"robot_radius", &e->traversability.robot_radius},
      {"comfort_clearance", &e->traversability.comfort_clearance},
      {"clearance_cost", &e->traversability.clearance_cost},
      {"footprint_clear_radius", &e->traversability.footprint_radius},
      {"obstacle_memory", &e->obstacle_memory},
      {"back_off_time", &e->nav.back_off_time},
      {"stuck_time", &e->nav.stuck_time},
      {"down_grace", &e->down_grace},
      {"face_timeout", &e->face_timeout},
      {"retry_interval", &e->retry_interval},
      {"resend_interval", &n.resend_interval},
      {"quiet_time", &n.quiet_time},
      {"handover_slack", &n.handover_slack}};
  for (const auto& [name, value] : doubles) get(name, value);
  exploration::readFollowerParams(get, &e->nav.follower);
}

std::optional<std::string> checkParams(const ExecutorParams& p) {
  const NegotiationParams& n = p.negotiation;
  if (!(p.position_period > 0))
    return "~control_rate, ~status_rate and ~position_period must be > 0";
  if (!(n.alloc.sensor_range >= 0) || !(p.scan_timeout > 0) || !(p.nav.budget > 0))
    return "~sensor_range >= 0, ~scan_timeout > 0 and ~task_timeout > 0 required";
  if (!(p.nav.stuck_time > 0) || !(p.nav.back_off_time >= 0))
    return "~stuck_time > 0 and ~back_off_time >= 0 required";
  if (!(n.handover_slack >= 0)) return "~handover_slack must be >= 0 (m)";
  const std::string follower = exploration::followerParamsError(p.nav.follower);
  if (!follower.empty()) return "follower: " + follower;
  if (!(p.scan_if_blocked_within >= 0)) return "~scan_if_blocked_within must be >= 0 (m)";
  if (!(p.replan_laser_range >= 0) || !(p.path_centre_shift >= 0) || !(p.pass_offset >= 0))
    return "~replan_laser_range, ~path_centre_shift and ~pass_offset must be >= 0 (m)";
  if (p.max_task_attempts < 1 || !(p.retry_interval >= 0))
    return "~max_task_attempts >= 1 and ~retry_interval >= 0 (s) required";
  if (!parseStrategy(p.variant_name) ||
      (p.variant_name != "distributed" && p.variant_name != "distributed_v1"))
    return "~distributed_variant must be distributed or distributed_v1, not '" + p.variant_name +
           "'";
  return std::nullopt;
}

SlaveTaskExecutor::SlaveTaskExecutor(ExecutorParams params)
    : p_(std::move(params)), nav_(p_.nav), obstacle_memory_(p_.obstacle_memory) {
  if (std::find(p_.team.begin(), p_.team.end(), p_.self) == p_.team.end())
    p_.team.push_back(p_.self);
  p_.negotiation.alloc.cost = [this](const Point2& x, const Point2& y) { return travelCost(x, y); };
  negotiator_ = std::make_unique<Negotiator>(p_.self, p_.negotiation);
  nav_.setReplanner([this](const ex::Pose2D& pose) { return plan(pose, true); });
}

SlaveTaskExecutor::~SlaveTaskExecutor() = default;

void SlaveTaskExecutor::log(Level level, const std::string& text) {
  out_.logs.push_back({level, "slave_agent " + p_.self + ": " + text});
}

ExecOutbox SlaveTaskExecutor::takeOutbox() {
  ExecOutbox out;
  std::swap(out, out_);
  return out;
}

bool SlaveTaskExecutor::inTeam(const std::string& robot) const {
  return std::find(p_.team.begin(), p_.team.end(), robot) != p_.team.end();
}

std::string SlaveTaskExecutor::taskMaster(uint32_t id) const {
  const auto it = tasks_.find(id);
  return it != tasks_.end() && !it->second.master.empty() ? it->second.master : p_.master;
}

// ------------------------------------------------------------------------------------------
// Inputs: command packet, grid, positions, negotiation, liveness
// ------------------------------------------------------------------------------------------
void SlaveTaskExecutor::command(const std::string& source, const std::vector<ExecTask>& tasks,
                                double now) {
  pending_command_.clear();
  for (const ExecTask& t : tasks) {
    if (!std::isfinite(t.place.x) || !std::isfinite(t.place.y)) {
      log(Level::WARN, format("task %u with a non-finite place dropped", t.id));
      continue;
    }
    if (t.state != ExecTask::State::OPEN) continue;  // finished
    pending_command_.push_back(t);
  }
  command_time_ = now;
  command_pending_ = true;
  log(Level::INFO,
      format("command from %s with %zu tasks", source.c_str(), pending_command_.size()));
}

void SlaveTaskExecutor::setGrid(ex::OccupancyGrid grid) {
  grid_ = std::move(grid);
  dt_cache_.clear();
  ++grid_seq_;  // a map update: failed tasks may be reachable now (startNextTask)
}

void SlaveTaskExecutor::robotPosition(const std::string& robot, const Point2& p, double now) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
  robot_positions_[robot] = p;
  robot_seen_[robot] = now;
  negotiator_->setPeerPosition(robot, p);
}

void SlaveTaskExecutor::negotiation(const AllocationMessage& m, double now) {
  log(Level::DEBUG,
      format("negotiation %d from %s seq %llu, %zu tasks", static_cast<int>(m.type), m.from.c_str(),
             static_cast<unsigned long long>(m.seq), m.task_ids.size()));
  negotiator_->receive(m, now);
  if (m.type == AllocationMessage::Type::HANDOVER && m.assignee == p_.self)
    for (uint32_t tid : m.task_ids)
      if (handed_to_me_.insert(tid).second)
        log(Level::INFO, format("%s handed me task %u (I was idle)", m.from.c_str(), tid));
}

void SlaveTaskExecutor::teamStatus(const std::vector<Liveness>& robots, double now,
                                   double wall_now) {
  masterLiveness(robots, wall_now);
  if (negotiator_->started()) peerLiveness(robots, now, wall_now);
}

void SlaveTaskExecutor::masterLiveness(const std::vector<Liveness>& robots, double wall_now) {
  // Our master declared down for down_grace (3.2): the surviving master takes over its
  // slaves; our results go to it. A master never seen up has not started yet.
  for (const auto& r : robots) {
    if (r.robot != p_.master) continue;
    if (r.up) {
      master_seen_up_ = true;
      master_down_since_.reset();
      if (!relay_master_.empty()) {
        log(Level::WARN, format("master %s is up again; results go to it", p_.master.c_str()));
        relay_master_.clear();
      }
      continue;
    }
    if (!master_seen_up_ || !relay_master_.empty()) continue;
    if (!master_down_since_) master_down_since_ = wall_now;
    if (wall_now - *master_down_since_ < p_.down_grace) continue;
    std::string survivor;
    for (const auto& m : p_.masters) {
      if (m == p_.master) continue;
      const bool up = std::any_of(robots.begin(), robots.end(),
                                  [&](const Liveness& l) { return l.robot == m && l.up; });
      if (up || survivor.empty()) survivor = m;
      if (up) break;
    }
    if (survivor.empty()) continue;
    relay_master_ = survivor;
    out_.relay = survivor;
  }
}

void SlaveTaskExecutor::peerLiveness(const std::vector<Liveness>& robots, double now,
                                     double wall_now) {
  // A down report must hold for down_grace (wall time, like the coordinator's own timeouts)
  // before the peer's tasks are taken over: an overloaded robot may miss a VERIFY or two.
  for (const auto& r : robots) {
    if (r.robot == p_.self || !inTeam(r.robot)) continue;
    if (r.up) {
      down_since_.erase(r.robot);
      if (!negotiator_->live().count(r.robot)) {
        log(Level::WARN, format("%s is up again", r.robot.c_str()));
        negotiator_->peerUp(r.robot, now);
      }
      continue;
    }
    auto it = down_since_.emplace(r.robot, wall_now).first;
    if (!negotiator_->live().count(r.robot) || wall_now - it->second < p_.down_grace) continue;
    log(Level::WARN, format("%s is down; taking over its open tasks", r.robot.c_str()));
    negotiator_->peerDown(r.robot, now);
  }
}

void SlaveTaskExecutor::setPosition(const ex::Pose2D& pose) {
  if (finitePose(pose)) negotiator_->setPosition({pose.x, pose.y});
}

std::vector<std::string> SlaveTaskExecutor::positionRecipients() const {
  // The team's live slaves and the master the results go to now (the survivor after a
  // takeover: it plans the scan places and yields to us with our position).
  const std::string master = masterNow();
  std::vector<std::string> to = p_.team, out;
  to.push_back(master);
  for (const auto& r : to) {
    if (r == p_.self || std::find(out.begin(), out.end(), r) != out.end()) continue;
    if (negotiator_->started() && r != master && !negotiator_->live().count(r)) continue;
    out.push_back(r);
  }
  return out;
}

// ------------------------------------------------------------------------------------------
// Allocation
// ------------------------------------------------------------------------------------------
void SlaveTaskExecutor::maybeStartCommand(double now, const std::optional<ex::Pose2D>& pose) {
  if (!command_pending_) return;
  const double waited = now - command_time_;
  if (!grid_ && waited < p_.grid_wait) return;
  // Wait a little for the peers' actual positions (the prediction needs them).
  bool peers_known = true;
  for (const auto& s : p_.team)
    if (s != p_.self && !robot_positions_.count(s)) peers_known = false;
  if (!peers_known && waited < p_.peer_wait) return;
  if (!pose) {
    if (now - last_no_pose_warn_ >= 5.0 || now < last_no_pose_warn_) {
      last_no_pose_warn_ = now;
      log(Level::WARN, "no pose yet (no odom, no tf); waiting");
    }
    return;
  }
  command_pending_ = false;
  if (!grid_) log(Level::WARN, "no grid received; driving straight to the places");

  std::vector<AllocTask> tasks;
  std::vector<uint32_t> mine;
  bool centralized = !pending_command_.empty();
  for (const ExecTask& t : pending_command_) {
    if (t.assigned_slave.empty()) centralized = false;
    if (t.assigned_slave == p_.self) mine.push_back(t.id);
    AllocTask at;
    at.id = t.id;
    at.place = t.place;
    at.group = t.group;
    at.detection_time = t.detection_time;
    tasks.push_back(at);
    tasks_[t.id] = t;
  }
  std::vector<AllocSlave> team;
  for (const auto& s : p_.team) {
    AllocSlave as;
    as.name = s;
    const auto it = robot_positions_.find(s);
    as.position =
        s != p_.self && it != robot_positions_.end() ? it->second : Point2{pose->x, pose->y};
    team.push_back(as);
  }
  std::string err;
  const bool started = centralized ? negotiator_->startWithList(tasks, team, mine, now, &err)
                                   : negotiator_->start(tasks, team, now, &err);
  if (!started) {
    log(Level::ERROR, "task list rejected: " + err);
    return;
  }
  log(Level::INFO, format("%s strategy, %zu tasks in the list, %zu mine",
                          centralized ? "centralized" : p_.variant_name.c_str(), tasks.size(),
                          negotiator_->openTasks().size()));
  if (state_ == ExecState::DONE) state_ = ExecState::IDLE;
}

void SlaveTaskExecutor::flushNegotiator(double now) {
  for (auto& m : negotiator_->poll(now)) {
    log(Level::DEBUG,
        format("negotiation %d to %s seq %llu, %zu tasks", static_cast<int>(m.type), m.to.c_str(),
               static_cast<unsigned long long>(m.seq), m.task_ids.size()));
    out_.messages.push_back(std::move(m));
  }
}

void SlaveTaskExecutor::checkHandover(double now) {
  // 4.3.3: an idle peer gets one of our tasks we are not working on. Checked once a second
  // (each check may cost a distance transform from our position).
  if (last_handover_check_ && now >= *last_handover_check_ && now - *last_handover_check_ < 1.0)
    return;
  last_handover_check_ = now;
  if (const auto h = negotiator_->handOverToIdle(current_, now)) {
    const auto it = tasks_.find(h->task);
    log(Level::INFO, format("%s is idle; handing it task %u at (%.2f, %.2f)", h->to.c_str(),
                            h->task, it != tasks_.end() ? it->second.place.x : 0.0,
                            it != tasks_.end() ? it->second.place.y : 0.0));
    ++handovers_;
  }
}

// ------------------------------------------------------------------------------------------
// Control step
// ------------------------------------------------------------------------------------------
void SlaveTaskExecutor::tick(double now, const std::optional<ex::Pose2D>& pose_in,
                             const std::vector<ex::Point2D>& obstacles) {
  std::optional<ex::Pose2D> pose = pose_in;
  if (pose && (!finitePose(*pose) || !std::isfinite(now))) {
    if (!(now - last_bad_pose_error_ < 5.0 && now >= last_bad_pose_error_)) {
      last_bad_pose_error_ = now;
      log(Level::ERROR, format("non-finite pose (%f, %f, %f) rejected; acting as without a pose",
                               pose->x, pose->y, pose->theta));
    }
    pose.reset();
  }
  if (!std::isfinite(now)) return;  // nothing can be timed
  maybeStartCommand(now, pose);
  flushNegotiator(now);
  if (pose) negotiator_->setPosition({pose->x, pose->y});
  if (pose && negotiator_->started()) checkHandover(now);

  switch (state_) {
    case ExecState::IDLE:
    case ExecState::DONE:
      if (pose && negotiator_->started()) startNextTask(*pose, now);
      break;
    case ExecState::NAVIGATING:
      if (!pose)
        stop();
      else
        navigate(*pose, obstacles, now);
      break;
    case ExecState::SCANNING:
      scanning(now);
      break;
  }
}

std::vector<uint32_t> SlaveTaskExecutor::tasksToDo(double now, std::optional<uint32_t>* waiting) {
  // Own open tasks: never tried (fresh), failed and due for a retry, failed and waiting.
  std::vector<uint32_t> fresh, due;
  for (uint32_t id : negotiator_->openTasks()) {
    if (std::find(failed_.begin(), failed_.end(), id) != failed_.end()) continue;
    if (given_up_.count(id)) {
      // Handed back to us after we gave it up (the peer could not do it either): final.
      giveUp(id, "handed back again", now);
      continue;
    }
    const auto r = retries_.find(id);
    if (r == retries_.end()) {
      fresh.push_back(id);
    } else if (r->second.grid_seq != grid_seq_ || now < r->second.failed_at ||
               now - r->second.failed_at >= p_.retry_interval) {
      due.push_back(id);
    } else if (!*waiting) {
      *waiting = id;
    }
  }
  // Retries come after the other tasks.
  return fresh.empty() ? due : fresh;
}

void SlaveTaskExecutor::startNextTask(const ex::Pose2D& pose, double now) {
  std::optional<uint32_t> waiting;
  const std::vector<uint32_t> open = tasksToDo(now, &waiting);
  if (open.empty()) {
    if (waiting) {
      detail_ =
          "waiting to retry task " + std::to_string(*waiting) + " (" + retries_[*waiting].why + ")";
      if (state_ == ExecState::DONE) state_ = ExecState::IDLE;
      return;
    }
    if (negotiator_->started() && state_ != ExecState::DONE && negotiator_->settled()) {
      log(Level::INFO, format("no task left (%u done)", tasks_done_));
      state_ = ExecState::DONE;
    }
    return;
  }
  // "The slaves perform the tasks in an order taking into account the navigation cost".
  const auto route =
      orderRoute({pose.x, pose.y}, negotiator_->tasks(), open,
                 [this](const Point2& x, const Point2& y) { return travelCost(x, y); });
  const uint32_t id = route.front();
  const auto it = tasks_.find(id);
  if (it == tasks_.end()) return;
  const auto r = retries_.find(id);
  const int attempt = r != retries_.end() ? r->second.attempts + 1 : 1;
  if (r != retries_.end()) {
    ++retries_started_;
    log(Level::WARN,
        format("retrying task %u (attempt %d of %d, goal within %.1f m; last "
               "failure: %s; %s)",
               id, attempt, p_.max_task_attempts, p_.goal_search * attempt, r->second.why.c_str(),
               r->second.grid_seq != grid_seq_ ? "the map was updated since"
                                               : "retry_interval passed"));
  }
  current_ = id;
  goal_ = it->second.place;
  // Attempt k searches k x goal_search around the place for a reachable cell: the place may
  // lie in cells the first grid has as unknown or blocked (where the master stood, a robot
  // parked on it); a scan from nearby still covers it (RoSi sees 8 m).
  goal_radius_ = p_.goal_search * attempt;
  task_start_ = now;
  scan_attempts_ = 0;
  faced_ = false;
  scan_here_ = false;
  face_heading_.reset();
  scan_retry_at_ = -1e300;
  scan_first_try_.reset();
  auto path = plan(pose, false);
  if (!path) path = plan(pose, true);
  if (!path) {
    finishTask(false, "no path", now);
    return;
  }
  nav_.start(*path, pose, now);
  state_ = ExecState::NAVIGATING;
  log(Level::INFO, format("task %u at (%.2f, %.2f)", id, goal_.x, goal_.y));
}

void SlaveTaskExecutor::navigate(const ex::Pose2D& pose, const std::vector<ex::Point2D>& obstacles,
                                 double now) {
  const auto owner = negotiator_->owner(*current_);
  if (!owner || *owner != p_.self) {
    log(Level::INFO,
        format("task %u now belongs to %s", *current_, owner ? owner->c_str() : "nobody"));
    stop();
    nav_.clear();
    current_.reset();
    state_ = ExecState::IDLE;
    return;
  }
  const auto arrived = [&] {
    if (!faced_ && turnToFace(pose, now)) return;
    stop();
    if (now >= scan_retry_at_ && !scan_request_out_) startScan(now);
  };
  if (scan_here_) {
    arrived();
    return;
  }
  if (p_.replan_laser_range > 0.0) {
    laser_world_.clear();
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    for (const auto& o : obstacles)
      if (std::hypot(o.x, o.y) <= p_.replan_laser_range)
        laser_world_.push_back({pose.x + c * o.x - s * o.y, pose.y + s * o.x + c * o.y});
  }
  // with the returns of the last seconds: a jamb beside the body is out of the laser's view
  const bool memory = p_.obstacle_memory > 0.0;
  if (memory) obstacle_memory_.add(pose, obstacles, now);
  nav_.setKnownRobots(knownRobots(now));  // their returns keep the narrow front box
  const navigation::NavStep step =
      nav_.step(pose, memory ? obstacle_memory_.around(pose, now) : obstacles,
                higherPriorityRobots(now), now);
  switch (step.event) {
    case navigation::NavEvent::BUDGET_EXCEEDED:
      finishTask(false, "navigation timeout", now);
      return;
    case navigation::NavEvent::ARRIVED:
      arrived();
      return;
    case navigation::NavEvent::STUCK:
      log(Level::INFO, step.reason);
      break;
    case navigation::NavEvent::REPLAN_AROUND_ROBOTS:
    case navigation::NavEvent::OBSTACLE_AHEAD: {
      const double d = std::hypot(pose.x - goal_.x, pose.y - goal_.y);
      if (d <= p_.scan_if_blocked_within) {
        // Something stands on or before the place (a master parked on its last task place, a
        // dead robot): driving round it again and again reaches nothing; RoSi sees 8 m.
        log(Level::INFO,
            format("task %u: blocked %.1f m from its place by %s; scanning from here", *current_, d,
                   step.event == navigation::NavEvent::OBSTACLE_AHEAD ? "an obstacle" : "a robot"));
        scan_here_ = true;
        nav_.clear();
        arrived();
        return;
      }
      log(Level::INFO, step.reason);
      break;
    }
    default:
      if (step.event == navigation::NavEvent::FOLLOWING && !step.reason.empty())
        log(Level::INFO, step.reason);  // a held turn reversed
      break;
  }
  out_.cmds.push_back({step.linear, step.angular});
}

void SlaveTaskExecutor::scanning(double now) {
  if (scan_received_) return;  // the result is in; the node waits for its scanning pose
  if (now - scan_start_ <= p_.scan_timeout) return;
  if (scan_attempts_ < p_.max_scan_attempts) {  // the result was lost: scan again from here
    log(Level::WARN, format("no RoSi result for task %u after %.0f s; scanning again", *current_,
                            p_.scan_timeout));
    state_ = ExecState::NAVIGATING;
    scan_retry_at_ = now;
  } else {
    finishTask(false, "scan timeout", now);
  }
}

// ------------------------------------------------------------------------------------------
// Facing and scanning
// ------------------------------------------------------------------------------------------
void SlaveTaskExecutor::chooseFaceHeading(const ex::Pose2D& pose, double now) {
  face_start_ = task_start_;  // once per place
  const auto& g = *grid_;
  const auto visible = [&g](const Point2& from, const Point2& to) {
    // Free cells along the ray, up to 0.3 m short of the landmark (it sits in a wall).
    const double d = std::hypot(to.x - from.x, to.y - from.y);
    const double step = 0.5 * g.resolution();
    for (double s = 0.0; s < d - 0.3; s += step) {
      const ex::Cell c =
          g.worldToCell({from.x + (to.x - from.x) * s / d, from.y + (to.y - from.y) * s / d});
      if (!g.inBounds(c) || g.classify(c.x, c.y) == ex::CellClass::OCCUPIED) return false;
    }
    return true;
  };
  face_heading_ = scanHeading({pose.x, pose.y}, pose.theta, landmarks_, visible);
  if (face_heading_)
    log(Level::INFO, format("turning from %.2f to %.2f rad to face a known landmark before the "
                            "scan",
                            pose.theta, *face_heading_));
  face_turn_start_ = now;
}

bool SlaveTaskExecutor::turnToFace(const ex::Pose2D& pose, double now) {
  // RoSi sees features 2-8 m away in a 100 deg cone ahead (Alg. 6.4): face a known landmark
  // so the EKF gets a correction from this scan (scan_heading.h). True while turning.
  // The task's heading first: the master's view planner chose the place for what the RoSi
  // cone sees in that direction (master_scan_planning.h); it favours headings facing landmarks.
  if (p_.face_task_heading && !face_heading_ && face_start_ != task_start_ && current_) {
    const auto it = tasks_.find(*current_);
    if (it != tasks_.end() && std::isfinite(it->second.heading)) {
      face_start_ = task_start_;  // once per place
      face_heading_ = it->second.heading;
      face_turn_start_ = now;
      log(Level::INFO, format("turning from %.2f to the task's heading %.2f rad before the scan",
                              pose.theta, *face_heading_));
    }
  }
  if (!face_heading_ && (!p_.face_landmark || landmarks_.empty() || !grid_)) {
    faced_ = true;
    return false;
  }
  if (!face_heading_ && face_start_ != task_start_) chooseFaceHeading(pose, now);
  if (!face_heading_) {
    faced_ = true;
    return false;
  }
  const double err = ex::normalizeAngle(*face_heading_ - pose.theta);
  if (std::fabs(err) < 0.08 || now - face_turn_start_ > p_.face_timeout) {
    faced_ = true;
    face_heading_.reset();
    return false;
  }
  const double w = std::min(p_.nav.follower.max_angular, std::max(0.25, 1.5 * std::fabs(err)));
  out_.cmds.push_back({0.0, err > 0 ? w : -w});
  nav_.markProgress(now);  // turning on the spot is progress
  return true;
}

void SlaveTaskExecutor::startScan(double now) {
  if (!scan_first_try_) scan_first_try_ = now;
  out_.scans.push_back({*current_, p_.scan_duration});
  scan_request_out_ = true;
}

void SlaveTaskExecutor::scanRequestResult(double now, bool accepted, uint32_t scan_id,
                                          const std::string& message) {
  if (!scan_request_out_ || !current_) return;
  scan_request_out_ = false;
  if (!accepted) {
    // Refused (e.g. the scanner still finishing a lagging turn): ask again every 2 s for up
    // to scan_timeout; only accepted scans count as attempts.
    log(Level::WARN, format("rosi/scan for task %u refused: %s", *current_, message.c_str()));
    if (now - *scan_first_try_ > p_.scan_timeout)
      finishTask(false, "RoSi scan refused", now);
    else
      scan_retry_at_ = now + p_.scan_refused_retry;
    return;
  }
  ++scan_attempts_;
  scan_start_ = now;
  scan_id_ = scan_id;
  state_ = ExecState::SCANNING;
}

void SlaveTaskExecutor::scanStatus(double now, uint32_t task, uint32_t scan_id, bool complete,
                                   const std::string& message) {
  // rosi_capture publishes a partial or failed scan only there (not as a result): scan again
  // right away instead of waiting for scan_timeout.
  if (state_ != ExecState::SCANNING || !current_ || complete || task != *current_ ||
      scan_id != scan_id_)
    return;
  const bool again = scan_attempts_ < p_.max_scan_attempts;
  log(Level::WARN, format("RoSi scan %u of task %u incomplete (%s)%s", scan_id, task,
                          message.c_str(), again ? "; scanning again" : "; giving the task up"));
  if (again) {
    // At the place (the follower has no path left): the control step scans again once the
    // scanner had a moment to finish its turn.
    state_ = ExecState::NAVIGATING;
    scan_retry_at_ = now + p_.scan_refused_retry;
  } else {
    finishTask(false, "RoSi scan incomplete", now);
  }
}

bool SlaveTaskExecutor::scanResult(uint32_t task, double /*now*/) {
  if (state_ != ExecState::SCANNING || !current_ || task != *current_) {
    log(Level::WARN, format("scan result for task %u not expected; ignored", task));
    return false;
  }
  if (scan_received_) return false;  // a second result of the same scan
  scan_received_ = true;
  return true;
}

void SlaveTaskExecutor::scanSent(double now) {
  if (!scan_received_) return;
  scan_received_ = false;
  finishTask(true, "", now);
}

// ------------------------------------------------------------------------------------------
// Outcomes: done, retry, hand back, failed
// ------------------------------------------------------------------------------------------
void SlaveTaskExecutor::finishTask(bool success, const std::string& why, double now) {
  stop();
  nav_.clear();
  scan_received_ = false;
  scan_request_out_ = false;
  if (!current_) return;
  const uint32_t id = *current_;
  if (!success) {
    taskFailed(id, why, now);
    return;
  }
  // The acknowledgement to the master (position ID 1), naming the task and its outcome.
  out_.acks.push_back({id, true, goal_, masterNow()});
  negotiator_->markDone(id, now);
  ++tasks_done_;
  if (retries_.count(id))
    log(Level::INFO, format("task %u done at attempt %d (%u so far)", id, retries_[id].attempts + 1,
                            tasks_done_));
  else
    log(Level::INFO, format("task %u done (%u so far)", id, tasks_done_));
  // The DONE report leaves right behind the scan, not at the next control step: a slave that
  // dies just after its scan reached the master must not leave the task open for the others.
  flushNegotiator(now);
  detail_ = "";
  current_.reset();
  state_ = ExecState::IDLE;
}

void SlaveTaskExecutor::taskFailed(uint32_t id, const std::string& why, double now) {
  Retry& r = retries_[id];
  ++r.attempts;
  r.failed_at = now;
  r.grid_seq = grid_seq_;
  r.why = why;
  current_.reset();
  state_ = ExecState::IDLE;
  if (r.attempts < p_.max_task_attempts) {
    // Not final: the task stays ours (the peers keep seeing our claim) and is tried again.
    log(Level::WARN, format("task %u failed: %s (attempt %d of %d); retrying it after the "
                            "other tasks, on a map update or after %.0f s",
                            id, why.c_str(), r.attempts, p_.max_task_attempts, p_.retry_interval));
    detail_ = "task " + std::to_string(id) + " failed (" + why + "), will retry";
    return;
  }
  giveUp(id, why, now);
}

void SlaveTaskExecutor::giveUp(uint32_t id, const std::string& why, double now) {
  const int attempts = retries_.count(id) ? retries_[id].attempts : 0;
  // Hand it to a live peer that has not given it up (it may reach the place from elsewhere or
  // see it on a later map); each slave gives a task up at most once, so this ends.
  if (!given_up_.count(id)) {
    given_up_.insert(id);
    if (const auto h = negotiator_->handBack(id, {}, now)) {
      log(Level::WARN, format("giving task %u up after %d failed attempts (%s); handed to %s", id,
                              attempts, why.c_str(), h->to.c_str()));
      flushNegotiator(now);
      detail_ = "task " + std::to_string(id) + " handed to " + h->to + " (" + why + ")";
      return;
    }
  }
  // Final: the acknowledgement to the master (position ID 1) says FAILED; the peers hear it
  // as finished (nobody retries it).
  const auto it = tasks_.find(id);
  out_.acks.push_back({id, false, it != tasks_.end() ? it->second.place : Point2{}, masterNow()});
  failed_.push_back(id);
  negotiator_->markDone(id, now);
  flushNegotiator(now);
  log(Level::ERROR, format("task %u failed for good after %d attempts (%s); no live peer to "
                           "take it: reported failed to %s",
                           id, attempts, why.c_str(), masterNow().c_str()));
  detail_ = "task " + std::to_string(id) + " failed: " + why;
}

// ------------------------------------------------------------------------------------------
// Planning on the received grid (distance transform, eq. 4.1 / 4.2)
// ------------------------------------------------------------------------------------------
const ex::DistanceTransform* SlaveTaskExecutor::transformFrom(const ex::Cell& c) {
  if (!grid_ || !grid_->inBounds(c)) return nullptr;
  const int key = grid_->index(c.x, c.y);
  auto it = dt_cache_.find(key);
  if (it != dt_cache_.end()) return &it->second;
  if (dt_cache_.size() > 64) dt_cache_.clear();
  ex::DistanceTransform& dt = dt_cache_[key];
  dt.compute(*grid_, p_.traversability, {c});
  return &dt;
}

double SlaveTaskExecutor::travelCost(const Point2& x, const Point2& y) {
  if (!grid_) return euclidean(x, y);
  const ex::Cell cx = grid_->worldToCell({x.x, x.y}), cy = grid_->worldToCell({y.x, y.y});
  const ex::DistanceTransform* dt = transformFrom(cx);
  if (!dt) return euclidean(x, y);
  const auto c = reachableNear(*grid_, *dt, cy, p_.goal_search);
  if (!c) return std::numeric_limits<double>::infinity();
  return dt->cost(*c, grid_->resolution());
}

std::optional<std::vector<ex::Point2D>> SlaveTaskExecutor::plan(const ex::Pose2D& pose,
                                                                bool avoid_robots) {
  std::vector<ex::Point2D> path;
  if (!grid_) {
    path.push_back({goal_.x, goal_.y});
  } else {
    const ex::Cell start = grid_->worldToCell({pose.x, pose.y});
    ex::DistanceTransform dt;
    std::vector<uint8_t> blocked = ex::traversabilityMask(*grid_, p_.traversability);
    // The own body in the shared grid (a master's laser saw it) is no obstacle for us.
    ex::releaseFootprint(*grid_, start, p_.traversability.footprint_radius, p_.traversability,
                         &blocked);
    ex::releaseAround(*grid_, start, p_.traversability.robot_radius, &blocked);
    // the walls-only mask for passOnTheRight() (copied only when that can run)
    const std::vector<uint8_t> grid_blocked =
        avoid_robots && p_.pass_offset > 0.0 ? blocked : std::vector<uint8_t>{};
    if (avoid_robots) {
      // Replanning around the other robots (they block a corridor or scan on the path).
      const int r = static_cast<int>(std::ceil(p_.robot_avoid_radius / grid_->resolution()));
      for (const auto& kv : robot_positions_) {
        if (kv.first == p_.self) continue;
        const ex::Cell c = grid_->worldToCell({kv.second.x, kv.second.y});
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx)
            if (dx * dx + dy * dy <= r * r && grid_->inBounds(c.x + dx, c.y + dy))
              blocked[grid_->index(c.x + dx, c.y + dy)] = 1;
      }
      // What the laser sees now (replan_laser_range), inflated by the robot radius and a
      // cell (the detour keeps the front box off it, not only the body) but never up to the
      // robot itself (it stands within that inflation of what stopped it).
      const double res = grid_->resolution();
      const double inflate = p_.traversability.robot_radius + res;
      const ex::Point2D here{pose.x, pose.y};
      for (const auto& w : laser_world_) {
        const double rad = std::min(inflate, ex::distance(w, here) - 1.5 * res);
        if (!(rad > 0.0)) continue;
        const int ri = static_cast<int>(std::floor(rad / res));
        const ex::Cell c = grid_->worldToCell(w);
        for (int dy = -ri; dy <= ri; ++dy)
          for (int dx = -ri; dx <= ri; ++dx)
            if (dx * dx + dy * dy <= ri * ri && grid_->inBounds(c.x + dx, c.y + dy))
              blocked[grid_->index(c.x + dx, c.y + dy)] = 1;
      }
    }
    if (grid_->inBounds(start)) blocked[grid_->index(start.x, start.y)] = 0;
    dt.compute(grid_->width(), grid_->height(), blocked, {start});
    const auto g = reachableNear(*grid_, dt, grid_->worldToCell({goal_.x, goal_.y}), goal_radius_);
    const auto dense = g ? dt.pathTo(*g, pose.theta) : std::vector<ex::Cell>{};
    if (dense.empty()) {
      if (!avoid_robots) return std::nullopt;
      auto pass = passOnTheRight(pose, grid_blocked);
      if (pass) out_.plans.push_back(*pass);
      return pass;
    }
    if (p_.path_centre_shift > 0.0) {
      // the cells moved off the walls where it is tight (doorways)
      path = ex::cellsToWorld(*grid_, dense);
      ex::PathCentringParams cp;
      cp.max_shift = p_.path_centre_shift;
      cp.comfort = p_.traversability.comfort_clearance;
      ex::centrePath(*grid_, cp, &path);
    } else {
      // The turning points: the follower projects onto the polyline, so no resampling.
      path = ex::cellsToWorld(*grid_, ex::simplifyPath(dense));
    }
  }
  out_.plans.push_back(path);
  return path;
}

std::optional<std::vector<ex::Point2D>> SlaveTaskExecutor::passOnTheRight(
    const ex::Pose2D& pose, const std::vector<uint8_t>& grid_blocked) {
  const ex::PathFollower& f = nav_.follower();
  if (!(p_.pass_offset > 0.0) || !grid_ || f.path().size() < 2) return std::nullopt;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  bool ahead = false;
  for (const auto& w : laser_world_) {
    const double dx = w.x - pose.x, dy = w.y - pose.y;
    const double fx = c * dx + s * dy, fy = -s * dx + c * dy;
    ahead = ahead || (fx > 0.0 && fx < 1.2 && std::fabs(fy) < 0.6);
  }
  if (!ahead) return std::nullopt;
  const double start = f.progress(), end = f.progress() + f.remaining(pose);
  const double len = std::min(3.0, end - start);
  if (!(len > 1.0)) return std::nullopt;
  const double res = grid_->resolution();
  const auto free = [&](const ex::Point2D& q) {
    const ex::Cell cell = grid_->worldToCell(q);
    return grid_->inBounds(cell) && !grid_blocked[grid_->index(cell.x, cell.y)];
  };
  std::vector<ex::Point2D> path{{pose.x, pose.y}};
  for (double a = start + res; a <= start + len + 1e-9; a += res) {
    const ex::Point2D p = f.pointAt(a), b = f.pointAt(a - 0.05), n = f.pointAt(a + 0.05);
    const double tl = std::hypot(n.x - b.x, n.y - b.y);
    if (!(tl > 0.0)) continue;
    const double rx = (n.y - b.y) / tl, ry = -(n.x - b.x) / tl;  // the right of the path
    // full offset after 0.3 m, back on the path over the last 0.8 m
    const double ramp = std::min({1.0, (a - start) / 0.3, (start + len - a) / 0.8});
    double off = p_.pass_offset * std::max(0.0, ramp);
    while (off > 0.0 && !free({p.x + off * rx, p.y + off * ry})) off -= res;
    off = std::max(0.0, off);
    path.push_back({p.x + off * rx, p.y + off * ry});
  }
  for (double a = start + len + res; a < end; a += res) path.push_back(f.pointAt(a));  // rejoined
  path.push_back(f.pointAt(end));
  log(Level::INFO, format("no way round what stands within 1.2 m ahead: keeping right (%.1f m) "
                          "for the next %.1f m",
                          p_.pass_offset, len));
  return path;
}

int SlaveTaskExecutor::priorityOf(const std::string& robot) const {
  if (std::find(p_.masters.begin(), p_.masters.end(), robot) != p_.masters.end()) return -1;
  auto it = std::find(p_.team.begin(), p_.team.end(), robot);
  return it == p_.team.end() ? 1000 : static_cast<int>(it - p_.team.begin());
}

std::vector<ex::Point2D> SlaveTaskExecutor::knownRobots(double now) const {
  std::vector<ex::Point2D> out;
  for (const auto& kv : robot_positions_) {
    if (kv.first == p_.self) continue;
    auto seen = robot_seen_.find(kv.first);
    if (seen != robot_seen_.end() && now - seen->second > 5.0 * p_.position_period)
      continue;  // stale
    out.push_back({kv.second.x, kv.second.y});
  }
  return out;
}

std::vector<ex::Point2D> SlaveTaskExecutor::higherPriorityRobots(double now) const {
  // Yield rule: stop for robots of higher priority ahead (masters first, then the team
  // order); lower-priority robots stop for us. A robot that stays in the way is avoided by
  // replanning (replan_after).
  std::vector<ex::Point2D> out;
  const int mine = priorityOf(p_.self);
  for (const auto& kv : robot_positions_) {
    if (kv.first == p_.self || priorityOf(kv.first) >= mine) continue;
    auto seen = robot_seen_.find(kv.first);
    if (seen != robot_seen_.end() && now - seen->second > 5.0 * p_.position_period)
      continue;  // stale
    out.push_back({kv.second.x, kv.second.y});
  }
  return out;
}

ExecStatus SlaveTaskExecutor::status() const {
  ExecStatus s;
  s.state = state_;
  s.current_task = current_ ? *current_ : 0;
  s.tasks_done = tasks_done_;
  s.tasks_total = tasks_done_ + static_cast<uint32_t>(negotiator_->openTasks().size());
  s.detail = std::string(execStateName(state_)) + (detail_.empty() ? "" : ": " + detail_) +
             "; handed over " + std::to_string(handovers_) + ", received " +
             std::to_string(handed_to_me_.size()) + ", retries " + std::to_string(retries_started_);
  return s;
}

}  // namespace allocation
}  // namespace coop_mapping
