// The "steps" model of coop_sim (simulator.h, sim_models.h): the discrete-event master phase
// of thesis 5.4.1 (movement steps, t_task per stop), then the slave phase (slave_phase.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>

#include "coop_mapping/exploration/planner.h"
#include "coop_mapping/strategy_sim/sim_models.h"
#include "coop_mapping/strategy_sim/sim_network.h"

namespace coop_mapping {
namespace strategy_sim {

namespace ex = coop_mapping::exploration;

namespace {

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
  ex::Point2D watch_target{1e9, 1e9};  ///< progress watchdog (see planStep)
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

ex::StrategyParams strategyParams(const SimConfig& cfg, const ex::Area& area) {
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
  return sp;
}

/// One run of the steps model: the world's truth, the masters, the protocol, the event loop.
class StepsModel {
 public:
  StepsModel(const sim::World& world, const SimConfig& cfg, SimResult* out)
      : world_(world), cfg_(cfg), out_(out), lms_(world.landmarks()) {}

  bool run(std::string* error) {
    if (!setupWorld(error) || !setupMasters(error)) return false;
    setupNetwork();
    masterPhase();
    if (!net_error_.empty()) {
      if (error) *error = "protocol refused a message: " + net_error_;
      return false;
    }
    collectResults();
    // ---------------------------------------------------------------- slave phase (5.5)
    std::vector<const ex::OccupancyGrid*> team_maps;
    for (const auto& r : masters_) team_maps.push_back(r.map);
    double slave_makespan = 0.0;
    if (cfg_.slaves > 0 && !runSlavePhase(world_, cfg_, *layout_, team_maps, starts_, kRobotRadius,
                                          out_, &slave_makespan, error))
      return false;
    out_->slave_time_s = slave_makespan;
    out_->total_time_s = out_->exploration_time_s + slave_makespan;
    return true;
  }

 private:
  static constexpr double kRobotRadius = 0.3;
  static constexpr double kRetryS = 2.0;

  bool setupWorld(std::string* error) {
    ex::GridParams gp;
    if (!makeLayout(world_, cfg_, &gp, error)) return false;
    layout_ = std::make_unique<ex::OccupancyGrid>(gp);
    if (!worldStarts(world_, cfg_.masters, &starts_, error)) return false;
    if (!makeGroundTruth(world_, gp, starts_[0], kRobotRadius, &truth_, error)) return false;
    applyOppositeStart(world_, cfg_, truth_, &starts_);
    out_->grid_width = truth_.width;
    out_->grid_height = truth_.height;
    out_->origin_x = gp.origin_x;
    out_->origin_y = gp.origin_y;
    out_->first_seen.assign(truth_.cells, 0);
    for (int i = 0; i < truth_.cells; ++i)
      if (!truth_.free[i]) out_->first_seen[i] = 255;
    coordination_range_ =
        cfg_.coordination_range >= 0.0 ? cfg_.coordination_range : cfg_.sensor_range;
    range_cells_ = static_cast<int>(std::ceil(cfg_.sensor_range / cfg_.resolution)) + 1;
    // features: landmarks found by line of sight (5.4.1 "check the presence of natural
    // landmarks")
    out_->features_total = 0;
    for (const auto& lm : lms_)
      if (!lm.isDistractor()) ++out_->features_total;
    found_by_.assign(lms_.size(), -1);
    return true;
  }

