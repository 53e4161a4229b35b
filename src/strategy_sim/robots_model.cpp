// The "robots" model of coop_sim (sim_models.h): the robots' own decision classes, time-stepped.
//
// Every master is an exploration::MasterExplorationLoop and every slave an
// allocation::SlaveTaskExecutor (which drives with navigation::NavigationSupervisor), wired as
// master_explorer (ros/exploration_master_explorer.cpp) and slave_agent (ros/slave_agent.cpp)
// wire them, with the parameters of the ROS run (robot_config.h). The world takes odete_sim's
// place (ros/sim_odete.cpp) with perception off: the unicycle of eq. A.5 at odom_rate with the
// command limited as DiffDrive::limit does, stopped at walls and other robots' discs (the
// driver's collision rule), a command older than cmd_timeout is a stop; the LMS200 at
// scan_rate (sim::Lms200, seeded noise as the driver's, the other robots' bodies visible);
// odometry = the true motion (wheel_sigma 0 without perception) and the map pose = the true
// pose in the map frame (master1's start, thesis 5.1), as map -> odom is the true static
// transform then. The control steps run at 10 Hz, the masters' position / edge-map / task
// timers at their periods.
//
// Communication is perfect with cfg.latency_s per message (no loss): acknowledgements, edge
// maps, positions and planned scan places between the masters, command packets (task list +
// grid) to the slaves, negotiation messages between the slaves, acknowledgements and scan
// results back. A RoSi scan takes the requested duration (0: rosi_capture's scan_time).
//
// Everything is deterministic: fixed steps, ordered message delivery (time, then sequence).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "coop_mapping/sim/diff_drive.h"
#include "coop_mapping/strategy_sim/robot_config.h"
#include "coop_mapping/strategy_sim/sim_models.h"

namespace coop_mapping {
namespace strategy_sim {

namespace ex = coop_mapping::exploration;
namespace al = coop_mapping::allocation;

namespace {

sim::Pose2 compose(const sim::Pose2& a, const sim::Pose2& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return sim::Pose2{a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.theta + b.theta};
}

/// World (floor plan) <-> map frame: the map frame is master1's start pose (thesis 5.1).
struct MapFrame {
  sim::Pose2 origin;
  ex::Pose2D toMap(const sim::Pose2& w) const {
    const double c = std::cos(origin.theta), s = std::sin(origin.theta);
    const double dx = w.x - origin.x, dy = w.y - origin.y;
    return ex::Pose2D{c * dx + s * dy, -s * dx + c * dy, sim::wrapAngle(w.theta - origin.theta)};
  }
  ex::Point2D toWorld(const ex::Point2D& m) const {
    const double c = std::cos(origin.theta), s = std::sin(origin.theta);
    return ex::Point2D{origin.x + c * m.x - s * m.y, origin.y + s * m.x + c * m.y};
  }
};

/// A simulated robot body: odete_sim's state.
struct Body {
  std::string name;
  const RobotBody* spec = nullptr;
  sim::Pose2 start, truth;
  double cmd_v = 0.0, cmd_w = 0.0, cmd_time = -1e18;
  bool moving = false;
  long start_step = 0;  ///< its nodes start at this driver step (SimConfig::start_delays_s)
  std::unique_ptr<sim::Lms200> laser;
  std::unique_ptr<sim::DiffDrive> drive;  ///< its limit() (odometry = truth, perception off)
  RobotResult stats;
  ex::Point2D last_path_point;
  double last_collision_trace = -1e18;  ///< COOP_SIM_TRACE: one collision line per 5 s
  std::vector<ex::Point2D> trace_path;  ///< COOP_SIM_TRACE: the latest path (world)
};

struct SimMaster {
  Body body;
  std::unique_ptr<ex::MasterExplorationLoop> loop;
  double done_since = -1.0;  ///< when it last entered DONE (-1: not done)
};

struct SimSlave {
  Body body;
  std::unique_ptr<al::SlaveTaskExecutor> exec;
  int master = 0;
  std::vector<ex::Point2D> obstacles;  ///< laser end points, robot frame (laserObstacles)
  bool scanning = false;
  uint32_t scan_task = 0;
  double scan_end = 0.0;
  uint32_t next_scan_id = 1;
};

class RobotsModel {
 public:
  RobotsModel(const sim::World& world, const SimConfig& cfg, SimResult* out)
      : world_(world), cfg_(cfg), out_(out) {}

  bool run(std::string* error) {
    if (!setup(error)) return false;
    timeLoop();
    collect();
    return true;
  }

