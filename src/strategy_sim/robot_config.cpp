// The ROS run's parameters for the robots model: see robot_config.h.
#include "coop_mapping/strategy_sim/robot_config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <utility>
#include <vector>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace strategy_sim {

namespace ex = coop_mapping::exploration;

namespace {

/// One YAML file of the node's private parameters; a value of the wrong type is an error.
class ParamFile {
 public:
  bool open(const std::string& path, std::string* error) {
    path_ = path;
    try {
      root_ = YAML::LoadFile(path);
    } catch (const std::exception& e) {
      if (error) *error = path + ": " + e.what();
      return false;
    }
    if (!root_.IsMap()) {
      if (error) *error = path + ": expected a YAML map of parameters";
      return false;
    }
    return true;
  }
  template <class T>
  void get(const char* key, T* value) {
    const YAML::Node n = root_[key];
    if (!n || n.IsNull()) return;  // the node's default
    try {
      *value = n.as<T>();
    } catch (const std::exception&) {
      if (error_.empty()) error_ = path_ + ": bad value of '" + key + "'";
    }
  }
  bool ok(std::string* error) const {
    if (!error_.empty() && error) *error = error_;
    return error_.empty();
  }

 private:
  std::string path_, error_;
  YAML::Node root_;
};

// master_explorer_params.cpp readGrid / readPlanner / readLoop / readScanPlanning.
void readMasterGridAndPlanner(ParamFile& f, ex::MasterLoopParams* lp) {
  auto& gp = lp->grid;
  double size_x = 40.0, size_y = 40.0;
  f.get("resolution", &gp.resolution);
  f.get("size_x", &size_x);
  f.get("size_y", &size_y);
  f.get("grow", &lp->grid_grow);
  f.get("growth_chunk", &lp->growth_chunk);
  f.get("max_size", &lp->max_size);
  f.get("prior", &gp.prior);
  f.get("max_insert_range", &lp->max_insert_range);
  gp.width = static_cast<int>(std::ceil(size_x / gp.resolution));
  gp.height = static_cast<int>(std::ceil(size_y / gp.resolution));
  gp.origin_x = -size_x / 2.0;
  gp.origin_y = -size_y / 2.0;
  f.get("origin_x", &gp.origin_x);
  f.get("origin_y", &gp.origin_y);
  auto& tp = lp->planner.traversability;
  f.get("robot_radius", &tp.robot_radius);
  f.get("comfort_clearance", &tp.comfort_clearance);
  f.get("clearance_cost", &tp.clearance_cost);
  f.get("robot_width", &lp->planner.frontier.robot_width);
  f.get("blacklist_radius", &lp->planner.blacklist_radius);
  f.get("path_centre_shift", &lp->planner.centre_shift);
  f.get("max_failures", &lp->planner.max_failures);
  auto& pp = lp->strategy.prospect;
  f.get("a", &pp.a);
  f.get("b", &pp.b);
  f.get("l_min", &pp.l_min);
  f.get("normalize_distance", &pp.normalize_distance);
  f.get("use_localizability", &pp.use_localizability);
  f.get("use_coordination", &pp.use_coordination);
  f.get("visibility_range", &pp.localizability.visibility_range);
  f.get("no_feature_cost", &pp.localizability.no_feature_cost);
  f.get("burgard_beta", &pp.burgard_beta);
  f.get("coordination_range", &lp->coordination_range);
  f.get("strategy", &lp->strategy.name);
  f.get("subareas", &lp->strategy.subareas);
  f.get("t_task", &lp->strategy.t_task);
}

void readMasterLoop(ParamFile& f, RobotsConfig* cfg) {
  ex::MasterLoopParams* lp = &cfg->master;
  auto& nav = lp->nav;
  f.get("sweep_speed", &lp->sweep_speed);
  f.get("sweep_angle", &lp->sweep_angle);
  f.get("stereo_captures", &lp->stereo_captures);
  f.get("navigation_timeout_factor", &nav.timeout_factor);
  f.get("blocked_timeout", &nav.blocked_timeout);
  f.get("stuck_timeout", &nav.stuck_timeout);
  f.get("park_radius", &nav.park_radius);
  f.get("park_keep_away", &nav.park_keep_away);
  f.get("no_go_radius", &nav.no_go_radius);
  f.get("max_blocked_replans", &nav.max_blocked_replans);
  nav.max_blocked_replans = std::max(1, nav.max_blocked_replans);
  f.get("wait_period", &lp->wait_period);
  f.get("position_period", &cfg->position_period);
  f.get("edge_map_period", &cfg->edge_map_period);
  cfg->position_period = std::max(0.1, cfg->position_period);
  cfg->edge_map_period = std::max(0.2, cfg->edge_map_period);
  f.get("ack_refresh", &lp->ack_refresh);
  lp->ack_refresh = std::max(1.0, lp->ack_refresh);
  f.get("reservation_timeout", &lp->reservation_timeout);
  f.get("task_spacing", &lp->task_spacing);
  f.get("control_gap", &nav.control_gap);
  f.get("driver_max_step", &nav.driver_max_step);
  f.get("trail_clear_radius", &lp->trail_clear_radius);
  f.get("plan_robot_free_radius", &lp->plan_robot_free_radius);
  f.get("obstacle_memory", &lp->obstacle_memory);
  f.get("blacklist_retries", &lp->blacklist_retries);
  lp->blacklist_retries = std::max(0, lp->blacklist_retries);
  f.get("early_arrival_radius", &nav.early_arrival_radius);
  ex::readFollowerParams([&f](const char* k, double* v) { f.get(k, v); }, &lp->follower);
  auto& sp = lp->scan_planning;
  auto& v = sp.view;
  f.get("view_planning", &sp.enabled);
  f.get("view_period", &sp.period);
  f.get("view_robot_body_radius", &sp.robot_body_radius);
  f.get("view_min_step", &sp.min_step);
  f.get("view_max_scans", &sp.max_total);
  f.get("view_min_new_cells_exploring", &sp.min_new_cells_exploring);
  f.get("view_range", &v.range);
  f.get("view_min_range", &v.min_range);
  f.get("view_half_cone", &v.half_cone);
  f.get("view_sensor_height", &v.sensor_height);
  f.get("view_wall_z_min", &v.wall_z_min);
  f.get("view_wall_z_max", &v.wall_z_max);
  f.get("view_min_height_fraction", &v.min_height_fraction);
  f.get("view_max_incidence", &v.max_incidence);
  f.get("view_candidate_spacing", &v.candidate_spacing);
  f.get("view_headings", &v.headings);
  f.get("view_min_clearance", &v.min_clearance);
  f.get("view_reach_clearance", &v.reach_clearance);
  f.get("view_unsettled_fraction", &v.unsettled_fraction);
  f.get("view_min_new_cells", &v.min_new_cells);
  f.get("view_min_new_fraction", &v.min_new_fraction);
  f.get("view_landmark_bonus", &v.landmark_bonus);
}

bool readMaster(const std::string& path, RobotsConfig* cfg, std::string* error) {
  ex::MasterLoopParams& lp = cfg->master;
  lp = ex::MasterLoopParams{};
  // the node's defaults where they differ from the library's (master_explorer_params.cpp)
  lp.grid.resolution = 0.20;
  lp.planner.traversability.robot_radius = 0.40;
  lp.planner.traversability.comfort_clearance = 0.8;
  lp.planner.traversability.clearance_cost = 3.0;
  lp.planner.frontier.robot_width = 0.80;
  lp.strategy.name = "frontier";
  lp.strategy.subareas = 4;
  lp.follower.max_linear = 0.3;
  lp.follower.lookahead = 0.6;
  lp.follower.goal_tolerance = 0.3;
  lp.follower.obstacle_stop = 0.55;
  lp.follower.front_half_width = 0.40;
  lp.scan_planning.enabled = true;
  lp.scan_planning.max_total = 60;
  ParamFile f;
  if (!f.open(path, error)) return false;
  readMasterGridAndPlanner(f, &lp);
  readMasterLoop(f, cfg);
  if (!f.ok(error)) return false;
  if (!(lp.grid.resolution > 0.0) || !(lp.follower.max_linear > 0.0) || !(lp.sweep_speed > 0.0) ||
      !(lp.nav.control_gap > 0.1)) {
    if (error) *error = path + ": resolution, max_linear, sweep_speed, control_gap invalid";
    return false;
  }
  std::string bad = ex::followerParamsError(lp.follower);
  if (bad.empty()) bad = ex::validateScanPlanningParams(lp.scan_planning);
  if (!bad.empty()) {
    if (error) *error = path + ": " + bad;
    return false;
  }
  return true;
}

// slave_agent.cpp readParameters
bool readSlave(const std::string& path, RobotsConfig* cfg, std::string* error) {
  allocation::ExecutorParams& e = cfg->slave;
  e = allocation::slaveAgentDefaults();
  auto& n = e.negotiation;
  ParamFile p;
  if (!p.open(path, error)) return false;
  allocation::readExecutorParams([&p](const char* k, double* v) { p.get(k, v); }, &e);
  p.get("control_rate", &cfg->slave_control_rate);
  p.get("unknown_traversable", &e.traversability.unknown_traversable);
  p.get("face_landmark", &e.face_landmark);
  p.get("face_task_heading", &e.face_task_heading);
  p.get("idle_handover", &n.idle_handover);
  p.get("max_task_attempts", &e.max_task_attempts);
  p.get("masters", &e.masters);
  p.get("distributed_variant", &e.variant_name);
  if (!p.ok(error)) return false;
  const auto strategy = allocation::parseStrategy(e.variant_name);
  if (!strategy) {
    if (error) *error = path + ": bad value of 'distributed_variant'";
    return false;
  }
  n.strategy = *strategy;
  if (const auto bad = allocation::checkParams(e)) {
    if (error) *error = path + ": " + *bad;
    return false;
  }
  if (!(cfg->slave_control_rate > 0.0)) {
    if (error) *error = path + ": control_rate must be > 0";
    return false;
  }
  return true;
}

// sim_odete.cpp init()
bool readDriver(const std::string& path, RobotsConfig* cfg, std::string* error) {
  ParamFile f;
  if (!f.open(path, error)) return false;
  double fov_deg = 180.0, res_deg = 0.5;
  sim::Lms200Config& lc = cfg->laser;
  f.get("odom_rate", &cfg->odom_rate);
  f.get("scan_rate", &cfg->scan_rate);
  f.get("cmd_timeout", &cfg->cmd_timeout);
  f.get("max_speed", &cfg->max_speed);
  f.get("max_angular_speed", &cfg->max_angular);
  f.get("seed", &cfg->seed);
  f.get("scan_fov_deg", &fov_deg);
  f.get("scan_resolution_deg", &res_deg);
  f.get("scan_max_range", &lc.max_range);
  f.get("scan_sigma", &lc.sigma);
  f.get("scan_systematic_max", &lc.systematic_max);
  f.get("scan_range_resolution", &lc.range_resolution);
  if (!f.ok(error)) return false;
  if (!(cfg->odom_rate > 0 && cfg->odom_rate <= 1000) || !(cfg->scan_rate > 0) ||
      !(fov_deg > 0 && fov_deg <= 180) || !(res_deg > 0) || !(cfg->max_speed > 0)) {
    if (error) *error = path + ": odom_rate, scan_rate, scan_fov_deg or max_speed invalid";
    return false;
  }
  lc.fov = fov_deg * M_PI / 180.0;
  lc.angular_resolution = res_deg * M_PI / 180.0;
  return true;
}

bool readRosi(const std::string& path, RobotsConfig* cfg, std::string* error) {
  ParamFile f;
  if (!f.open(path, error)) return false;
  f.get("scan_time", &cfg->rosi_scan_time);
  if (!f.ok(error)) return false;
  if (!(cfg->rosi_scan_time > 0.0)) {
    if (error) *error = path + ": scan_time must be > 0";
    return false;
  }
  return true;
}

bool readBody(const std::string& path, RobotBody* body, std::string* error) {
  const auto model = RobotModel::fromFile(path, error);
  const auto shape = sim::RobotShape::fromUrdfFile(path, error);
  if (!model || !shape) return false;
  const auto D = model->wheelDistance();
  const auto laser = model->mount("laser");
  if (!D || !laser) {
    if (error) *error = path + ": needs left/right wheel joints and a 'laser' link";
    return false;
  }
  body->shape = *shape;
  body->wheel_distance = *D;
  const Eigen::Vector3d t = laser->translation();
  const Eigen::Matrix3d R = laser->rotation();
  body->laser_mount = sim::Pose2{t.x(), t.y(), std::atan2(R(1, 0), R(0, 0))};
  body->laser_z = t.z();
  return true;
}

}  // namespace

std::string defaultRobotConfigDir() {
  const std::string worlds = sim::World::builtinDir();
  if (worlds.empty()) return "";
  return std::filesystem::path(worlds).parent_path().string();
}

bool loadRobotsConfig(const std::string& dir, RobotsConfig* out, std::string* error) {
  if (dir.empty()) {
    if (error)
      *error = "no robot config directory (no coop_mapping package found; give --robot-config DIR)";
    return false;
  }
  *out = RobotsConfig{};
  return readMaster(dir + "/master_explorer.yaml", out, error) &&
         readSlave(dir + "/slave_agent.yaml", out, error) &&
         readDriver(dir + "/odete_sim.yaml", out, error) &&
         readRosi(dir + "/rosi_capture.yaml", out, error) &&
         readBody(dir + "/urdf/odete2_master.urdf", &out->master_body, error) &&
         readBody(dir + "/urdf/odete2_slave.urdf", &out->slave_body, error);
}

}  // namespace strategy_sim
}  // namespace coop_mapping