  // "nearest" is an explore_lite-style pair: nearest frontier by path cost on one merged map
  // (the edge maps travel as for the others), no target coordination (no acknowledgements).
  bool setupMasters(std::string* error) {
    const int n = cfg_.masters;
    coordinated_ = cfg_.master_strategy != "nearest";
    masters_.resize(n);
    std::vector<ex::TeamMember> team;
    for (int m = 0; m < n; ++m) {
      masters_[m].name = "master" + std::to_string(m + 1);
      masters_[m].speed = speedOf(cfg_, m);
      team.push_back(ex::TeamMember{masters_[m].name, starts_[m], masters_[m].speed, true});
    }
    for (int m = 0; m < n; ++m) {
      Master& r = masters_[m];
      std::string e;
      auto strategy = ex::makeStrategy(strategyParams(cfg_, truth_.area), &e);
      if (!strategy) {
        if (error) *error = e;
        return false;
      }
      strategy->reset(team, r.name);
      ex::PlannerParams pp;
      pp.traversability.robot_radius = kRobotRadius;
      pp.traversability.comfort_clearance =
          0.8;  // master_explorer's defaults (config/master_explorer.yaml)
      pp.traversability.clearance_cost = 3.0;
      r.planner = std::make_unique<ex::ExplorationPlanner>(pp, std::move(strategy));
      r.own = std::make_unique<ex::OccupancyGrid>(truth_.grid);
      r.fused = std::make_unique<ex::OccupancyGrid>(truth_.grid);
      r.map = r.fused.get();
      for (int k = 0; k < n; ++k)
        if (k != m) r.peers["master" + std::to_string(k + 1)] = Master::Peer{};
      r.pose = starts_[m];
      r.stats.name = r.name;
      r.stats.role = "master";
      r.stats.speed = r.speed;
      r.stats.path.emplace_back(r.pose.x, r.pose.y);
      r.known.assign(lms_.size(), 0);
    }
    return true;
  }

  // ---------------------------------------------------------------- communication (5.2.2)
  // Coordinated masters talk only through the protocol core (sim_network.h); "nearest"
  // masters exchange nothing.
  void setupNetwork() {
    std::vector<std::string> names;
    for (const auto& r : masters_) names.push_back(r.name);
    NetworkConfig ncfg;
    ncfg.latency_s = cfg_.latency_s;
    ncfg.loss = cfg_.event_loss;
    ncfg.seed = cfg_.seed;
    net_ = std::make_unique<SimNetwork>(names, ncfg);
    net_->onDeliver(
        [this](const std::string& to, const protocol::Message& msg, double) { deliver(to, msg); });
  }

  void sendAll(int from, protocol::DataKind kind, uint8_t id, const std::vector<uint8_t>& payload) {
    const int n = cfg_.masters;
    if (n < 2) return;
    for (int k = 0; k < n; ++k) {
      if (k == from) continue;
      std::string err;
      if (!net_->send(masters_[from].name, masters_[k].name, kind, id, payload, net_->now(),
                      &err) &&
          net_error_.empty())
        net_error_ = err;
    }
  }

  // The acknowledgement of 4.3.2 (POSITION ID 1): current target + strategy events.
  void sendAck(int from, const std::vector<ex::StrategyEvent>& events) {
    if (!coordinated_) return;  // nearest: no target coordination
    Acknowledgement a;
    a.has_target = masters_[from].has_target;
    a.target = masters_[from].target;
    a.events = events;
    out_->events_sent += static_cast<int>(events.size());
    sendAll(from, protocol::DataKind::POSITION,
            static_cast<uint8_t>(protocol::PositionId::MASTER_DESTINATION),
            encodeAcknowledgement(a));
  }

  int landmarkAt(const ex::Point2D& q) const {
    for (size_t j = 0; j < lms_.size(); ++j)
      if (std::hypot(lms_[j].position.x() - q.x, lms_[j].position.y() - q.y) < 1e-3)
        return static_cast<int>(j);
    return -1;
  }