 private:
  // ------------------------------------------------------------------------------ setup
  bool setup(std::string* error) {
    const std::string dir =
        cfg_.robot_config_dir.empty() ? defaultRobotConfigDir() : cfg_.robot_config_dir;
    if (!loadRobotsConfig(dir, &rc_, error)) return false;
    ex::GridParams gp;
    if (!makeLayout(world_, cfg_, &gp, error)) return false;
    std::vector<ex::Pose2D> starts;
    if (!worldStarts(world_, cfg_.masters, &starts, error)) return false;
    if (!makeGroundTruth(world_, gp, starts[0], rc_.master.planner.traversability.robot_radius,
                         &truth_, error))
      return false;
    applyOppositeStart(world_, cfg_, truth_, &starts);
    frame_.origin = sim::Pose2{starts[0].x, starts[0].y, starts[0].theta};
    layout_ = std::make_unique<ex::OccupancyGrid>(gp);
    out_->grid_width = truth_.width;
    out_->grid_height = truth_.height;
    out_->origin_x = gp.origin_x;
    out_->origin_y = gp.origin_y;
    out_->first_seen.assign(truth_.cells, 0);
    for (int i = 0; i < truth_.cells; ++i)
      if (!truth_.free[i]) out_->first_seen[i] = 255;
    dt_ = 1.0 / rc_.odom_rate;
    if (!setupMasters(starts, error)) return false;
    return setupSlaves(starts, error);
  }

  void initBody(Body* b, const std::string& name, const RobotBody* spec, const ex::Pose2D& start,
                const std::string& role) {
    b->name = name;
    b->spec = spec;
    b->start = b->truth = sim::Pose2{start.x, start.y, start.theta};
    const uint32_t base_seed =
        static_cast<uint32_t>(rc_.seed + static_cast<int>(cfg_.seed) - 1) * 7919u +
        static_cast<uint32_t>(sim::World::robotIndex(name));
    b->laser = std::make_unique<sim::Lms200>(rc_.laser, base_seed + 101u);
    sim::DiffDriveConfig dc;
    dc.wheel_distance = spec->wheel_distance;
    dc.max_speed = std::min(rc_.max_speed, 1.2);
    dc.max_angular = rc_.max_angular;
    dc.wheel_sigma = 0.0;
    b->drive = std::make_unique<sim::DiffDrive>(dc, base_seed);
    b->stats.name = name;
    b->stats.role = role;
    b->stats.path.emplace_back(start.x, start.y);
    b->last_path_point = ex::Point2D{start.x, start.y};
  }

  /// The start delay of robot `index` (masters first) in driver steps.
  long startStep(size_t index) const {
    const auto& d = cfg_.start_delays_s;
    return index < d.size() ? std::lround(d[index] / dt_) : 0;
  }

  bool setupMasters(const std::vector<ex::Pose2D>& starts, std::string* error) {
    const int n = cfg_.masters;
    const int teams = cfg_.slaves >= n ? n : 1;
    masters_.resize(n);
    for (int m = 0; m < n; ++m) {
      const std::string name = "master" + std::to_string(m + 1);
      ex::MasterLoopParams lp = rc_.master;
      lp.robot = name;
      for (int k = 0; k < n; ++k)
        if (k != m) lp.peers.push_back("master" + std::to_string(k + 1));
      for (int s = 0; s < cfg_.slaves; ++s)
        if (s % teams == m) lp.slaves.push_back("slave" + std::to_string(s + 1));
      lp.centralized =
          cfg_.slave_strategy == "centralized" || cfg_.slave_strategy == "centralized_v1";
      // the launch files' settings (two_masters.launch, robot_master.launch defaults)
      lp.scan_planning.enabled = cfg_.view_planning;
      if (!applyStrategy(&lp.strategy, error)) return false;
      SimMaster& sm = masters_[m];
      initBody(&sm.body, name, &rc_.master_body, starts[m], "master");
      sm.body.stats.speed = lp.follower.max_linear;
      sm.body.start_step = startStep(m);
      ex::LogSink sink = nullptr;
      if (trace_)
        sink = [this, name](const ex::LogLine& l) {
          std::fprintf(stderr, "t=%.2f %s: %s\n", now_, name.c_str(), l.text.c_str());
        };
      sm.loop = std::make_unique<ex::MasterExplorationLoop>(lp, sink);
    }
    return true;
  }

