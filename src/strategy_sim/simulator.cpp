// Cooperative-strategy simulator (thesis 5.4, 5.5, 7.1): see simulator.h.
#include "coop_mapping/strategy_sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <sstream>

#include "coop_mapping/allocation/allocation.h"
#include "coop_mapping/allocation/negotiation.h"
#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/planner.h"
#include "coop_mapping/exploration/strategy.h"
#include "coop_mapping/strategy_sim/sim_network.h"

namespace coop_mapping {
namespace strategy_sim {

namespace ex = coop_mapping::exploration;
namespace al = coop_mapping::allocation;

namespace {

const char* kMasterStrategies[] = {"single",  "frontier", "subareas",
                                   "dynamic", "nearest",  "utility"};

bool knownMasterStrategy(const std::string& s) {
  for (const char* k : kMasterStrategies)
    if (s == k) return true;
  return false;
}

double speedOf(const SimConfig& c, size_t index) {
  if (c.speeds.empty()) return 0.2;  // Table 4.1
  return index < c.speeds.size() ? c.speeds[index] : c.speeds.back();
}

enum class State { EXTRACT, PLAN, DRIVE, WAIT };

struct Master {
  std::string name;
  double speed = 0.2;
  std::unique_ptr<ex::ExplorationPlanner> planner;
  std::unique_ptr<ex::OccupancyGrid> own;    ///< this robot's scans only (coverage, overlap)
  std::unique_ptr<ex::OccupancyGrid> fused;  ///< own scans + the others' edge maps (coordinated)
  ex::OccupancyGrid* map = nullptr;          ///< the grid it plans on (fused or own)
  /// What this robot heard from each other master (through the protocol).
  struct Peer {
    bool has_target = false;
    ex::Point2D target;
    bool acked = false;  ///< an acknowledgement arrived at least once
    bool pose_known = false;
    ex::Pose2D pose;
  };
  std::map<std::string, Peer> peers;
  ex::Pose2D sent_pose{1e9, 1e9, 0.0};
  bool replan = false;
  ex::Point2D watch_target{1e9, 1e9};  ///< progress watchdog (see PLAN)
  double watch_best = 0.0;
  int watch_stale = 0;         ///< a peer acknowledged a conflicting target at the same time
  std::vector<uint8_t> known;  ///< landmarks this robot knows (own or a peer's FEATURE_EXTRACTED)
  ex::Pose2D pose;
  State state = State::EXTRACT;
  double next_time = 0.0;
  double last_active = 0.0;
  std::vector<ex::Point2D> waypoints;
  size_t wp = 0;
  bool has_target = false;
  ex::Point2D target;
  long failed_epoch = -1;
  int zero_moves = 0;
  std::vector<ex::Landmark2D> landmarks;  ///< features this robot knows (E^l)
  RobotResult stats;
};

ex::LaserScan2D makeScan(const sim::World& world, const ex::Pose2D& p, double range) {
  // 360 beams of 1 degree (the LMS200's 180 degrees front plus the backward half: the robot
  // turns on the spot at every stop, a simplification that keeps steps uniform).
  ex::LaserScan2D scan;
  scan.angle_min = -M_PI;
  scan.angle_increment = M_PI / 180.0;
  scan.range_min = 0.05;
  scan.range_max = range;
  scan.ranges.resize(360);
  for (int i = 0; i < 360; ++i) {
    const double a = p.theta + scan.angle_min + i * scan.angle_increment;
    const double r = world.castRay(p.x, p.y, a, range);
    scan.ranges[i] =
        static_cast<float>(r >= range - 1e-6 ? std::numeric_limits<double>::infinity() : r);
  }
  return scan;
}

// ---------------------------------------------------------------- slave phase (5.5)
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
// prediction stands. At every place a slave orders
// its open tasks from where it stands (orderRoute) and drives to the first: a
// distance-transform path on its master's final map, then a RoSi scan of scan_time s.
// Slave time = makespan (the end of the last scan); slaves start together when the
// exploration has ended (all tasks known).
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

bool runSlavePhase(const sim::World& world, const SimConfig& cfg, const ex::OccupancyGrid& layout,
                   const std::vector<const ex::OccupancyGrid*>& maps,
                   const std::vector<ex::Pose2D>& starts, double robot_radius, SimResult* out,
                   double* makespan, std::string* error) {
  const int n_masters = static_cast<int>(maps.size());
  const int W = layout.params().width, H = layout.params().height;
  const al::Strategy strategy = *al::parseStrategy(cfg.slave_strategy);
  const bool distributed =
      strategy == al::Strategy::DISTRIBUTED || strategy == al::Strategy::DISTRIBUTED_V1;
  const int teams = cfg.slaves >= n_masters ? n_masters : 1;
  ex::TraversabilityParams tp;
  tp.robot_radius = robot_radius;
  tp.unknown_traversable = true;  // slaves navigate on the master's map (4.3.3)
  std::vector<std::vector<uint8_t>> masks(teams);
  for (int k = 0; k < teams; ++k) masks[k] = ex::traversabilityMask(*maps[k], tp);
  std::vector<std::map<int, ex::DistanceTransform>> dts(teams);
  auto dtFrom = [&](int team_i, const al::Point2& p) -> const ex::DistanceTransform& {
    const ex::Cell c = layout.worldToCell(ex::Point2D{p.x, p.y});
    const int key = layout.inBounds(c) ? layout.index(c.x, c.y) : -1;
    auto it = dts[team_i].find(key);
    if (it != dts[team_i].end()) return it->second;
    ex::DistanceTransform& d = dts[team_i][key];
    std::vector<uint8_t> mask = masks[team_i];
    ex::releaseAround(*maps[team_i], c, 0.5, &mask);
    d.compute(W, H, mask, {c});
    return d;
  };
  std::vector<al::TravelCost> costs(teams);
  for (int team_i = 0; team_i < teams; ++team_i)
    costs[team_i] = [&, team_i](const al::Point2& a, const al::Point2& b) {
      const ex::DistanceTransform& d = dtFrom(team_i, a);
      const ex::Cell cb = layout.worldToCell(ex::Point2D{b.x, b.y});
      const double v =
          d.reachable(cb) ? d.cost(cb, cfg.resolution) : std::numeric_limits<double>::infinity();
      return std::isfinite(v) ? v : 10.0 * al::euclidean(a, b) + 1000.0;
    };

  std::vector<SlaveRun> slaves(cfg.slaves);
  std::vector<std::vector<al::AllocSlave>> team_slaves(teams);
  std::vector<std::vector<int>> members(teams);  ///< indices into slaves
  std::map<std::string, int> by_name;
  for (int s = 0; s < cfg.slaves; ++s) {
    const std::string name = "slave" + std::to_string(s + 1);
    auto p = world.startPose(name);
    ex::Pose2D pose = starts[0];
    if (p && world.isFree(p->x, p->y)) pose = ex::Pose2D{p->x, p->y, p->theta};
    RobotResult rr;
    rr.name = name;
    rr.role = "slave";
    rr.speed = speedOf(cfg, static_cast<size_t>(n_masters + s));
    rr.path.emplace_back(pose.x, pose.y);
    SlaveRun& sr = slaves[s];
    sr.robot = out->robots.size();
    sr.team = s % teams;
    sr.pos = al::Point2{pose.x, pose.y};
    team_slaves[sr.team].push_back(al::AllocSlave{name, sr.pos, rr.speed});
    members[sr.team].push_back(s);
    by_name[name] = s;
    out->robots.push_back(rr);
  }
  std::map<uint32_t, size_t> task_index;
  size_t total = 0;
  for (int team_i = 0; team_i < teams; ++team_i) {
    std::vector<al::AllocTask> tasks;
    for (size_t k = 0; k < out->tasks.size(); ++k) {
      const SimTask& st = out->tasks[k];
      if (teams > 1 && st.master != team_i) continue;
      task_index[st.id] = k;
      tasks.push_back(al::AllocTask{st.id, al::Point2{st.x, st.y}, st.group, st.time});
    }
    total += tasks.size();
    al::NegotiationParams np;
    np.alloc.exploration_start = al::Point2{starts[team_i].x, starts[team_i].y};
    np.alloc.cost = costs[team_i];
    np.strategy = strategy == al::Strategy::DISTRIBUTED_V1 ? al::Strategy::DISTRIBUTED_V1
                                                           : al::Strategy::DISTRIBUTED;
    np.idle_handover = cfg.handover != "none";
    np.handover_rule =
        cfg.handover == "prospect" ? al::HandoverRule::PROSPECT : al::HandoverRule::BALANCED;
    np.scan_time = cfg.scan_time;  // the finish-time estimates of the BALANCED rule
    al::Assignment asg;
    if (!distributed && !tasks.empty()) {
      asg = al::allocate(strategy, tasks, team_slaves[team_i], np.alloc);  // the master's lists
      if (!asg.ok()) {
        if (error) *error = "allocation failed: " + asg.error;
        return false;
      }
    }
    for (size_t i = 0; i < members[team_i].size(); ++i) {
      SlaveRun& sr = slaves[members[team_i][i]];
      const std::string& name = team_slaves[team_i][i].name;
      sr.negotiator = std::make_unique<al::Negotiator>(name, np);
      if (tasks.empty()) continue;
      std::string err;
      const bool ok = distributed ? sr.negotiator->start(tasks, team_slaves[team_i], 0.0, &err)
                                  : sr.negotiator->startWithList(tasks, team_slaves[team_i],
                                                                 asg.lists[i], 0.0, &err);
      if (!ok) {
        if (error) *error = "allocation failed: " + err;
        return false;
      }
    }
  }

  // messages in flight: (delivery time, order) -> message
  std::map<std::pair<double, uint64_t>, al::AllocationMessage> queue;
  uint64_t order = 0;
  std::mt19937 rng(cfg.seed ^ 0x5a5eu);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto flush = [&](SlaveRun& s, double t) {
    for (auto& m : s.negotiator->poll(t)) {
      if (cfg.event_loss > 0.0 && uni(rng) < cfg.event_loss) continue;  // lost: re-sent later
      queue.emplace(std::make_pair(t + cfg.latency_s, order++), std::move(m));
    }
  };
  auto speedOfSlave = [&](const SlaveRun& s) { return out->robots[s.robot].speed; };
  auto startNext = [&](SlaveRun& s, double t) {
    const std::vector<uint32_t> open = s.negotiator->openTasks();
    if (open.empty()) return;
    // "The slaves perform the tasks in an order taking into account the navigation cost".
    const std::vector<uint32_t> route =
        al::orderRoute(s.pos, s.negotiator->tasks(), open, costs[s.team]);
    const SimTask& st = out->tasks[task_index[route.front()]];
    s.current = route.front();
    s.goal = al::Point2{st.x, st.y};
    const ex::DistanceTransform& d = dtFrom(s.team, s.pos);
    const ex::Cell goal = layout.worldToCell(ex::Point2D{st.x, st.y});
    const std::vector<ex::Cell> cells =
        d.reachable(goal) ? d.pathTo(goal) : std::vector<ex::Cell>{};
    s.drive_len =
        cells.empty() ? costs[s.team](s.pos, s.goal) : ex::pathLength(cells) * cfg.resolution;
    s.pts = {ex::Point2D{s.pos.x, s.pos.y}};
    for (const auto& c : ex::simplifyPath(cells)) s.pts.push_back(layout.cellToWorld(c));
    s.pts.push_back(ex::Point2D{st.x, st.y});
    s.cum.assign(1, 0.0);
    for (size_t i = 1; i < s.pts.size(); ++i)
      s.cum.push_back(s.cum.back() + ex::distance(s.pts[i - 1], s.pts[i]));
    const double scale = s.cum.back() > 1e-9 ? s.drive_len / s.cum.back() : 1.0;
    for (auto& c : s.cum) c *= scale;
    if (std::getenv("COOP_SIM_TRACE"))
      std::fprintf(stderr, "t=%.2f %s at (%.1f,%.1f) open=%zu -> task %u at (%.1f,%.1f) %.1f m\n",
                   t, out->robots[s.robot].name.c_str(), s.pos.x, s.pos.y, open.size(),
                   route.front(), st.x, st.y, s.drive_len);
    s.phase = SlaveRun::Phase::DRIVE;
    s.drive_start = t;
    s.until = t + s.drive_len / speedOfSlave(s);
  };
  auto endDrive = [&](SlaveRun& s, double t, bool arrived) {
    RobotResult& rr = out->robots[s.robot];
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
  };

  size_t done = 0;
  double t = 0.0, next_tick = 0.0, last_progress = 0.0;
  const double tick = 1.0;  // slave_agent's idle-handover check (1 Hz)
  while (done < total) {
    double te = next_tick;
    for (const auto& s : slaves)
      if (s.phase != SlaveRun::Phase::IDLE) te = std::min(te, s.until);
    if (!queue.empty()) te = std::min(te, queue.begin()->first.first);
    t = te;
    bool all_idle = queue.empty();
    for (const auto& s : slaves) all_idle = all_idle && s.phase == SlaveRun::Phase::IDLE;
    // nobody drives or scans and nothing is in flight for 10 min: the negotiation is stuck
    if (t > cfg.max_time_s || (all_idle && t > last_progress + 600.0)) {
      if (error)
        *error = "slave phase stalled: " + std::to_string(total - done) +
                 " tasks left at t = " + std::to_string(t) + " s";
      return false;
    }
    while (!queue.empty() && queue.begin()->first.first <= t) {
      const al::AllocationMessage m = queue.begin()->second;
      queue.erase(queue.begin());
      auto it = by_name.find(m.to);
      if (it == by_name.end()) continue;
      slaves[it->second].negotiator->receive(m, t);
      flush(slaves[it->second], t);  // acknowledgements go out right away
    }
    for (auto& s : slaves) {
      if (s.phase == SlaveRun::Phase::DRIVE && s.until <= t) {
        endDrive(s, t, true);
        last_progress = t;
        s.phase = SlaveRun::Phase::SCAN;
        s.until = t + cfg.scan_time;
        RobotResult& rr = out->robots[s.robot];
        rr.task_time_s += cfg.scan_time;
        ++rr.steps;
      } else if (s.phase == SlaveRun::Phase::SCAN && s.until <= t) {
        s.negotiator->markDone(*s.current, t);
        RobotResult& rr = out->robots[s.robot];
        ++rr.tasks_done;
        out->tasks[task_index[*s.current]].slave = static_cast<int>(s.robot);
        ++done;
        s.last_done = t;
        last_progress = t;
        s.current.reset();
        s.phase = SlaveRun::Phase::IDLE;
        flush(s, t);  // the DONE report leaves right behind the scan
        startNext(s, t);
      }
    }
    if (t >= next_tick) {
      next_tick += tick;
      for (auto& s : slaves) {  // actual positions (1 Hz) and the negotiation's re-sends / acks
        s.negotiator->setPosition(slavePosition(s, t, speedOfSlave(s)));
        for (int k : members[s.team])
          if (&slaves[k] != &s)
            s.negotiator->setPeerPosition(out->robots[slaves[k].robot].name,
                                          slavePosition(slaves[k], t, speedOfSlave(slaves[k])));
        flush(s, t);
      }
      for (int team_i = 0; team_i < teams && distributed; ++team_i) {
        // only with an idle slave (or early-rebalancing handovers still to be reported) can
        // handOverToIdle do anything (saves its cost)
        bool someone_idle = false;
        for (int k : members[team_i])
          someone_idle = someone_idle || slaves[k].negotiator->hasUnreportedHandovers() ||
                         (slaves[k].phase == SlaveRun::Phase::IDLE &&
                          slaves[k].negotiator->openTasks().empty());
        if (!someone_idle) continue;
        for (int k : members[team_i]) {
          SlaveRun& s = slaves[k];
          if (const auto h = s.negotiator->handOverToIdle(s.current, t)) {
            if (std::getenv("COOP_SIM_TRACE"))
              std::fprintf(stderr, "t=%.2f %s hands task %u to %s\n", t,
                           out->robots[s.robot].name.c_str(), h->task, h->to.c_str());
            flush(s, t);
            last_progress = t;
          }
        }
      }
      for (auto& s : slaves) {
        if (s.phase == SlaveRun::Phase::DRIVE) {
          const auto owner = s.negotiator->owner(*s.current);  // taken over meanwhile: drop it
          if (!owner || *owner != out->robots[s.robot].name) {
            endDrive(s, t, false);
            s.current.reset();
            s.phase = SlaveRun::Phase::IDLE;
          }
        }
        if (s.phase == SlaveRun::Phase::IDLE) startNext(s, t);
      }
    }
  }
  *makespan = 0.0;
  for (const auto& s : slaves) *makespan = std::max(*makespan, s.last_done);
  for (const auto& s : slaves) {
    RobotResult& rr = out->robots[s.robot];
    rr.finished_s = s.last_done;
    rr.idle_time_s = std::max(0.0, *makespan - rr.navigation_time_s - rr.task_time_s);
  }
  return true;
}

}  // namespace

std::string validateConfig(const SimConfig& c) {
  if (!knownMasterStrategy(c.master_strategy))
    return "unknown master strategy '" + c.master_strategy +
           "' (single | frontier | subareas | dynamic | nearest | utility)";
  if (!al::parseStrategy(c.slave_strategy))
    return "unknown slave strategy '" + c.slave_strategy +
           "' (centralized | distributed | centralized_v1 | distributed_v1)";
  if (c.masters < 1 || c.masters > 2)
    return "impossible team: --masters must be 1 or 2 (got " + std::to_string(c.masters) + ")";
  if (c.master_strategy == "single" && c.masters != 1)
    return "impossible team: strategy 'single' needs --masters 1";
  if (c.slaves < 0 || c.slaves > 20)
    return "impossible team: --slaves must be 0..20 (got " + std::to_string(c.slaves) + ")";
  for (double v : c.speeds)
    if (!(v > 0.0) || !std::isfinite(v)) return "bad --speeds: every speed must be > 0 m/s";
  if (!(c.sensor_range > 0.5) || !std::isfinite(c.sensor_range))
    return "bad --sensor-range: must be > 0.5 m";
  if (!(c.t_task >= 0.0) || !std::isfinite(c.t_task)) return "bad --t-task: must be >= 0 s";
  if (!(c.scan_time >= 0.0) || !std::isfinite(c.scan_time))
    return "bad --scan-time: must be >= 0 s";
  if (c.handover != "balanced" && c.handover != "prospect" && c.handover != "none")
    return "bad --handover '" + c.handover + "' (balanced | prospect | none)";
  if (!(c.resolution >= 0.05 && c.resolution <= 1.0)) return "bad resolution: must be 0.05..1 m";
  if (!(c.max_step_m > 0.0)) return "bad --max-step: must be > 0 m";
  if (!(c.scan_spacing_m > 0.0)) return "bad scan spacing: must be > 0 m";
  if (c.subareas < 1) return "bad --subareas: must be >= 1";
  if (c.subarea_rows < 0) return "bad --subarea-rows: must be >= 0 (0: automatic)";
  if (!(c.event_loss >= 0.0 && c.event_loss < 1.0)) return "bad --loss: must be 0..1 (1 excluded)";
  if (!(c.latency_s >= 0.0 && c.latency_s <= 10.0)) return "bad --latency: must be 0..10 s";
  if (c.starts != "auto" && c.starts != "world" && c.starts != "opposite")
    return "bad --starts '" + c.starts + "' (auto | world | opposite)";
  return "";
}

bool simulate(const SimConfig& config, SimResult* result, std::string* error) {
  std::string err = validateConfig(config);
  if (!err.empty()) {
    if (error) *error = err;
    return false;
  }
  auto world = sim::World::load(config.world, &err);
  if (!world) {
    if (error) *error = "bad world: " + err;
    return false;
  }
  return simulate(*world, config, result, error);
}

bool simulate(const sim::World& world, const SimConfig& cfg, SimResult* out, std::string* error) {
  const std::string bad = validateConfig(cfg);
  if (!bad.empty()) {
    if (error) *error = bad;
    return false;
  }
  *out = SimResult{};
  out->world = world.name();
  out->master_strategy = cfg.master_strategy;
  out->slave_strategy = cfg.slave_strategy;
  std::mt19937 rng(cfg.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);

  // ---------------------------------------------------------------- grid layout and truth
  ex::GridParams gp;
  gp.resolution = cfg.resolution;
  gp.origin_x = world.origin().x();
  gp.origin_y = world.origin().y();
  gp.width = static_cast<int>(std::ceil(world.size().x() / cfg.resolution));
  gp.height = static_cast<int>(std::ceil(world.size().y() / cfg.resolution));
  if (gp.width < 4 || gp.height < 4) {
    if (error) *error = "bad world: too small for the grid";
    return false;
  }
  const int W = gp.width, H = gp.height, N = W * H;
  ex::OccupancyGrid layout(gp);
  const double robot_radius = 0.3;
  std::vector<uint8_t> free_truth(N, 0), blocked_truth(N, 1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const ex::Point2D c = layout.cellToWorld(ex::Cell{x, y});
      free_truth[layout.index(x, y)] = world.isFree(c.x, c.y) ? 1 : 0;
      blocked_truth[layout.index(x, y)] = world.isFreeDisc(c.x, c.y, robot_radius) ? 0 : 1;
    }

  // ---------------------------------------------------------------- start poses
  const int n_masters = cfg.masters;
  std::vector<ex::Pose2D> starts;
  for (int m = 0; m < n_masters; ++m) {
    const std::string name = "master" + std::to_string(m + 1);
    auto s = world.startPose(name);
    if (!s || !world.isFree(s->x, s->y)) {
      if (error) *error = "bad world: no free start pose for " + name;
      return false;
    }
    starts.push_back(ex::Pose2D{s->x, s->y, s->theta});
  }
  ex::DistanceTransform truth_dt;
  {
    const ex::Cell c0 = layout.worldToCell(ex::Point2D{starts[0].x, starts[0].y});
    truth_dt.compute(W, H, blocked_truth, {c0});
  }
  // Truth for coverage: free cells within 0.6 m of a cell the robot can reach.
  cv::Mat reach(H, W, CV_8U, cv::Scalar(0));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      reach.at<uint8_t>(y, x) = truth_dt.reachable(ex::Cell{x, y}) ? 1 : 0;
  {
    const int k = static_cast<int>(std::ceil(0.6 / cfg.resolution));
    cv::dilate(reach, reach,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * k + 1, 2 * k + 1)));
  }
  std::vector<uint8_t> truth(N, 0);
  size_t truth_count = 0;
  ex::Area area{1e18, 1e18, -1e18, -1e18};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int i = layout.index(x, y);
      truth[i] = free_truth[i] && reach.at<uint8_t>(y, x);
      if (!truth[i]) continue;
      ++truth_count;
      const ex::Point2D c = layout.cellToWorld(ex::Cell{x, y});
      area.min_x = std::min(area.min_x, c.x - 0.5 * cfg.resolution);
      area.min_y = std::min(area.min_y, c.y - 0.5 * cfg.resolution);
      area.max_x = std::max(area.max_x, c.x + 0.5 * cfg.resolution);
      area.max_y = std::max(area.max_y, c.y + 0.5 * cfg.resolution);
    }
  if (truth_count == 0) {
    if (error) *error = "bad world: master1's start reaches no free space";
    return false;
  }
  // The same starts for every strategy compared (issue 18): "opposite" only when asked for.
  const bool want_opposite = n_masters == 2 && cfg.starts == "opposite";
  if (want_opposite) {
    // 5.4.3: "the robots start from opposite corners": master2 at the reachable cell with
    // the most clearance among those furthest along the long axis from master1.
    const int axis = area.longAxis();
    const double c1 = axis == 0 ? starts[0].x : starts[0].y;
    const double mid =
        0.5 * ((axis == 0 ? area.min_x : area.min_y) + (axis == 0 ? area.max_x : area.max_y));
    double best = -1e18;
    ex::Pose2D p2 = starts[1];
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        if (!truth_dt.reachable(ex::Cell{x, y})) continue;
        const ex::Point2D c = layout.cellToWorld(ex::Cell{x, y});
        if (world.clearance(c.x, c.y) < 0.6) continue;
        const double along = (axis == 0 ? c.x : c.y);
        const double score = (c1 < mid ? along : -along) -
                             0.3 * std::fabs((axis == 0 ? c.y - starts[0].y : c.x - starts[0].x));
        if (score > best) {
          best = score;
          p2 = ex::Pose2D{c.x, c.y, c1 < mid ? M_PI : 0.0};
        }
      }
    starts[1] = p2;
  }

  // ---------------------------------------------------------------- masters
  // "nearest" is an explore_lite-style pair: nearest frontier by path cost on one merged map
  // (the edge maps travel as for the others), no target coordination (no acknowledgements).
  const bool coordinated = cfg.master_strategy != "nearest";
  std::vector<Master> masters(n_masters);
  std::vector<ex::TeamMember> team;
  for (int m = 0; m < n_masters; ++m) {
    masters[m].name = "master" + std::to_string(m + 1);
    masters[m].speed = speedOf(cfg, m);
    team.push_back(ex::TeamMember{masters[m].name, starts[m], masters[m].speed, true});
  }
  for (int m = 0; m < n_masters; ++m) {
    Master& r = masters[m];
    ex::StrategyParams sp;
    sp.name = (cfg.master_strategy == "subareas" || cfg.master_strategy == "dynamic")
                  ? cfg.master_strategy
                  : "frontier";
    // No area for frontier / dynamic / nearest / utility: they split what the robots have seen,
    // not the world's true extent. The sub-area strategy (5.4.2) is defined on a known area
    // (the building's size is its input): it alone gets the reachable free space's bounds.
    if (cfg.master_strategy == "subareas") sp.area = area;
    sp.subareas = cfg.subareas;
    sp.subarea_rows = cfg.subarea_rows;
    sp.t_task = cfg.t_task;
    if (cfg.master_strategy == "nearest") {
      sp.prospect.method = ex::SelectionMethod::NEAREST_FRONTIER;
      sp.prospect.use_coordination = false;
    } else if (cfg.master_strategy == "utility") {
      sp.prospect.method = ex::SelectionMethod::BURGARD;
    }
    sp.prospect.localizability.visibility_range = cfg.feature_range;
    sp.prospect.use_localizability = cfg.localizability;
    sp.prospect.a = cfg.weight_a;
    sp.prospect.b = cfg.weight_b;
    sp.prospect.normalize_distance = cfg.normalize_distance;
    sp.prospect.l_min = cfg.l_min;
    std::string e;
    auto strategy = ex::makeStrategy(sp, &e);
    if (!strategy) {
      if (error) *error = e;
      return false;
    }
    strategy->reset(team, r.name);
    ex::PlannerParams pp;
    pp.traversability.robot_radius = robot_radius;
    pp.traversability.comfort_clearance =
        0.8;  // master_explorer's defaults (config/master_explorer.yaml)
    pp.traversability.clearance_cost = 3.0;
    r.planner = std::make_unique<ex::ExplorationPlanner>(pp, std::move(strategy));
    r.own = std::make_unique<ex::OccupancyGrid>(gp);
    r.fused = std::make_unique<ex::OccupancyGrid>(gp);
    r.map = r.fused.get();
    for (int k = 0; k < n_masters; ++k)
      if (k != m) r.peers["master" + std::to_string(k + 1)] = Master::Peer{};
    r.pose = starts[m];
    r.stats.name = r.name;
    r.stats.role = "master";
    r.stats.speed = r.speed;
    r.stats.path.emplace_back(r.pose.x, r.pose.y);
  }

  // ---------------------------------------------------------------- helpers
  out->grid_width = W;
  out->grid_height = H;
  out->origin_x = gp.origin_x;
  out->origin_y = gp.origin_y;
  out->first_seen.assign(N, 0);
  for (int i = 0; i < N; ++i)
    if (!free_truth[i]) out->first_seen[i] = 255;
  long epoch = 0;
  const double coordination_range =
      cfg.coordination_range >= 0.0 ? cfg.coordination_range : cfg.sensor_range;
  const int range_cells = static_cast<int>(std::ceil(cfg.sensor_range / cfg.resolution)) + 1;

  // ---------------------------------------------------------------- communication (5.2.2)
  // Coordinated masters talk only through the protocol core (sim_network.h); "nearest"
  // masters exchange nothing.
  std::vector<std::string> names;
  for (const auto& r : masters) names.push_back(r.name);
  NetworkConfig ncfg;
  ncfg.latency_s = cfg.latency_s;
  ncfg.loss = cfg.event_loss;
  ncfg.seed = cfg.seed;
  SimNetwork net(names, ncfg);
  std::string net_error;
  auto sendAll = [&](int from, protocol::DataKind kind, uint8_t id,
                     const std::vector<uint8_t>& payload) {
    if (n_masters < 2) return;
    for (int k = 0; k < n_masters; ++k) {
      if (k == from) continue;
      std::string err;
      if (!net.send(masters[from].name, masters[k].name, kind, id, payload, net.now(), &err) &&
          net_error.empty())
        net_error = err;
    }
  };
  // The acknowledgement of 4.3.2 (POSITION ID 1): current target + strategy events.
  auto sendAck = [&](int from, const std::vector<ex::StrategyEvent>& events) {
    if (!coordinated) return;  // nearest: no target coordination
    Acknowledgement a;
    a.has_target = masters[from].has_target;
    a.target = masters[from].target;
    a.events = events;
    out->events_sent += static_cast<int>(events.size());
    sendAll(from, protocol::DataKind::POSITION,
            static_cast<uint8_t>(protocol::PositionId::MASTER_DESTINATION),
            encodeAcknowledgement(a));
  };
  const auto& lms = world.landmarks();
  auto landmarkAt = [&](const ex::Point2D& q) {
    for (size_t j = 0; j < lms.size(); ++j)
      if (std::hypot(lms[j].position.x() - q.x, lms[j].position.y() - q.y) < 1e-3)
        return static_cast<int>(j);
    return -1;
  };
  net.onDeliver([&](const std::string& to, const protocol::Message& msg, double) {
    int k = 0;
    while (k < n_masters && masters[k].name != to) ++k;
    if (k == n_masters) return;
    Master& r = masters[k];
    auto peer = r.peers.find(msg.source);
    if (peer == r.peers.end()) return;
    ++epoch;  // news: a waiting robot plans again
    if (msg.kind == protocol::DataKind::MAP &&
        msg.id_type == static_cast<uint8_t>(protocol::MapId::EDGE)) {
      if (auto e = decodeEdgeMap(msg.payload)) {
        // reconstruction by ray casting from the scanning position (5.2.1); the sender stood
        // there, so its footprint is free space too
        r.fused->insertEdgeMap(ex::Point2D{e->scan_pose.x, e->scan_pose.y}, e->obstacles,
                               e->free_ends);
        r.fused->clearDisc(ex::Point2D{e->scan_pose.x, e->scan_pose.y}, robot_radius);
      }
    } else if (msg.kind == protocol::DataKind::POSITION &&
               msg.id_type == static_cast<uint8_t>(protocol::PositionId::ACTUAL)) {
      --epoch;  // a position alone opens no new target
      if (auto q = decodePose(msg.payload)) {
        peer->second.pose = *q;
        peer->second.pose_known = true;
      }
    } else if (msg.kind == protocol::DataKind::POSITION &&
               msg.id_type == static_cast<uint8_t>(protocol::PositionId::MASTER_DESTINATION)) {
      if (auto a = decodeAcknowledgement(msg.payload, msg.source)) {
        peer->second.has_target = a->has_target;
        peer->second.target = a->target;
        peer->second.acked = true;
        // Both chose targets within each other's range at the same time (the messages crossed):
        // the robot with the larger name gives way and re-plans at its next waypoint, as
        // master_explorer does (doc/exploration.md).
        if (a->has_target && r.has_target && r.state == State::DRIVE && r.name > msg.source &&
            ex::distance(a->target, r.target) <= coordination_range)
          r.replan = true;
        for (const auto& e : a->events) {
          r.planner->strategy().onEvent(e);
          if (e.type != ex::StrategyEventType::FEATURE_EXTRACTED) continue;
          const int j = landmarkAt(e.position);  // the team's feature map (E^l) grows
          if (j >= 0 && !r.known[j]) {
            r.known[j] = 1;
            r.landmarks.push_back(ex::Landmark2D{e.position.x, e.position.y, 1.0});
          }
        }
      }
    }
  });

  auto scanAt = [&](int m) {
    Master& r = masters[m];
    const ex::LaserScan2D scan = makeScan(world, r.pose, cfg.sensor_range);
    r.own->insertScan(r.pose, scan);
    r.own->clearDisc(ex::Point2D{r.pose.x, r.pose.y}, robot_radius);
    if (r.map != r.own.get()) {
      r.map->insertScan(r.pose, scan);
      r.map->clearDisc(ex::Point2D{r.pose.x, r.pose.y}, robot_radius);
      // 5.2.1 / 4.3.2: the local map goes to the other masters as an edge map (map ID 0)
      ex::EdgeMapData edges;
      edges.scan_pose = r.pose;
      edges.sensor_range = cfg.sensor_range;
      // Every beam's end (no per-cell de-duplication as in appendScanToEdgeMap): deduplicated
      // ends leave cells that only the dropped beams crossed unknown at the receiver, and those
      // phantom frontiers sent a master 30 m back (at 2.9 kB per scan the link can afford it).
      for (size_t i = 0; i < scan.ranges.size(); ++i) {
        const double rg = scan.ranges[i];
        const double ang =
            r.pose.theta + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
        const bool hit = std::isfinite(rg) && rg < scan.range_max;
        const double d = hit ? rg : scan.range_max;
        const ex::Point2D q{r.pose.x + d * std::cos(ang), r.pose.y + d * std::sin(ang)};
        (hit ? edges.obstacles : edges.free_ends).push_back(q);
      }
      sendAll(m, protocol::DataKind::MAP, static_cast<uint8_t>(protocol::MapId::EDGE),
              encodeEdgeMap(edges));
    }
    ++epoch;
    const ex::Cell c = layout.worldToCell(ex::Point2D{r.pose.x, r.pose.y});
    for (int y = std::max(0, c.y - range_cells); y <= std::min(H - 1, c.y + range_cells); ++y)
      for (int x = std::max(0, c.x - range_cells); x <= std::min(W - 1, c.x + range_cells); ++x) {
        const int i = layout.index(x, y);
        if (out->first_seen[i] == 0 && r.own->logOdds()[i] != 0.0f)
          out->first_seen[i] = static_cast<uint8_t>(m + 1);
      }
  };
  auto coverage = [&]() {
    size_t seen = 0;
    for (int i = 0; i < N; ++i) {
      if (!truth[i]) continue;
      for (const auto& r : masters)
        if (r.own->logOdds()[i] != 0.0f) {  // explored: no longer at the prior
          ++seen;
          break;
        }
    }
    return static_cast<double>(seen) / static_cast<double>(truth_count);
  };
  // features: landmarks found by line of sight (5.4.1 "check the presence of natural landmarks")
  out->features_total = 0;
  for (const auto& lm : lms)
    if (!lm.isDistractor()) ++out->features_total;
  std::vector<int> found_by(lms.size(), -1);
  for (auto& r : masters) r.known.assign(lms.size(), 0);
  uint32_t next_task = 1;
  auto extract = [&](int m, double t) {
    Master& r = masters[m];
    const int step_group = m * 100000 + r.stats.steps;
    std::vector<ex::StrategyEvent> events;
    for (size_t j = 0; j < lms.size(); ++j) {
      const auto& lm = lms[j];
      if (lm.isDistractor()) continue;
      // a master extracts what it does not know yet (its own finds and the peers' messages)
      if (r.known[j]) continue;
      const double dx = lm.position.x() - r.pose.x, dy = lm.position.y() - r.pose.y;
      const double d = std::hypot(dx, dy);
      if (d > cfg.feature_range || d < 1e-6) continue;
      const double seen = world.castRay(r.pose.x, r.pose.y, std::atan2(dy, dx), d + 0.5);
      if (seen < d - 0.3) continue;  // occluded (the feature sits on the wall face)
      // One task per feature: the first master to find it creates it (the other's later
      // detection, before its message arrived, is an extraction but no second task).
      const bool first = found_by[j] < 0;
      if (first) found_by[j] = m;
      r.known[j] = 1;
      ++r.stats.tasks_done;
      r.landmarks.push_back(ex::Landmark2D{lm.position.x(), lm.position.y(), 1.0});
      events.push_back(ex::StrategyEvent{ex::StrategyEventType::FEATURE_EXTRACTED, r.name,
                                         ex::Point2D{lm.position.x(), lm.position.y()}, -1, t});
      if (!first) continue;
      // the task: a place 1 m in front of the feature, else where the master stood
      double px = lm.position.x() + std::cos(lm.yaw), py = lm.position.y() + std::sin(lm.yaw);
      const ex::Cell pc = layout.worldToCell(ex::Point2D{px, py});
      if (!layout.inBounds(pc) || !truth_dt.reachable(pc)) {
        px = r.pose.x;
        py = r.pose.y;
      }
      out->tasks.push_back(
          SimTask{next_task++, px, py, m, static_cast<uint32_t>(step_group), t, -1});
    }
    for (const auto& e : events) r.planner->strategy().onEvent(e);  // dynamic strategy: own event
    if (!events.empty()) sendAck(m, events);                        // ... then to the other (5.4.3)
  };

  // ---------------------------------------------------------------- master phase (5.4)
  for (int m = 0; m < n_masters; ++m) scanAt(m);
  double next_sample = 0.0;
  bool ended = false;
  double t = 0.0;
  const double retry_s = 2.0;
  while (!ended) {
    int m = 0;
    for (int k = 1; k < n_masters; ++k)
      if (masters[k].next_time < masters[m].next_time) m = k;
    Master& r = masters[m];
    t = r.next_time;
    if (t > cfg.max_time_s) break;
    net.advanceTo(t);  // messages due before this event are delivered first
    while (next_sample <= t) {
      out->coverage_over_time.emplace_back(next_sample, coverage());
      next_sample += cfg.coverage_sample_s;
    }
    switch (r.state) {
      case State::EXTRACT: {
        r.stats.stops.push_back({r.pose.x, r.pose.y, r.pose.theta});
        extract(m, t);
        r.stats.task_time_s += cfg.t_task;
        r.next_time = t + cfg.t_task;
        r.last_active = r.next_time;
        r.state = State::PLAN;
        break;
      }
      case State::WAIT:
      case State::PLAN: {
        // 4.2.4's example: "The first one chooses the best region ...; now, the second robot
        // uses a prospect value of 0 for this region": at the start the later masters choose
        // after the first one's acknowledgement arrived (at most 5 s), not in the same instant.
        if (coordinated && m > 0 && r.stats.steps == 0 && !r.peers[masters[0].name].acked &&
            t < cfg.t_task + 5.0) {
          r.next_time = t + 0.05;
          break;
        }
        for (const auto& o : masters) {
          if (&o == &r) continue;
          const auto& pi = r.peers[o.name];  // last actual position received (POSITION ID 0)
          if (pi.pose_known)
            r.planner->strategy().updateMember(ex::TeamMember{o.name, pi.pose, o.speed, true});
        }
        ex::StrategyInput in;
        in.self = r.name;
        in.time = t;
        in.pose = r.pose;
        in.landmarks = &r.landmarks;
        if (coordinated)
          for (const auto& kv : r.peers)  // the acknowledged targets received (4.3.2)
            if (kv.second.has_target)
              in.reservations.push_back(
                  ex::Reservation{kv.first, kv.second.target, coordination_range});  // eq. 4.4
        ex::PlanResult plan = r.planner->plan(*r.map, in);
        if (std::getenv("COOP_SIM_TRACE"))
          std::fprintf(
              stderr, "t=%.2f %s at (%.1f,%.1f) res=%zu region=%d target=(%.1f,%.1f) regions=%zu\n",
              t, r.name.c_str(), r.pose.x, r.pose.y, in.reservations.size(), plan.region,
              plan.target.x, plan.target.y, plan.regions.size());
        const bool had_target = r.has_target;
        const ex::Point2D old_target = r.target;
        if (ex::distance(ex::Point2D{r.pose.x, r.pose.y},
                         ex::Point2D{r.sent_pose.x, r.sent_pose.y}) > 1e-6 ||
            r.stats.steps == 0) {
          r.sent_pose = r.pose;  // actual position (POSITION ID 0) at every new stop
          sendAll(m, protocol::DataKind::POSITION,
                  static_cast<uint8_t>(protocol::PositionId::ACTUAL), encodePose(r.pose));
        }
        if (plan.region >= 0 && plan.path_cells.size() >= 2) {
          // Progress watchdog, as master_explorer's stuck_timeout ("no progress: count a
          // failure"): heading for the same place (within 1.5 m) for 4 steps without getting
          // 0.5 m closer means the map flips between two routes (a grazed thin wall); the
          // target counts as failed and is blacklisted after the planner's max_failures.
          if (ex::distance(plan.target, r.watch_target) <= 1.5) {
            if (plan.path_length_m < r.watch_best - 0.5) {
              r.watch_best = plan.path_length_m;
              r.watch_stale = 0;
            } else if (++r.watch_stale >= 4) {
              r.planner->reportFailure(plan.target);
              r.watch_stale = 0;
              r.watch_best = std::numeric_limits<double>::infinity();
            }
          } else {
            r.watch_target = plan.target;
            r.watch_best = plan.path_length_m;
            r.watch_stale = 0;
          }
          // a movement step: at most max_step_m of the path, waypoints every scan_spacing_m
          std::vector<ex::Point2D> pts = ex::cellsToWorld(*r.map, plan.path_cells);
          pts.front() = ex::Point2D{r.pose.x, r.pose.y};
          r.waypoints.clear();
          double done = 0.0, since = 0.0;
          for (size_t i = 1; i < pts.size() && done < cfg.max_step_m - 1e-9; ++i) {
            const double seg = ex::distance(pts[i - 1], pts[i]);
            done += seg;
            since += seg;
            if (since >= cfg.scan_spacing_m - 1e-9 || i + 1 == pts.size() ||
                done >= cfg.max_step_m - 1e-9) {
              r.waypoints.push_back(pts[i]);
              since = 0.0;
            }
          }
          r.wp = 0;
          r.has_target = true;
          r.target = plan.target;
          r.state = State::DRIVE;
          ++r.stats.steps;
          r.zero_moves = 0;
          const ex::Point2D& w0 = r.waypoints.front();
          r.next_time = t + ex::distance(ex::Point2D{r.pose.x, r.pose.y}, w0) / r.speed;
        } else if (plan.region >= 0) {
          // already at the target but the frontier stays: the planner's blacklist (4.3.1)
          r.planner->reportFailure(plan.target);
          if (++r.zero_moves > 50) r.planner->reportFailure(plan.target);
          r.next_time = t + 1e-3;
          r.state = State::PLAN;
        } else {
          if (r.has_target) ++epoch;  // its reservation is released: the others may plan again
          r.has_target = false;
          r.state = State::WAIT;
          r.failed_epoch = epoch;
          bool all = true;
          for (const auto& o : masters)
            all = all && o.state == State::WAIT && o.failed_epoch == epoch;
          if (all && net.inFlight() == 0) ended = true;  // nothing new can arrive
          r.next_time = t + retry_s;
        }
        // 4.3.2: a new target (or none held any more) and the strategy's events go out
        const bool changed = r.has_target != had_target ||
                             (r.has_target && ex::distance(r.target, old_target) > 1e-6);
        if (changed || !plan.decision.events.empty()) sendAck(m, plan.decision.events);
        break;
      }
      case State::DRIVE: {
        const ex::Point2D w = r.waypoints[r.wp];
        const double leg = ex::distance(ex::Point2D{r.pose.x, r.pose.y}, w);
        // Physics: the map may be wrong (a thin wall cleared by grazing beams at the coarse
        // grid); the robot cannot drive through a wall. It stops, the target counts as failed
        // (blacklisted, 4.3.1) and it plans again.
        if (leg > 1e-9 &&
            (world.castRay(r.pose.x, r.pose.y, std::atan2(w.y - r.pose.y, w.x - r.pose.x), leg) <
                 leg - 1e-6 ||
             !world.isFreeDisc(w.x, w.y, 0.5 * robot_radius))) {
          r.planner->reportFailure(r.target);
          r.planner->reportFailure(r.target);
          r.has_target = false;
          r.state = State::PLAN;
          r.next_time = t + 1.0;
          break;
        }
        r.stats.path_length_m += leg;
        r.stats.navigation_time_s += leg / r.speed;
        if (leg > 1e-9) r.pose.theta = std::atan2(w.y - r.pose.y, w.x - r.pose.x);
        r.pose.x = w.x;
        r.pose.y = w.y;
        r.stats.path.emplace_back(w.x, w.y);
        scanAt(m);
        if (r.replan) {
          r.replan = false;
          r.state = State::PLAN;
          r.next_time = t;
        } else if (++r.wp < r.waypoints.size()) {
          r.next_time = t + ex::distance(w, r.waypoints[r.wp]) / r.speed;
        } else {
          r.state = State::EXTRACT;  // arrived: the stop of this movement step
          r.next_time = t;
        }
        r.last_active = t;
        break;
      }
    }
  }
  if (!net_error.empty()) {
    if (error) *error = "protocol refused a message: " + net_error;
    return false;
  }
  {
    const NetworkStats& ns = net.stats();
    out->messages_sent = ns.messages_sent;
    out->messages_delivered = ns.messages_delivered;
    out->messages_failed = ns.messages_failed;
    out->events_lost = static_cast<int>(ns.messages_failed);
    out->packets = ns.packets;
    out->packets_lost = ns.packets_lost;
    out->payload_bytes = ns.payload_bytes;
    out->message_latency_mean_s = ns.latency_mean_s;
    out->message_latency_max_s = ns.latency_max_s;
  }
  double exploration = 0.0;
  for (const auto& r : masters) exploration = std::max(exploration, r.last_active);
  out->exploration_time_s = exploration;
  const double cov = coverage();
  while (next_sample <= exploration) {
    out->coverage_over_time.emplace_back(next_sample, cov);
    next_sample += cfg.coverage_sample_s;
  }
  out->coverage_over_time.emplace_back(exploration, cov);
  out->coverage = cov;
  {
    size_t any = 0, multi = 0;
    for (int i = 0; i < N; ++i) {
      if (!truth[i]) continue;
      int c = 0;
      for (const auto& r : masters) c += r.own->logOdds()[i] != 0.0f ? 1 : 0;
      any += c > 0;
      multi += c > 1;
    }
    out->overlap_ratio = any ? static_cast<double>(multi) / static_cast<double>(any) : 0.0;
  }
  for (const auto& lm_found : found_by) out->features_found += lm_found >= 0 ? 1 : 0;
  for (auto& r : masters) {
    r.stats.finished_s = r.last_active;
    r.stats.idle_time_s =
        std::max(0.0, exploration - r.stats.navigation_time_s - r.stats.task_time_s);
    out->robots.push_back(r.stats);
    std::vector<std::array<double, 4>> owned;
    for (const auto& a : r.planner->strategy().ownedAreas(r.name))
      owned.push_back({a.min_x, a.min_y, a.max_x, a.max_y});
    out->owned_areas.push_back(owned);
  }

  // ---------------------------------------------------------------- slave phase (5.5)
  std::vector<const ex::OccupancyGrid*> team_maps;
  for (const auto& r : masters) team_maps.push_back(r.map);
  double slave_makespan = 0.0;
  if (cfg.slaves > 0 && !runSlavePhase(world, cfg, layout, team_maps, starts, robot_radius, out,
                                       &slave_makespan, error))
    return false;
  out->slave_time_s = slave_makespan;
  out->total_time_s = out->exploration_time_s + slave_makespan;
  return true;
}

