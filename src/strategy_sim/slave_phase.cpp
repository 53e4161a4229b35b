// The slave phase (5.5) of the "steps" model (sim_models.h).
//
// The slaves run as slave_agent runs them: every slave holds an allocation::Negotiator (the
// reservation / acknowledgement layer of negotiation.h). Distributed strategies: each slave
// predicts the Alg. 5.3 (or v1) split and reserves its share (Negotiator::start);
// centralized ones: the master computes Alg. 5.2 (or v1) and every slave starts with its
// list (startWithList), which stands. Messages travel with the simulated latency and seeded
// loss (the negotiator re-sends). Distributed strategies only, as in the node: with
// --handover balanced (the negotiator's default, ours) every slave rebalances the Alg. 5.3
// prediction by estimated finish times at the start, and once a second (slave_agent's check)
// the slave with the largest estimated remaining time hands an idle peer the part of its
// route that lowers the later finish; --handover prospect is the thesis' 4.3.3 rule (the
// slave with the most open tasks hands an idle peer one task by prospect values); none: the
// prediction stands. At every place a slave orders its open tasks from where it stands
// (orderRoute) and drives to the first: a distance-transform path on its master's final map,
// then a RoSi scan of scan_time s. Slave time = makespan (the end of the last scan); slaves
// start together when the exploration has ended (all tasks known).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>

#include "coop_mapping/allocation/allocation.h"
#include "coop_mapping/allocation/negotiation.h"
#include "coop_mapping/strategy_sim/sim_models.h"

namespace coop_mapping {
namespace strategy_sim {

namespace ex = coop_mapping::exploration;
namespace al = coop_mapping::allocation;

namespace {

struct SlaveRun {
  size_t robot = 0;  ///< index into SimResult::robots
  int team = 0;
  std::unique_ptr<al::Negotiator> negotiator;
  enum class Phase { IDLE, DRIVE, SCAN } phase = Phase::IDLE;
  std::optional<uint32_t> current;
  al::Point2 pos;  ///< where it stood when the drive began / where it stands
  al::Point2 goal;
  double until = 0.0;  ///< end of the drive / of the scan
  double drive_start = 0.0, drive_len = 0.0;
  std::vector<ex::Point2D> pts;  ///< drive path (world)
  std::vector<double> cum;       ///< arc length at pts[i], scaled to drive_len
  double last_done = 0.0;
};

al::Point2 slavePosition(const SlaveRun& s, double t, double speed) {
  if (s.phase != SlaveRun::Phase::DRIVE || s.pts.size() < 2) return s.pos;
  const double d = std::min(s.drive_len, std::max(0.0, (t - s.drive_start) * speed));
  size_t i = 1;
  while (i + 1 < s.cum.size() && s.cum[i] < d) ++i;
  const double seg = s.cum[i] - s.cum[i - 1];
  const double f = seg > 1e-9 ? std::min(1.0, std::max(0.0, (d - s.cum[i - 1]) / seg)) : 1.0;
  return al::Point2{s.pts[i - 1].x + f * (s.pts[i].x - s.pts[i - 1].x),
                    s.pts[i - 1].y + f * (s.pts[i].y - s.pts[i - 1].y)};
}

/// One run of the slave phase: setup (teams, costs, negotiators), then the event loop.
class SlavePhase {
 public:
  SlavePhase(const sim::World& world, const SimConfig& cfg, const ex::OccupancyGrid& layout,
             const std::vector<const ex::OccupancyGrid*>& maps,
             const std::vector<ex::Pose2D>& starts, double robot_radius, SimResult* out)
      : world_(world),
        cfg_(cfg),
        layout_(layout),
        maps_(maps),
        starts_(starts),
        out_(out),
        rng_(cfg.seed ^ 0x5a5eu) {
    n_masters_ = static_cast<int>(maps.size());
    strategy_ = *al::parseStrategy(cfg.slave_strategy);
    distributed_ =
        strategy_ == al::Strategy::DISTRIBUTED || strategy_ == al::Strategy::DISTRIBUTED_V1;
    teams_ = cfg.slaves >= n_masters_ ? n_masters_ : 1;
    makeCosts(robot_radius);
  }