  bool applyStrategy(ex::StrategyParams* sp, std::string* error) const {
    const std::string& s = cfg_.master_strategy;
    if (s == "frontier" || s == "subareas" || s == "dynamic" || s == "single") {
      sp->name = s == "single" ? "frontier" : s;
    } else if (s == "nearest") {
      sp->name = "frontier";
      sp->prospect.method = ex::SelectionMethod::NEAREST_FRONTIER;
      sp->prospect.use_coordination = false;
    } else if (s == "utility") {
      sp->name = "frontier";
      sp->prospect.method = ex::SelectionMethod::BURGARD;
    }
    std::string e;
    if (!ex::makeStrategy(*sp, &e)) {
      if (error) *error = "robots model: " + e;
      return false;
    }
    return true;
  }

  bool setupSlaves(const std::vector<ex::Pose2D>& starts, std::string* error) {
    const int n = cfg_.masters;
    const int teams = cfg_.slaves >= n ? n : 1;
    slaves_.resize(cfg_.slaves);
    for (int s = 0; s < cfg_.slaves; ++s) {
      SimSlave& sl = slaves_[s];
      const std::string name = "slave" + std::to_string(s + 1);
      sl.master = s % teams;
      auto p = world_.startPose(name);
      ex::Pose2D pose = starts[0];
      if (p && world_.isFree(p->x, p->y)) pose = ex::Pose2D{p->x, p->y, p->theta};
      initBody(&sl.body, name, &rc_.slave_body, pose, "slave");
      al::ExecutorParams ep = rc_.slave;
      ep.self = name;
      ep.master = masters_[sl.master].body.name;
      ep.team = masters_[sl.master].loop->params().slaves;
      if (cfg_.slave_strategy == "distributed_v1") {
        ep.variant_name = "distributed_v1";
        ep.negotiation.strategy = al::Strategy::DISTRIBUTED_V1;
      }
      ep.negotiation.idle_handover = ep.negotiation.idle_handover && cfg_.handover != "none";
      sl.body.stats.speed = ep.nav.follower.max_linear;
      sl.body.start_step = startStep(n + s);
      if (const auto bad = al::checkParams(ep)) {
        if (error) *error = "robots model: " + *bad;
        return false;
      }
      sl.exec = std::make_unique<al::SlaveTaskExecutor>(ep);
    }
    return true;
  }

  // ------------------------------------------------------------------------- messages
  void post(double delay, std::function<void()> f) {
    queue_.emplace(std::make_pair(now_ + delay, seq_++), std::move(f));
  }

  void deliverDue() {
    while (!queue_.empty() && queue_.begin()->first.first <= now_ + 1e-9) {
      auto f = std::move(queue_.begin()->second);
      queue_.erase(queue_.begin());
      f();
    }
  }

  int masterIndex(const std::string& name) const {
    for (size_t i = 0; i < masters_.size(); ++i)
      if (masters_[i].body.name == name) return static_cast<int>(i);
    return -1;
  }
  int slaveIndex(const std::string& name) const {
    for (size_t i = 0; i < slaves_.size(); ++i)
      if (slaves_[i].body.name == name) return static_cast<int>(i);
    return -1;
  }

  // master_explorer's flush(): the outbox to the driver, the peers and the slaves
  void flushMaster(int m) {
    SimMaster& sm = masters_[m];
    ex::MasterOutbox o = sm.loop->takeOutbox();
    const std::string& me = sm.body.name;
    const double lat = cfg_.latency_s;
    if (trace_ && o.path) {
      sm.body.trace_path.clear();
      for (const auto& q : *o.path) sm.body.trace_path.push_back(frame_.toWorld(q));
    }
    if (o.path && !sm.body.stats.has_first_target) {
      const ex::Point2D t = frame_.toWorld(sm.loop->target());
      sm.body.stats.has_first_target = true;
      sm.body.stats.first_target = {t.x, t.y};
      sm.body.stats.first_target_s = now_;
      for (const auto& reg : sm.loop->lastPlan().regions)
        sm.body.stats.first_candidates_map.emplace_back(reg.target_world.x, reg.target_world.y);
    }
    for (const auto& c : o.state_changes) {
      if (c.to == ex::MasterState::DONE) sm.done_since = now_;
      if (c.from == ex::MasterState::DONE) sm.done_since = -1.0;
    }
    if (o.cmd) setCommand(&sm.body, o.cmd->linear, o.cmd->angular);
    for (const auto& a : o.acks)
      for (const auto& peer : a.second)
        if (const int k = masterIndex(peer); k >= 0)
          post(lat, [this, k, me, ack = a.first] {
            masters_[k].loop->onPeerAcknowledgement(me, ack, now_);
            flushMaster(k);
          });
    for (const auto& e : o.edge_maps)
      for (const auto& peer : e.second)
        if (const int k = masterIndex(peer); k >= 0)
          post(lat, [this, k, me, edges = e.first] { masters_[k].loop->onPeerEdgeMap(me, edges); });
    if (o.actual_position)
      for (const auto& peer : o.actual_position->second)
        if (const int k = masterIndex(peer); k >= 0)
          post(lat, [this, k, me, pose = o.actual_position->first] {
            masters_[k].loop->onPeerPose(me, pose, now_);
            flushMaster(k);
          });
    if (o.scan_places)
      for (const auto& peer : o.scan_places_to)
        if (const int k = masterIndex(peer); k >= 0)
          post(lat, [this, k, me, tasks = o.scan_places->second] {
            masters_[k].loop->onPeerScanPlaces(me, tasks);
            flushMaster(k);
          });
    if (o.task_list) sendTaskLists(m, *o.task_list);
  }