std::string toJson(const SimResult& r, const SimConfig& c) {
  nlohmann::json j;
  j["world"] = r.world;
  j["masters"] = c.masters;
  j["slaves"] = c.slaves;
  j["master_strategy"] = r.master_strategy;
  j["slave_strategy"] = r.slave_strategy;
  j["handover"] = c.handover;
  j["seed"] = c.seed;
  j["t_task_s"] = c.t_task;
  j["scan_time_s"] = c.scan_time;
  j["sensor_range_m"] = c.sensor_range;
  j["localizability"] = c.localizability;
  j["subareas"] = c.subareas;
  j["subarea_rows"] = c.subarea_rows;
  j["exploration_time_s"] = r.exploration_time_s;
  j["slave_time_s"] = r.slave_time_s;
  j["total_time_s"] = r.total_time_s;
  j["coverage"] = r.coverage;
  j["overlap_ratio"] = r.overlap_ratio;
  j["features_total"] = r.features_total;
  j["features_found"] = r.features_found;
  j["tasks"] = r.tasks.size();
  j["events_sent"] = r.events_sent;
  j["events_lost"] = r.events_lost;
  j["protocol"] = {{"messages_sent", r.messages_sent},
                   {"messages_delivered", r.messages_delivered},
                   {"messages_failed", r.messages_failed},
                   {"packets", r.packets},
                   {"packets_lost", r.packets_lost},
                   {"payload_bytes", r.payload_bytes},
                   {"latency_mean_s", r.message_latency_mean_s},
                   {"latency_max_s", r.message_latency_max_s}};
  j["prospect"] = {
      {"a", c.weight_a},
      {"b", c.weight_b},
      {"normalize_distance", c.normalize_distance},
      {"l_min", c.l_min},
      {"coordination_range_m", c.coordination_range >= 0 ? c.coordination_range : c.sensor_range}};
  j["loss"] = c.event_loss;
  j["latency_s"] = c.latency_s;
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& rr : r.robots) {
    robots.push_back({{"name", rr.name},
                      {"role", rr.role},
                      {"speed", rr.speed},
                      {"path_length_m", rr.path_length_m},
                      {"navigation_time_s", rr.navigation_time_s},
                      {"task_time_s", rr.task_time_s},
                      {"idle_time_s", rr.idle_time_s},
                      {"finished_s", rr.finished_s},
                      {"steps", rr.steps},
                      {"tasks_done", rr.tasks_done}});
  }
  j["robots"] = robots;
  nlohmann::json cov = nlohmann::json::array();
  for (const auto& p : r.coverage_over_time) cov.push_back({p.first, p.second});
  j["coverage_over_time"] = cov;
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& owned : r.owned_areas) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& b : owned) a.push_back({b[0], b[1], b[2], b[3]});
    parts.push_back(a);
  }
  j["final_partition"] = parts;
  // share of the explored cells each master saw first (the "final partition" of Figs. 5.10-5.14)
  std::vector<double> share(c.masters, 0.0);
  double total = 0.0;
  for (uint8_t v : r.first_seen)
    if (v >= 1 && v <= c.masters) {
      share[v - 1] += 1.0;
      total += 1.0;
    }
  for (auto& s : share) s = total > 0 ? s / total : 0.0;
  j["first_seen_share"] = share;
  return j.dump(1);
}