  bool run(double* makespan, std::string* error) {
    addSlaves();
    if (!startNegotiators(error)) return false;
    if (!eventLoop(error)) return false;
    *makespan = 0.0;
    for (const auto& s : slaves_) *makespan = std::max(*makespan, s.last_done);
    for (const auto& s : slaves_) {
      RobotResult& rr = out_->robots[s.robot];
      rr.finished_s = s.last_done;
      rr.idle_time_s = std::max(0.0, *makespan - rr.navigation_time_s - rr.task_time_s);
    }
    return true;
  }

 private:
  // Travel costs on each team's master map (slaves navigate on it, unknown traversable, 4.3.3).
  void makeCosts(double robot_radius) {
    ex::TraversabilityParams tp;
    tp.robot_radius = robot_radius;
    tp.unknown_traversable = true;
    masks_.resize(teams_);
    for (int k = 0; k < teams_; ++k) masks_[k] = ex::traversabilityMask(*maps_[k], tp);
    dts_.resize(teams_);
    costs_.resize(teams_);
    for (int team_i = 0; team_i < teams_; ++team_i)
      costs_[team_i] = [this, team_i](const al::Point2& a, const al::Point2& b) {
        const ex::DistanceTransform& d = dtFrom(team_i, a);
        const ex::Cell cb = layout_.worldToCell(ex::Point2D{b.x, b.y});
        const double v =
            d.reachable(cb) ? d.cost(cb, cfg_.resolution) : std::numeric_limits<double>::infinity();
        return std::isfinite(v) ? v : 10.0 * al::euclidean(a, b) + 1000.0;
      };
  }

  const ex::DistanceTransform& dtFrom(int team_i, const al::Point2& p) {
    const ex::Cell c = layout_.worldToCell(ex::Point2D{p.x, p.y});
    const int key = layout_.inBounds(c) ? layout_.index(c.x, c.y) : -1;
    auto it = dts_[team_i].find(key);
    if (it != dts_[team_i].end()) return it->second;
    ex::DistanceTransform& d = dts_[team_i][key];
    std::vector<uint8_t> mask = masks_[team_i];
    ex::releaseAround(*maps_[team_i], c, 0.5, &mask);
    d.compute(layout_.params().width, layout_.params().height, mask, {c});
    return d;
  }

  void addSlaves() {
    slaves_.resize(cfg_.slaves);
    team_slaves_.resize(teams_);
    members_.resize(teams_);
    for (int s = 0; s < cfg_.slaves; ++s) {
      const std::string name = "slave" + std::to_string(s + 1);
      auto p = world_.startPose(name);
      ex::Pose2D pose = starts_[0];
      if (p && world_.isFree(p->x, p->y)) pose = ex::Pose2D{p->x, p->y, p->theta};
      RobotResult rr;
      rr.name = name;
      rr.role = "slave";
      rr.speed = speedOf(cfg_, static_cast<size_t>(n_masters_ + s));
      rr.path.emplace_back(pose.x, pose.y);
      SlaveRun& sr = slaves_[s];
      sr.robot = out_->robots.size();
      sr.team = s % teams_;
      sr.pos = al::Point2{pose.x, pose.y};
      team_slaves_[sr.team].push_back(al::AllocSlave{name, sr.pos, rr.speed});
      members_[sr.team].push_back(s);
      by_name_[name] = s;
      out_->robots.push_back(rr);
    }
  }

  al::NegotiationParams negotiationParams(int team_i) const {
    al::NegotiationParams np;
    np.alloc.exploration_start = al::Point2{starts_[team_i].x, starts_[team_i].y};
    np.alloc.cost = costs_[team_i];
    np.strategy = strategy_ == al::Strategy::DISTRIBUTED_V1 ? al::Strategy::DISTRIBUTED_V1
                                                            : al::Strategy::DISTRIBUTED;
    np.idle_handover = cfg_.handover != "none";
    np.handover_rule =
        cfg_.handover == "prospect" ? al::HandoverRule::PROSPECT : al::HandoverRule::BALANCED;
    np.scan_time = cfg_.scan_time;  // the finish-time estimates of the BALANCED rule
    return np;
  }