  // Command packet (Fig. 5.3): the task list, then the grid (as master_explorer sends them).
  void sendTaskLists(int m, const ex::TaskListOut& list) {
    SimMaster& sm = masters_[m];
    // the master's whole list: view planning may drop a planned place nobody scanned yet
    for (auto it = tasks_.begin(); it != tasks_.end();)
      it = it->first.first == sm.body.name && !scanned_.count(it->first) ? tasks_.erase(it)
                                                                         : std::next(it);
    for (const auto& t : list.tasks) tasks_[{t.master, t.id}] = t;
    ex::OccupancyGrid grid = sm.loop->grid();
    grid.fromInt8(grid.toInt8());  // what nav_msgs/OccupancyGrid carries (percent per cell)
    auto shared = std::make_shared<const ex::OccupancyGrid>(std::move(grid));
    for (const auto& c : list.commands) {
      const int s = slaveIndex(c.slave);
      if (s < 0) continue;
      std::vector<al::ExecTask> tasks;
      for (const auto& t : c.tasks) tasks.push_back(toExecTask(t));
      post(cfg_.latency_s, [this, s, from = sm.body.name, tasks, shared] {
        slaves_[s].exec->command(from, tasks, now_);
        slaves_[s].exec->setGrid(*shared);
        drainSlave(s);
      });
    }
  }

  static al::ExecTask toExecTask(const ex::ScanTask& t) {
    al::ExecTask e;
    e.id = t.id;
    e.place = {t.place.x, t.place.y};
    e.heading = t.place.theta;
    e.group = t.group;
    e.detection_time = t.detection_time;
    e.assigned_slave = t.assigned_slave;
    e.master = t.master;
    e.state = t.state == ex::ScanTask::DONE     ? al::ExecTask::State::DONE
              : t.state == ex::ScanTask::FAILED ? al::ExecTask::State::FAILED
                                                : al::ExecTask::State::OPEN;
    return e;
  }

  // slave_agent's drain(): commands, negotiation, acknowledgements, scan requests
  void drainSlave(int s) {
    SimSlave& sl = slaves_[s];
    const std::string me = sl.body.name;
    for (al::ExecOutbox o = sl.exec->takeOutbox(); !o.empty(); o = sl.exec->takeOutbox()) {
      if (trace_)
        for (const auto& l : o.logs)
          std::fprintf(stderr, "t=%.2f %s: %s\n", now_, me.c_str(), l.text.c_str());
      for (const auto& c : o.cmds) setCommand(&sl.body, c.linear, c.angular);
      for (const auto& msg : o.messages)
        if (const int k = slaveIndex(msg.to); k >= 0)
          post(cfg_.latency_s, [this, k, msg] {
            slaves_[k].exec->negotiation(msg, now_);
            drainSlave(k);
          });
      for (const auto& ack : o.acks) {
        if (ack.done) continue;  // the master acts on FAILED reports (onSlaveReport)
        if (const int k = masterIndex(ack.to); k >= 0) {
          ex::ScanTask t;
          t.id = ack.task;
          t.state = ex::ScanTask::FAILED;
          t.master = ack.to;
          failed_.insert({ack.to, ack.task});
          post(cfg_.latency_s, [this, k, me, t] {
            masters_[k].loop->onSlaveReport(me, {t});
            flushMaster(k);
          });
        }
      }
      for (const auto& r : o.scans) {  // RoSi accepts at once and scans for the duration
        sl.exec->scanRequestResult(now_, true, sl.next_scan_id++, "");
        sl.scanning = true;
        sl.scan_task = r.task;
        sl.scan_end = now_ + (r.duration > 0.0 ? r.duration : rc_.rosi_scan_time);
      }
    }
  }