bool writePng(const sim::World& world, const SimResult& r, const std::string& file,
              std::string* error) {
  const int px = 4;  // pixels per grid cell
  const int W = r.grid_width, H = r.grid_height;
  if (W <= 0 || H <= 0) {
    if (error) *error = "nothing to draw";
    return false;
  }
  const double res = world.size().x() / W;
  cv::Mat img(H * px, W * px, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Vec3b colours[] = {{240, 240, 240}, {255, 200, 170}, {170, 200, 255}};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const uint8_t v = r.first_seen[y * W + x];
      const cv::Vec3b c = v == 255 ? cv::Vec3b(60, 60, 60) : colours[std::min<int>(v, 2)];
      cv::rectangle(img, cv::Rect(x * px, (H - 1 - y) * px, px, px), cv::Scalar(c[0], c[1], c[2]),
                    cv::FILLED);
    }
  auto toPx = [&](double wx, double wy) {
    return cv::Point(static_cast<int>((wx - r.origin_x) / res * px),
                     static_cast<int>((H - (wy - r.origin_y) / res) * px));
  };
  const cv::Scalar robot_col[] = {{200, 60, 0},  {0, 80, 220},  {0, 160, 0}, {160, 0, 160},
                                  {0, 160, 160}, {100, 100, 0}, {0, 0, 0}};
  for (size_t m = 0; m < r.owned_areas.size(); ++m)
    for (const auto& a : r.owned_areas[m])
      cv::rectangle(img, toPx(a[0], a[3]), toPx(a[2], a[1]), robot_col[m % 7], 1);
  for (size_t i = 0; i < r.robots.size(); ++i) {
    const auto& rr = r.robots[i];
    std::vector<cv::Point> pts;
    for (const auto& p : rr.path) pts.push_back(toPx(p.first, p.second));
    const cv::Scalar col = rr.role == "master" ? robot_col[i % 2] : robot_col[2 + i % 5];
    if (pts.size() >= 2) cv::polylines(img, pts, false, col, rr.role == "master" ? 2 : 1);
    if (!pts.empty()) cv::circle(img, pts.front(), 6, col, cv::FILLED);
  }
  for (const auto& lm : world.landmarks())
    if (!lm.isDistractor())
      cv::circle(img, toPx(lm.position.x(), lm.position.y()), 4, cv::Scalar(0, 0, 255), cv::FILLED);
  for (const auto& t : r.tasks) {
    const cv::Scalar col = t.slave >= 0 ? robot_col[2 + t.slave % 5] : cv::Scalar(0, 0, 0);
    cv::rectangle(img, toPx(t.x, t.y) - cv::Point(3, 3), toPx(t.x, t.y) + cv::Point(3, 3), col,
                  cv::FILLED);
  }
  std::ostringstream title;
  title << r.master_strategy << "  exploration " << static_cast<int>(r.exploration_time_s)
        << " s  coverage " << static_cast<int>(100 * r.coverage) << "%  overlap "
        << static_cast<int>(100 * r.overlap_ratio) << "%";
  if (r.slave_time_s > 0)
    title << "  slaves (" << r.slave_strategy << ") " << static_cast<int>(r.slave_time_s) << " s";
  cv::putText(img, title.str(), cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1);
  try {
    if (!cv::imwrite(file, img)) {
      if (error) *error = "cannot write " + file;
      return false;
    }
  } catch (const cv::Exception& e) {
    if (error) *error = "cannot write " + file + ": " + e.what();
    return false;
  }
  return true;
}

}  // namespace strategy_sim
}  // namespace coop_mapping