  bool startNegotiators(std::string* error) {
    for (int team_i = 0; team_i < teams_; ++team_i) {
      std::vector<al::AllocTask> tasks;
      for (size_t k = 0; k < out_->tasks.size(); ++k) {
        const SimTask& st = out_->tasks[k];
        if (teams_ > 1 && st.master != team_i) continue;
        task_index_[st.id] = k;
        tasks.push_back(al::AllocTask{st.id, al::Point2{st.x, st.y}, st.group, st.time});
      }
      total_ += tasks.size();
      const al::NegotiationParams np = negotiationParams(team_i);
      al::Assignment asg;
      if (!distributed_ && !tasks.empty()) {
        asg = al::allocate(strategy_, tasks, team_slaves_[team_i], np.alloc);  // master's lists
        if (!asg.ok()) {
          if (error) *error = "allocation failed: " + asg.error;
          return false;
        }
      }
      for (size_t i = 0; i < members_[team_i].size(); ++i) {
        SlaveRun& sr = slaves_[members_[team_i][i]];
        const std::string& name = team_slaves_[team_i][i].name;
        sr.negotiator = std::make_unique<al::Negotiator>(name, np);
        if (tasks.empty()) continue;
        std::string err;
        const bool ok = distributed_ ? sr.negotiator->start(tasks, team_slaves_[team_i], 0.0, &err)
                                     : sr.negotiator->startWithList(tasks, team_slaves_[team_i],
                                                                    asg.lists[i], 0.0, &err);
        if (!ok) {
          if (error) *error = "allocation failed: " + err;
          return false;
        }
      }
    }
    return true;
  }

  double speedOfSlave(const SlaveRun& s) const { return out_->robots[s.robot].speed; }

  void flush(SlaveRun& s, double t) {
    for (auto& m : s.negotiator->poll(t)) {
      if (cfg_.event_loss > 0.0 && uni_(rng_) < cfg_.event_loss) continue;  // lost: re-sent
      queue_.emplace(std::make_pair(t + cfg_.latency_s, order_++), std::move(m));
    }
  }

  void startNext(SlaveRun& s, double t) {
    const std::vector<uint32_t> open = s.negotiator->openTasks();
    if (open.empty()) return;
    // "The slaves perform the tasks in an order taking into account the navigation cost".
    const std::vector<uint32_t> route =
        al::orderRoute(s.pos, s.negotiator->tasks(), open, costs_[s.team]);
    const SimTask& st = out_->tasks[task_index_[route.front()]];
    s.current = route.front();
    s.goal = al::Point2{st.x, st.y};
    const ex::DistanceTransform& d = dtFrom(s.team, s.pos);
    const ex::Cell goal = layout_.worldToCell(ex::Point2D{st.x, st.y});
    const std::vector<ex::Cell> cells =
        d.reachable(goal) ? d.pathTo(goal) : std::vector<ex::Cell>{};
    s.drive_len =
        cells.empty() ? costs_[s.team](s.pos, s.goal) : ex::pathLength(cells) * cfg_.resolution;
    s.pts = {ex::Point2D{s.pos.x, s.pos.y}};
    for (const auto& c : ex::simplifyPath(cells)) s.pts.push_back(layout_.cellToWorld(c));
    s.pts.push_back(ex::Point2D{st.x, st.y});
    s.cum.assign(1, 0.0);
    for (size_t i = 1; i < s.pts.size(); ++i)
      s.cum.push_back(s.cum.back() + ex::distance(s.pts[i - 1], s.pts[i]));
    const double scale = s.cum.back() > 1e-9 ? s.drive_len / s.cum.back() : 1.0;
    for (auto& c : s.cum) c *= scale;
    if (std::getenv("COOP_SIM_TRACE"))
      std::fprintf(stderr, "t=%.2f %s at (%.1f,%.1f) open=%zu -> task %u at (%.1f,%.1f) %.1f m\n",
                   t, out_->robots[s.robot].name.c_str(), s.pos.x, s.pos.y, open.size(),
                   route.front(), st.x, st.y, s.drive_len);
    s.phase = SlaveRun::Phase::DRIVE;
    s.drive_start = t;
    s.until = t + s.drive_len / speedOfSlave(s);
  }