  void finishScans() {
    for (size_t s = 0; s < slaves_.size(); ++s) {
      SimSlave& sl = slaves_[s];
      if (!sl.scanning || now_ + 1e-9 < sl.scan_end) continue;
      sl.scanning = false;
      if (!sl.exec->scanResult(sl.scan_task, now_)) {
        drainSlave(static_cast<int>(s));
        continue;
      }
      const std::string to = sl.exec->masterNow();
      const std::string owner = sl.exec->taskMaster(sl.scan_task);
      sl.exec->scanSent(now_);
      ++sl.body.stats.tasks_done;
      ++sl.body.stats.steps;
      out_->scans.push_back({sl.body.truth.x, sl.body.truth.y, sl.body.truth.theta,
                             static_cast<int>(masters_.size() + s), now_});
      scanned_[{owner, sl.scan_task}] = static_cast<int>(s);
      if (const int k = masterIndex(to); k >= 0)
        post(cfg_.latency_s, [this, k, owner, task = sl.scan_task] {
          masters_[k].loop->onScanResult(owner, task);
          flushMaster(k);
        });
      drainSlave(static_cast<int>(s));
    }
  }

  // --------------------------------------------------------------------------- driver
  void setCommand(Body* b, double v, double w) {
    b->cmd_v = v;
    b->cmd_w = w;
    b->cmd_time = now_;
  }

  /// The others' collision discs (centre, radius) as odete_sim sees them.
  double overlap(const Body& self, const sim::Pose2& p) const {
    const Eigen::Vector2d c = self.spec->shape.collisionCentre(p);
    const double r = self.spec->shape.collision_radius;
    double o = r - world_.clearance(c.x(), c.y());
    forOthers(self, [&](const Body& b) {
      const Eigen::Vector2d d = b.spec->shape.collisionCentre(b.truth);
      o = std::max(o, b.spec->shape.collision_radius + r - (d - c).norm());
    });
    return o;
  }

  bool collides(const Body& self, const sim::Pose2& p) const {
    const Eigen::Vector2d c = self.spec->shape.collisionCentre(p);
    const double r = self.spec->shape.collision_radius;
    if (!world_.isFreeDisc(c.x(), c.y(), r)) return true;
    bool hit = false;
    forOthers(self, [&](const Body& b) {
      const Eigen::Vector2d d = b.spec->shape.collisionCentre(b.truth);
      hit = hit || (d - c).norm() < b.spec->shape.collision_radius + r;
    });
    return hit;
  }

  template <class F>
  void forOthers(const Body& self, F f) const {
    for (const auto& m : masters_)
      if (&m.body != &self) f(m.body);
    for (const auto& s : slaves_)
      if (&s.body != &self) f(s.body);
  }

  // odete_sim onStep(): eq. A.5 with the limited command, stopped by a collision unless the
  // command leads out of it
  void driveStep(Body* b) {
    double v = b->cmd_v, w = b->cmd_w;
    if (now_ - b->cmd_time > rc_.cmd_timeout) v = w = 0.0;
    b->drive->limit(&v, &w);
    b->moving = v != 0.0 || w != 0.0;
    if (!b->moving) return;
    const sim::Pose2 next = sim::integrateA5(b->truth, v, w, dt_);
    if (collides(*b, next)) {
      const Eigen::Vector2d c_now = b->spec->shape.collisionCentre(b->truth),
                            c_next = b->spec->shape.collisionCentre(next);
      const double r = b->spec->shape.collision_radius;
      const bool now_free = !collides(*b, b->truth);
      const bool into_wall = world_.isFreeDisc(c_now.x(), c_now.y(), r) &&
                             !world_.isFreeDisc(c_next.x(), c_next.y(), r);
      if (now_free || into_wall || overlap(*b, next) >= overlap(*b, b->truth)) {
        b->moving = false;
        if (trace_ && now_ - b->last_collision_trace >= 5.0) traceCollision(b, next, v, w);
        return;
      }
    }
    const double step = std::hypot(next.x - b->truth.x, next.y - b->truth.y);
    b->truth = next;
    b->stats.path_length_m += step;
    const ex::Point2D here{next.x, next.y};
    if (ex::distance(here, b->last_path_point) >= 0.25) {
      b->stats.path.emplace_back(here.x, here.y);
      b->last_path_point = here;
    }
  }