  void deliver(const std::string& to, const protocol::Message& msg) {
    int k = 0;
    while (k < cfg_.masters && masters_[k].name != to) ++k;
    if (k == cfg_.masters) return;
    Master& r = masters_[k];
    auto peer = r.peers.find(msg.source);
    if (peer == r.peers.end()) return;
    ++epoch_;  // news: a waiting robot plans again
    if (msg.kind == protocol::DataKind::MAP &&
        msg.id_type == static_cast<uint8_t>(protocol::MapId::EDGE)) {
      if (auto e = decodeEdgeMap(msg.payload)) {
        // reconstruction by ray casting from the scanning position (5.2.1); the sender stood
        // there, so its footprint is free space too
        r.fused->insertEdgeMap(ex::Point2D{e->scan_pose.x, e->scan_pose.y}, e->obstacles,
                               e->free_ends);
        r.fused->clearDisc(ex::Point2D{e->scan_pose.x, e->scan_pose.y}, kRobotRadius);
      }
    } else if (msg.kind == protocol::DataKind::POSITION &&
               msg.id_type == static_cast<uint8_t>(protocol::PositionId::ACTUAL)) {
      --epoch_;  // a position alone opens no new target
      if (auto q = decodePose(msg.payload)) {
        peer->second.pose = *q;
        peer->second.pose_known = true;
      }
    } else if (msg.kind == protocol::DataKind::POSITION &&
               msg.id_type == static_cast<uint8_t>(protocol::PositionId::MASTER_DESTINATION)) {
      if (auto a = decodeAcknowledgement(msg.payload, msg.source))
        receiveAck(r, msg.source, peer->second, *a);
    }
  }

  void receiveAck(Master& r, const std::string& source, Master::Peer& peer,
                  const Acknowledgement& a) {
    peer.has_target = a.has_target;
    peer.target = a.target;
    peer.acked = true;
    // Both chose targets within each other's range at the same time (the messages crossed):
    // the robot with the larger name gives way and re-plans at its next waypoint, as
    // master_explorer does (doc/exploration.md).
    if (a.has_target && r.has_target && r.state == State::DRIVE && r.name > source &&
        ex::distance(a.target, r.target) <= coordination_range_)
      r.replan = true;
    for (const auto& e : a.events) {
      r.planner->strategy().onEvent(e);
      if (e.type != ex::StrategyEventType::FEATURE_EXTRACTED) continue;
      const int j = landmarkAt(e.position);  // the team's feature map (E^l) grows
      if (j >= 0 && !r.known[j]) {
        r.known[j] = 1;
        r.landmarks.push_back(ex::Landmark2D{e.position.x, e.position.y, 1.0});
      }
    }
  }