  void endDrive(SlaveRun& s, double t, bool arrived) {
    RobotResult& rr = out_->robots[s.robot];
    const double len =
        arrived ? s.drive_len : std::min(s.drive_len, (t - s.drive_start) * speedOfSlave(s));
    const al::Point2 at = arrived ? s.goal : slavePosition(s, t, speedOfSlave(s));
    for (size_t i = 1; i < s.pts.size(); ++i) {
      if (s.cum[i] > len + 1e-9) {
        rr.path.emplace_back(at.x, at.y);
        break;
      }
      rr.path.emplace_back(s.pts[i].x, s.pts[i].y);
    }
    rr.path_length_m += len;
    rr.navigation_time_s += len / speedOfSlave(s);
    s.pos = at;
  }

  /// The next event time: a drive / scan end, a delivery or the 1 Hz tick.
  double nextEventTime() const {
    double te = next_tick_;
    for (const auto& s : slaves_)
      if (s.phase != SlaveRun::Phase::IDLE) te = std::min(te, s.until);
    if (!queue_.empty()) te = std::min(te, queue_.begin()->first.first);
    return te;
  }

  void deliverMessages(double t) {
    while (!queue_.empty() && queue_.begin()->first.first <= t) {
      const al::AllocationMessage m = queue_.begin()->second;
      queue_.erase(queue_.begin());
      auto it = by_name_.find(m.to);
      if (it == by_name_.end()) continue;
      slaves_[it->second].negotiator->receive(m, t);
      flush(slaves_[it->second], t);  // acknowledgements go out right away
    }
  }

  void finishDrivesAndScans(double t) {
    for (auto& s : slaves_) {
      if (s.phase == SlaveRun::Phase::DRIVE && s.until <= t) {
        endDrive(s, t, true);
        last_progress_ = t;
        s.phase = SlaveRun::Phase::SCAN;
        s.until = t + cfg_.scan_time;
        RobotResult& rr = out_->robots[s.robot];
        rr.task_time_s += cfg_.scan_time;
        ++rr.steps;
      } else if (s.phase == SlaveRun::Phase::SCAN && s.until <= t) {
        s.negotiator->markDone(*s.current, t);
        RobotResult& rr = out_->robots[s.robot];
        ++rr.tasks_done;
        out_->tasks[task_index_[*s.current]].slave = static_cast<int>(s.robot);
        ++done_;
        s.last_done = t;
        last_progress_ = t;
        s.current.reset();
        s.phase = SlaveRun::Phase::IDLE;
        flush(s, t);  // the DONE report leaves right behind the scan
        startNext(s, t);
      }
    }
  }

  void handOverToIdle(double t) {
    for (int team_i = 0; team_i < teams_ && distributed_; ++team_i) {
      // only with an idle slave (or early-rebalancing handovers still to be reported) can
      // handOverToIdle do anything (saves its cost)
      bool someone_idle = false;
      for (int k : members_[team_i])
        someone_idle = someone_idle || slaves_[k].negotiator->hasUnreportedHandovers() ||
                       (slaves_[k].phase == SlaveRun::Phase::IDLE &&
                        slaves_[k].negotiator->openTasks().empty());
      if (!someone_idle) continue;
      for (int k : members_[team_i]) {
        SlaveRun& s = slaves_[k];
        if (const auto h = s.negotiator->handOverToIdle(s.current, t)) {
          if (std::getenv("COOP_SIM_TRACE"))
            std::fprintf(stderr, "t=%.2f %s hands task %u to %s\n", t,
                         out_->robots[s.robot].name.c_str(), h->task, h->to.c_str());
          flush(s, t);
          last_progress_ = t;
        }
      }
    }
  }