  /// COOP_SIM_TRACE: what stopped a body (the wall or the robots its next pose overlaps).
  void traceCollision(Body* b, const sim::Pose2& next, double v, double w) {
    b->last_collision_trace = now_;
    const Eigen::Vector2d c = b->spec->shape.collisionCentre(next);
    const double r = b->spec->shape.collision_radius;
    std::string what = world_.isFreeDisc(c.x(), c.y(), r) ? "" : " wall";
    forOthers(*b, [&](const Body& o) {
      if ((o.spec->shape.collisionCentre(o.truth) - c).norm() < o.spec->shape.collision_radius + r)
        what += " " + o.name + ex::formatString("(%.2f, %.2f)", o.truth.x, o.truth.y);
    });
    std::string near;
    for (const auto& q : b->trace_path)
      if (std::hypot(q.x - b->truth.x, q.y - b->truth.y) < 1.0)
        near += ex::formatString(" (%.2f, %.2f)", q.x, q.y);
    std::fprintf(stderr,
                 "t=%.2f %s: collision at (%.2f, %.2f, %.2f) cmd %.2f m/s %.2f rad/s:%s; path "
                 "near:%s\n",
                 now_, b->name.c_str(), b->truth.x, b->truth.y, b->truth.theta, v, w, what.c_str(),
                 near.c_str());
  }

  ex::Pose2D mapPose(const Body& b) const { return frame_.toMap(b.truth); }

  ex::Pose2D odomPose(const Body& b) const {
    // odom frame = the start pose (odometry = the true motion without perception)
    MapFrame odom{b.start};
    return odom.toMap(b.truth);
  }

  // odete_sim onScan() + master_explorer processScan() / slave_agent onLaser()
  /// A robot's periodic work of `every` driver steps, phased from its start (its own timers).
  static bool due(const Body& b, long k, long every) {
    return k >= b.start_step && (k - b.start_step) % every == 0;
  }

  void scanStep(long k) {
    std::vector<sim::Primitive> others;
    std::vector<float> ranges, intensities;
    auto scanOf = [&](Body& b) {
      others.clear();
      forOthers(b, [&](const Body& o) {
        o.spec->shape.appendPlaced(o.truth, sim::World::robotIndex(o.name), &others);
      });
      const sim::Pose2 sensor = compose(b.truth, b.spec->laser_mount);
      b.laser->scan(world_, sensor, b.spec->laser_z, &others, &ranges, &intensities);
      return sensor;
    };
    const auto& lc = rc_.laser;
    for (auto& sm : masters_) {
      if (!due(sm.body, k, scan_every_)) continue;  // its driver's 10 Hz, from its start
      const sim::Pose2 sensor = scanOf(sm.body);
      ex::LaserScan2D scan;
      scan.angle_min = -0.5 * lc.fov;
      scan.angle_increment = lc.angular_resolution;
      scan.range_min = lc.min_range;
      const double use = std::min(sm.loop->params().max_insert_range, lc.max_range);
      scan.range_max = use;
      scan.ranges.resize(ranges.size());
      for (size_t i = 0; i < ranges.size(); ++i)  // fromLaserScan(): beyond `use` is free
        scan.ranges[i] = std::isfinite(ranges[i]) && ranges[i] < use
                             ? ranges[i]
                             : std::numeric_limits<float>::infinity();
      sm.loop->onScan(frame_.toMap(sensor), scan, mapPose(sm.body), now_);
    }
    for (auto& sl : slaves_) {
      if (!due(sl.body, k, scan_every_)) continue;
      scanOf(sl.body);
      sl.obstacles.clear();
      for (size_t i = 0; i < ranges.size(); ++i) {  // laserObstacles()
        const float r = ranges[i];
        if (!std::isfinite(r) || r < lc.min_range || r >= lc.max_range) continue;
        const double a = -0.5 * lc.fov + static_cast<double>(i) * lc.angular_resolution;
        sl.obstacles.push_back({sl.body.spec->laser_mount.x + r * std::cos(a), r * std::sin(a)});
      }
    }
  }

  // ------------------------------------------------------------------------- time loop
  /// A ROS timer of `period`: first after one period (step k of the driver clock).
  bool every(long k, double period) const {
    const long n = std::max(1L, std::lround(period / dt_));
    return k > 0 && k % n == 0;
  }