  void sendEdgeMap(int m, const ex::LaserScan2D& scan) {
    const Master& r = masters_[m];
    // 5.2.1 / 4.3.2: the local map goes to the other masters as an edge map (map ID 0)
    ex::EdgeMapData edges;
    edges.scan_pose = r.pose;
    edges.sensor_range = cfg_.sensor_range;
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

  void scanAt(int m) {
    Master& r = masters_[m];
    const ex::LaserScan2D scan = makeScan(world_, r.pose, cfg_.sensor_range);
    r.own->insertScan(r.pose, scan);
    r.own->clearDisc(ex::Point2D{r.pose.x, r.pose.y}, kRobotRadius);
    if (r.map != r.own.get()) {
      r.map->insertScan(r.pose, scan);
      r.map->clearDisc(ex::Point2D{r.pose.x, r.pose.y}, kRobotRadius);
      sendEdgeMap(m, scan);
    }
    ++epoch_;
    const int W = truth_.width, H = truth_.height;
    const ex::Cell c = layout_->worldToCell(ex::Point2D{r.pose.x, r.pose.y});
    for (int y = std::max(0, c.y - range_cells_); y <= std::min(H - 1, c.y + range_cells_); ++y)
      for (int x = std::max(0, c.x - range_cells_); x <= std::min(W - 1, c.x + range_cells_); ++x) {
        const int i = layout_->index(x, y);
        if (out_->first_seen[i] == 0 && r.own->logOdds()[i] != 0.0f)
          out_->first_seen[i] = static_cast<uint8_t>(m + 1);
      }
  }

  double coverage() const {
    size_t seen = 0;
    for (int i = 0; i < truth_.cells; ++i) {
      if (!truth_.reachable_free[i]) continue;
      for (const auto& r : masters_)
        if (r.own->logOdds()[i] != 0.0f) {  // explored: no longer at the prior
          ++seen;
          break;
        }
    }
    return static_cast<double>(seen) / static_cast<double>(truth_.reachable_count);
  }

  void extract(int m, double t) {
    Master& r = masters_[m];
    const int step_group = m * 100000 + r.stats.steps;
    std::vector<ex::StrategyEvent> events;
    for (size_t j = 0; j < lms_.size(); ++j) {
      const auto& lm = lms_[j];
      if (lm.isDistractor()) continue;
      // a master extracts what it does not know yet (its own finds and the peers' messages)
      if (r.known[j]) continue;
      const double dx = lm.position.x() - r.pose.x, dy = lm.position.y() - r.pose.y;
      const double d = std::hypot(dx, dy);
      if (d > cfg_.feature_range || d < 1e-6) continue;
      const double seen = world_.castRay(r.pose.x, r.pose.y, std::atan2(dy, dx), d + 0.5);
      if (seen < d - 0.3) continue;  // occluded (the feature sits on the wall face)
      // One task per feature: the first master to find it creates it (the other's later
      // detection, before its message arrived, is an extraction but no second task).
      const bool first = found_by_[j] < 0;
      if (first) found_by_[j] = m;
      r.known[j] = 1;
      ++r.stats.tasks_done;
      r.landmarks.push_back(ex::Landmark2D{lm.position.x(), lm.position.y(), 1.0});
      events.push_back(ex::StrategyEvent{ex::StrategyEventType::FEATURE_EXTRACTED, r.name,
                                         ex::Point2D{lm.position.x(), lm.position.y()}, -1, t});
      if (!first) continue;
      // the task: a place 1 m in front of the feature, else where the master stood
      double px = lm.position.x() + std::cos(lm.yaw), py = lm.position.y() + std::sin(lm.yaw);
      const ex::Cell pc = layout_->worldToCell(ex::Point2D{px, py});
      if (!layout_->inBounds(pc) || !truth_.reach.reachable(pc)) {
        px = r.pose.x;
        py = r.pose.y;
      }
      out_->tasks.push_back(
          SimTask{next_task_++, px, py, m, static_cast<uint32_t>(step_group), t, -1});
    }
    for (const auto& e : events) r.planner->strategy().onEvent(e);  // dynamic: own event
    if (!events.empty()) sendAck(m, events);                        // ... then to the other
  }

  // ---------------------------------------------------------------- master phase (5.4)
  void masterPhase() {
    for (int m = 0; m < cfg_.masters; ++m) scanAt(m);
    while (!ended_) {
      int m = 0;
      for (int k = 1; k < cfg_.masters; ++k)
        if (masters_[k].next_time < masters_[m].next_time) m = k;
      Master& r = masters_[m];
      const double t = r.next_time;
      if (t > cfg_.max_time_s) break;
      net_->advanceTo(t);  // messages due before this event are delivered first
      while (next_sample_ <= t) {
        out_->coverage_over_time.emplace_back(next_sample_, coverage());
        next_sample_ += cfg_.coverage_sample_s;
      }
      switch (r.state) {
        case State::EXTRACT:
          r.stats.stops.push_back({r.pose.x, r.pose.y, r.pose.theta});
          extract(m, t);
          r.stats.task_time_s += cfg_.t_task;
          r.next_time = t + cfg_.t_task;
          r.last_active = r.next_time;
          r.state = State::PLAN;
          break;
        case State::WAIT:
        case State::PLAN:
          planStep(m, t);
          break;
        case State::DRIVE:
          driveStep(m, t);
          break;
      }
    }
  }

  void planStep(int m, double t) {
    Master& r = masters_[m];
    // 4.2.4's example: "The first one chooses the best region ...; now, the second robot
    // uses a prospect value of 0 for this region": at the start the later masters choose
    // after the first one's acknowledgement arrived (at most 5 s), not in the same instant.
    if (coordinated_ && m > 0 && r.stats.steps == 0 && !r.peers[masters_[0].name].acked &&
        t < cfg_.t_task + 5.0) {
      r.next_time = t + 0.05;
      return;
    }
    for (const auto& o : masters_) {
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
    if (coordinated_)
      for (const auto& kv : r.peers)  // the acknowledged targets received (4.3.2)
        if (kv.second.has_target)
          in.reservations.push_back(
              ex::Reservation{kv.first, kv.second.target, coordination_range_});  // eq. 4.4
    ex::PlanResult plan = r.planner->plan(*r.map, in);
    if (std::getenv("COOP_SIM_TRACE"))
      std::fprintf(stderr,
                   "t=%.2f %s at (%.1f,%.1f) res=%zu region=%d target=(%.1f,%.1f) regions=%zu\n", t,
                   r.name.c_str(), r.pose.x, r.pose.y, in.reservations.size(), plan.region,
                   plan.target.x, plan.target.y, plan.regions.size());
    const bool had_target = r.has_target;
    const ex::Point2D old_target = r.target;
    if (ex::distance(ex::Point2D{r.pose.x, r.pose.y}, ex::Point2D{r.sent_pose.x, r.sent_pose.y}) >
            1e-6 ||
        r.stats.steps == 0) {
      r.sent_pose = r.pose;  // actual position (POSITION ID 0) at every new stop
      sendAll(m, protocol::DataKind::POSITION, static_cast<uint8_t>(protocol::PositionId::ACTUAL),
              encodePose(r.pose));
    }
    if (plan.region >= 0 && plan.path_cells.size() >= 2) {
      startMovementStep(m, t, plan);
    } else if (plan.region >= 0) {
      // already at the target but the frontier stays: the planner's blacklist (4.3.1)
      r.planner->reportFailure(plan.target);
      if (++r.zero_moves > 50) r.planner->reportFailure(plan.target);
      r.next_time = t + 1e-3;
      r.state = State::PLAN;
    } else {
      if (r.has_target) ++epoch_;  // its reservation is released: the others may plan again
      r.has_target = false;
      r.state = State::WAIT;
      r.failed_epoch = epoch_;
      bool all = true;
      for (const auto& o : masters_)
        all = all && o.state == State::WAIT && o.failed_epoch == epoch_;
      if (all && net_->inFlight() == 0) ended_ = true;  // nothing new can arrive
      r.next_time = t + kRetryS;
    }
    // 4.3.2: a new target (or none held any more) and the strategy's events go out
    const bool changed =
        r.has_target != had_target || (r.has_target && ex::distance(r.target, old_target) > 1e-6);
    if (changed || !plan.decision.events.empty()) sendAck(m, plan.decision.events);
  }

  void startMovementStep(int m, double t, const ex::PlanResult& plan) {
    Master& r = masters_[m];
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
    for (size_t i = 1; i < pts.size() && done < cfg_.max_step_m - 1e-9; ++i) {
      const double seg = ex::distance(pts[i - 1], pts[i]);
      done += seg;
      since += seg;
      if (since >= cfg_.scan_spacing_m - 1e-9 || i + 1 == pts.size() ||
          done >= cfg_.max_step_m - 1e-9) {
        r.waypoints.push_back(pts[i]);
        since = 0.0;
      }
    }
    r.wp = 0;
    r.has_target = true;
    r.target = plan.target;
    if (!r.stats.has_first_target) {
      r.stats.has_first_target = true;
      r.stats.first_target = {plan.target.x, plan.target.y};
      r.stats.first_target_s = t;
    }
    r.state = State::DRIVE;
    ++r.stats.steps;
    r.zero_moves = 0;
    const ex::Point2D& w0 = r.waypoints.front();
    r.next_time = t + ex::distance(ex::Point2D{r.pose.x, r.pose.y}, w0) / r.speed;
  }

  void driveStep(int m, double t) {
    Master& r = masters_[m];
    const ex::Point2D w = r.waypoints[r.wp];
    const double leg = ex::distance(ex::Point2D{r.pose.x, r.pose.y}, w);
    // Physics: the map may be wrong (a thin wall cleared by grazing beams at the coarse
    // grid); the robot cannot drive through a wall. It stops, the target counts as failed
    // (blacklisted, 4.3.1) and it plans again.
    if (leg > 1e-9 &&
        (world_.castRay(r.pose.x, r.pose.y, std::atan2(w.y - r.pose.y, w.x - r.pose.x), leg) <
             leg - 1e-6 ||
         !world_.isFreeDisc(w.x, w.y, 0.5 * kRobotRadius))) {
      r.planner->reportFailure(r.target);
      r.planner->reportFailure(r.target);
      r.has_target = false;
      r.state = State::PLAN;
      r.next_time = t + 1.0;
      return;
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
  }

  void collectProtocolStats() {
    const NetworkStats& ns = net_->stats();
    out_->messages_sent = ns.messages_sent;
    out_->messages_delivered = ns.messages_delivered;
    out_->messages_failed = ns.messages_failed;
    out_->events_lost = static_cast<int>(ns.messages_failed);
    out_->packets = ns.packets;
    out_->packets_lost = ns.packets_lost;
    out_->payload_bytes = ns.payload_bytes;
    out_->message_latency_mean_s = ns.latency_mean_s;
    out_->message_latency_max_s = ns.latency_max_s;
  }

  void collectResults() {
    collectProtocolStats();
    double exploration = 0.0;
    for (const auto& r : masters_) exploration = std::max(exploration, r.last_active);
    out_->exploration_time_s = exploration;
    const double cov = coverage();
    while (next_sample_ <= exploration) {
      out_->coverage_over_time.emplace_back(next_sample_, cov);
      next_sample_ += cfg_.coverage_sample_s;
    }
    out_->coverage_over_time.emplace_back(exploration, cov);
    out_->coverage = cov;
    size_t any = 0, multi = 0;
    for (int i = 0; i < truth_.cells; ++i) {
      if (!truth_.reachable_free[i]) continue;
      int c = 0;
      for (const auto& r : masters_) c += r.own->logOdds()[i] != 0.0f ? 1 : 0;
      any += c > 0;
      multi += c > 1;
    }
    out_->overlap_ratio = any ? static_cast<double>(multi) / static_cast<double>(any) : 0.0;
    for (const auto& lm_found : found_by_) out_->features_found += lm_found >= 0 ? 1 : 0;
    for (auto& r : masters_) {
      r.stats.finished_s = r.last_active;
      r.stats.idle_time_s =
          std::max(0.0, exploration - r.stats.navigation_time_s - r.stats.task_time_s);
      out_->robots.push_back(r.stats);
      std::vector<std::array<double, 4>> owned;
      for (const auto& a : r.planner->strategy().ownedAreas(r.name))
        owned.push_back({a.min_x, a.min_y, a.max_x, a.max_y});
      out_->owned_areas.push_back(owned);
    }
  }

  const sim::World& world_;
  const SimConfig& cfg_;
  SimResult* out_;
  const std::vector<sim::Landmark>& lms_;
  std::unique_ptr<ex::OccupancyGrid> layout_;
  GroundTruth truth_;
  std::vector<ex::Pose2D> starts_;
  std::vector<Master> masters_;
  bool coordinated_ = true;
  std::unique_ptr<SimNetwork> net_;
  std::string net_error_;
  long epoch_ = 0;
  double coordination_range_ = 0.0;
  int range_cells_ = 0;
  std::vector<int> found_by_;
  uint32_t next_task_ = 1;
  double next_sample_ = 0.0;
  bool ended_ = false;
};

}  // namespace

bool simulateSteps(const sim::World& world, const SimConfig& cfg, SimResult* out,
                   std::string* error) {
  StepsModel model(world, cfg, out);
  return model.run(error);
}

}  // namespace strategy_sim
}  // namespace coop_mapping