  /// slave_agent's 1 Hz work: positions, re-sends / acks, idle handover, next tasks.
  void tick(double t) {
    next_tick_ += 1.0;
    for (auto& s : slaves_) {  // actual positions (1 Hz) and the negotiation's re-sends / acks
      s.negotiator->setPosition(slavePosition(s, t, speedOfSlave(s)));
      for (int k : members_[s.team])
        if (&slaves_[k] != &s)
          s.negotiator->setPeerPosition(out_->robots[slaves_[k].robot].name,
                                        slavePosition(slaves_[k], t, speedOfSlave(slaves_[k])));
      flush(s, t);
    }
    handOverToIdle(t);
    for (auto& s : slaves_) {
      if (s.phase == SlaveRun::Phase::DRIVE) {
        const auto owner = s.negotiator->owner(*s.current);  // taken over meanwhile: drop it
        if (!owner || *owner != out_->robots[s.robot].name) {
          endDrive(s, t, false);
          s.current.reset();
          s.phase = SlaveRun::Phase::IDLE;
        }
      }
      if (s.phase == SlaveRun::Phase::IDLE) startNext(s, t);
    }
  }

  bool eventLoop(std::string* error) {
    while (done_ < total_) {
      const double t = nextEventTime();
      bool all_idle = queue_.empty();
      for (const auto& s : slaves_) all_idle = all_idle && s.phase == SlaveRun::Phase::IDLE;
      // nobody drives or scans and nothing is in flight for 10 min: the negotiation is stuck
      if (t > cfg_.max_time_s || (all_idle && t > last_progress_ + 600.0)) {
        if (error)
          *error = "slave phase stalled: " + std::to_string(total_ - done_) +
                   " tasks left at t = " + std::to_string(t) + " s";
        return false;
      }
      deliverMessages(t);
      finishDrivesAndScans(t);
      if (t >= next_tick_) tick(t);
    }
    return true;
  }

  const sim::World& world_;
  const SimConfig& cfg_;
  const ex::OccupancyGrid& layout_;
  const std::vector<const ex::OccupancyGrid*>& maps_;
  const std::vector<ex::Pose2D>& starts_;
  SimResult* out_;
  int n_masters_ = 0, teams_ = 1;
  al::Strategy strategy_ = al::Strategy::DISTRIBUTED;
  bool distributed_ = true;
  std::vector<std::vector<uint8_t>> masks_;
  std::vector<std::map<int, ex::DistanceTransform>> dts_;
  std::vector<al::TravelCost> costs_;
  std::vector<SlaveRun> slaves_;
  std::vector<std::vector<al::AllocSlave>> team_slaves_;
  std::vector<std::vector<int>> members_;  ///< indices into slaves_
  std::map<std::string, int> by_name_;
  std::map<uint32_t, size_t> task_index_;
  size_t total_ = 0, done_ = 0;
  // messages in flight: (delivery time, order) -> message
  std::map<std::pair<double, uint64_t>, al::AllocationMessage> queue_;
  uint64_t order_ = 0;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> uni_{0.0, 1.0};
  double next_tick_ = 0.0, last_progress_ = 0.0;
};

}  // namespace

bool runSlavePhase(const sim::World& world, const SimConfig& cfg, const ex::OccupancyGrid& layout,
                   const std::vector<const ex::OccupancyGrid*>& maps,
                   const std::vector<ex::Pose2D>& starts, double robot_radius, SimResult* out,
                   double* makespan, std::string* error) {
  SlavePhase phase(world, cfg, layout, maps, starts, robot_radius, out);
  return phase.run(makespan, error);
}

}  // namespace strategy_sim
}  // namespace coop_mapping