  void controlStep(long k) {
    for (size_t m = 0; m < masters_.size(); ++m) {
      SimMaster& sm = masters_[m];
      if (!due(sm.body, k, control_every_)) continue;  // its timers start with its node
      const long km = k - sm.body.start_step;
      sm.loop->tick(now_, mapPose(sm.body));
      flushMaster(static_cast<int>(m));
      if (every(km, rc_.position_period)) sm.loop->onPositionTimer(now_);
      if (every(km, rc_.edge_map_period)) sm.loop->onEdgeMapTimer(now_);
      if (every(km, rc_.task_period)) sm.loop->onTaskTimer(now_);
      flushMaster(static_cast<int>(m));
    }
    for (size_t s = 0; s < slaves_.size(); ++s) {
      SimSlave& sl = slaves_[s];
      if (!due(sl.body, k, control_every_)) continue;
      const long ks = k - sl.body.start_step;
      if (every(ks, rc_.slave.position_period)) slavePosition(static_cast<int>(s));
      sl.exec->tick(now_, mapPose(sl.body), sl.obstacles);
      drainSlave(static_cast<int>(s));
    }
  }

  // slave_agent onPositionTimer(): its actual position to the team's peers and its master
  void slavePosition(int s) {
    SimSlave& sl = slaves_[s];
    const ex::Pose2D p = mapPose(sl.body);
    sl.exec->setPosition(p);
    for (const auto& r : sl.exec->positionRecipients()) {
      if (const int k = slaveIndex(r); k >= 0)
        post(cfg_.latency_s, [this, k, name = sl.body.name, p] {
          slaves_[k].exec->robotPosition(name, {p.x, p.y}, now_);
          drainSlave(k);
        });
      if (const int k = masterIndex(r); k >= 0)
        post(cfg_.latency_s, [this, k, name = sl.body.name, p] {
          masters_[k].loop->onSlavePosition(name, ex::Point2D{p.x, p.y});
        });
    }
  }

  void accountTime() {
    for (auto& sm : masters_) {
      const ex::MasterState st = sm.loop->state();
      if (st == ex::MasterState::NAVIGATING) sm.body.stats.navigation_time_s += dt_;
      if (st == ex::MasterState::SWEEPING) sm.body.stats.task_time_s += dt_;
    }
    for (auto& sl : slaves_) {
      if (sl.scanning)
        sl.body.stats.task_time_s += dt_;
      else if (sl.body.moving)
        sl.body.stats.navigation_time_s += dt_;
    }
  }

  bool finished() const {
    for (const auto& sm : masters_)
      if (sm.done_since < 0.0) return false;
    if (slaves_.empty()) return true;
    for (const auto& kv : tasks_)
      if (!scanned_.count(kv.first) && !failed_.count(kv.first) &&
          kv.second.state != ex::ScanTask::FAILED)
        return false;
    for (const auto& sm : masters_)  // every task a master recorded went out
      if (!sm.loop->tasks().empty() && !tasks_.count({sm.body.name, sm.loop->tasks().back().id}))
        return false;
    return true;
  }

  void timeLoop() {
    control_every_ = std::max(1L, std::lround(0.1 / dt_));
    scan_every_ = std::max(1L, std::lround(1.0 / rc_.scan_rate / dt_));
    for (long k = 0;; ++k) {
      now_ = static_cast<double>(k) * dt_;
      if (now_ > cfg_.max_time_s) break;
      for (auto& sm : masters_) {
        driveStep(&sm.body);
        if (k >= sm.body.start_step) sm.loop->onOdometry(odomPose(sm.body), now_, now_);
      }
      for (auto& sl : slaves_) driveStep(&sl.body);
      scanStep(k);
      deliverDue();
      finishScans();
      controlStep(k);
      accountTime();
      if (now_ + 1e-9 >= next_sample_) {
        out_->coverage_over_time.emplace_back(next_sample_, coverage(true));
        next_sample_ += cfg_.coverage_sample_s;
      }
      if (finished()) break;
    }
  }

  // --------------------------------------------------------------------------- results
  /// Reachable free cells of the truth some master's grid holds (own scans + edge maps);
  /// `mark`: cells seen for the first time go to out_->first_seen (at the sampling rate).
  double coverage(bool mark) {
    size_t seen = 0;
    const ex::OccupancyGrid& L = *layout_;
    for (int i = 0; i < truth_.cells; ++i) {
      if (!truth_.reachable_free[i] && !(mark && truth_.free[i])) continue;
      const ex::Point2D w = L.cellToWorld(L.cellOf(i));
      const ex::Pose2D p = frame_.toMap(sim::Pose2{w.x, w.y, 0.0});
      for (size_t m = 0; m < masters_.size(); ++m) {
        const ex::OccupancyGrid& g = masters_[m].loop->grid();
        const ex::Cell c = g.worldToCell(ex::Point2D{p.x, p.y});
        if (!g.inBounds(c) || g.logOdds(c.x, c.y) == 0.0f) continue;
        if (truth_.reachable_free[i]) ++seen;
        if (mark && out_->first_seen[i] == 0) out_->first_seen[i] = static_cast<uint8_t>(m + 1);
        break;
      }
    }
    return static_cast<double>(seen) / static_cast<double>(truth_.reachable_count);
  }

  void collectTasks() {
    for (const auto& kv : tasks_) {
      const ex::ScanTask& t = kv.second;
      const ex::Point2D w = frame_.toWorld(ex::Point2D{t.place.x, t.place.y});
      const int m = masterIndex(t.master);
      const auto s = scanned_.find(kv.first);
      out_->tasks.push_back(
          SimTask{t.id, w.x, w.y, std::max(0, m), t.group, t.detection_time,
                  s == scanned_.end() ? -1 : static_cast<int>(masters_.size()) + s->second});
    }
  }

  void collect() {
    double exploration = 0.0;
    for (const auto& sm : masters_)
      exploration = std::max(exploration, sm.done_since >= 0.0 ? sm.done_since : now_);
    out_->exploration_time_s = exploration;
    out_->total_time_s = now_;
    out_->slave_time_s = slaves_.empty() ? 0.0 : std::max(0.0, now_ - exploration);
    out_->coverage = coverage(true);
    out_->coverage_over_time.emplace_back(now_, out_->coverage);
    for (auto& sm : masters_) {
      RobotResult& r = sm.body.stats;
      r.steps = sm.loop->step();
      r.tasks_done = static_cast<int>(sm.loop->tasks().size());  // scan places recorded
      r.finished_s = sm.done_since >= 0.0 ? sm.done_since : now_;
      r.idle_time_s = std::max(0.0, exploration - r.navigation_time_s - r.task_time_s);
      r.path.emplace_back(sm.body.truth.x, sm.body.truth.y);
      out_->robots.push_back(r);
      std::vector<std::array<double, 4>> owned;
      for (const auto& a : sm.loop->planner().strategy().ownedAreas(sm.body.name)) {
        const ex::Point2D lo = frame_.toWorld({a.min_x, a.min_y}),
                          hi = frame_.toWorld({a.max_x, a.max_y});
        owned.push_back({std::min(lo.x, hi.x), std::min(lo.y, hi.y), std::max(lo.x, hi.x),
                         std::max(lo.y, hi.y)});
      }
      out_->owned_areas.push_back(owned);
    }
    for (auto& sl : slaves_) {
      RobotResult& r = sl.body.stats;
      r.finished_s = now_;
      r.idle_time_s = std::max(0.0, now_ - r.navigation_time_s - r.task_time_s);
      r.path.emplace_back(sl.body.truth.x, sl.body.truth.y);
      out_->robots.push_back(r);
    }
    collectTasks();
  }

  const sim::World& world_;
  const SimConfig& cfg_;
  SimResult* out_;
  RobotsConfig rc_;
  GroundTruth truth_;
  std::unique_ptr<ex::OccupancyGrid> layout_;
  MapFrame frame_;
  double dt_ = 0.02, now_ = 0.0, next_sample_ = 0.0;
  long control_every_ = 5, scan_every_ = 5;
  const bool trace_ = std::getenv("COOP_SIM_TRACE") != nullptr;
  std::vector<SimMaster> masters_;
  std::vector<SimSlave> slaves_;
  std::map<std::pair<double, uint64_t>, std::function<void()>> queue_;
  uint64_t seq_ = 0;
  using TaskKey = std::pair<std::string, uint32_t>;  ///< owner master, task id
  std::map<TaskKey, ex::ScanTask> tasks_;  ///< the masters' lists as sent + every task scanned
  std::map<TaskKey, int> scanned_;         ///< task -> slave index that scanned it
  std::set<TaskKey> failed_;
};

}  // namespace

bool simulateRobots(const sim::World& world, const SimConfig& cfg, SimResult* out,
                    std::string* error) {
  RobotsModel model(world, cfg, out);
  return model.run(error);
}

}  // namespace strategy_sim
}  // namespace coop_mapping
