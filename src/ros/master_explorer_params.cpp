// master_explorer's parameters: see master_explorer_params.h.
#include "coop_mapping/ros/master_explorer_params.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "coop_mapping/common/robot_names.h"

namespace coop_mapping {
namespace exploration_ros {

namespace ex = coop_mapping::exploration;

namespace {
std::string stripSlash(std::string s) {
  while (!s.empty() && s.front() == '/') s.erase(s.begin());
  return s;
}

bool readTeam(ros::NodeHandle nh, ros::NodeHandle pnh, MasterExplorerConfig* cfg) {
  auto& lp = cfg->loop;
  cfg->robot =
      stripSlash(pnh.param<std::string>("robot", robotNameFromNamespace(nh.getNamespace())));
  if (cfg->robot.empty()) {
    ROS_ERROR("master_explorer: ~robot is empty and the node runs in the root namespace");
    return false;
  }
  lp.robot = cfg->robot;
  cfg->map_frame = pnh.param<std::string>("map_frame", "map");
  cfg->base_frame = pnh.param<std::string>("base_frame", cfg->robot + "/base_link");
  cfg->odom_frame = pnh.param<std::string>("odom_frame", cfg->robot + "/odom");
  cfg->localization = pnh.param<std::string>("localization", "tf");
  if (cfg->localization != "tf" && cfg->localization != "odom") {
    ROS_ERROR("master_explorer: ~localization must be 'tf' or 'odom', got '%s'",
              cfg->localization.c_str());
    return false;
  }
  std::vector<double> sp;
  if (pnh.getParam("start_pose", sp)) {
    if (sp.size() != 3 || !std::isfinite(sp[0]) || !std::isfinite(sp[1]) || !std::isfinite(sp[2])) {
      ROS_ERROR("master_explorer: ~start_pose must be [x, y, theta] in the map frame");
      return false;
    }
    lp.start_pose = ex::Pose2D{sp[0], sp[1], sp[2]};
  }
  pnh.param("peers", lp.peers, std::vector<std::string>{});
  pnh.param("slaves", lp.slaves, std::vector<std::string>{});
  lp.peers.erase(std::remove(lp.peers.begin(), lp.peers.end(), cfg->robot), lp.peers.end());
  XmlRpc::XmlRpcValue ps;
  if (pnh.getParam("peer_slaves", ps) && ps.getType() == XmlRpc::XmlRpcValue::TypeStruct) {
    for (auto it = ps.begin(); it != ps.end(); ++it) {
      if (it->second.getType() != XmlRpc::XmlRpcValue::TypeArray) continue;
      for (int i = 0; i < it->second.size(); ++i)
        if (it->second[i].getType() == XmlRpc::XmlRpcValue::TypeString)
          lp.peer_slaves[it->first].push_back(static_cast<std::string>(it->second[i]));
    }
  }
  cfg->coordinator_ns = pnh.param<std::string>("coordinator_ns", "team1");  // a responder name
  cfg->use_coordinator = pnh.param("use_coordinator", true);
  return true;
}

bool readGrid(ros::NodeHandle pnh, MasterExplorerConfig* cfg) {
  auto& lp = cfg->loop;
  auto& gp = lp.grid;
  // grid (4.2.1, Table 4.1)
  gp.resolution = pnh.param("resolution", 0.20);
  // The grid grows as the map grows (~grow, default): ~size_x / ~size_y are then only the first
  // extent around the origin; with ~grow false they are the fixed size.
  lp.grid_grow = pnh.param("grow", true);
  lp.growth_chunk = pnh.param("growth_chunk", 20.0);
  lp.max_size = pnh.param("max_size", 600.0);
  if (!(lp.growth_chunk > 0.0) || !(lp.max_size > 0.0)) {
    ROS_ERROR("master_explorer: ~growth_chunk and ~max_size must be positive (metres)");
    return false;
  }
  const double size_x = pnh.param("size_x", 40.0), size_y = pnh.param("size_y", 40.0);
  if (!(gp.resolution > 0.0) || !(size_x > 0.0) || !(size_y > 0.0) ||
      size_x * size_y / (gp.resolution * gp.resolution) > 4.0e7) {
    ROS_ERROR(
        "master_explorer: ~resolution / ~size_x / ~size_y invalid (positive, at most 4e7 cells)");
    return false;
  }
  gp.width = static_cast<int>(std::ceil(size_x / gp.resolution));
  gp.height = static_cast<int>(std::ceil(size_y / gp.resolution));
  gp.origin_x = pnh.param("origin_x", -size_x / 2.0);
  gp.origin_y = pnh.param("origin_y", -size_y / 2.0);
  gp.prior = pnh.param("prior", 0.5);
  if (!(gp.prior > 0.0 && gp.prior < 1.0)) {
    ROS_ERROR("master_explorer: ~prior must be in (0, 1)");
    return false;
  }
  lp.max_insert_range = pnh.param("max_insert_range", 8.0);
  return true;
}

bool readPlanner(ros::NodeHandle pnh, MasterExplorerConfig* cfg) {
  auto& lp = cfg->loop;
  auto& tp = lp.planner.traversability;
  tp.robot_radius = pnh.param("robot_radius", 0.40);
  tp.comfort_clearance = pnh.param("comfort_clearance", 0.8);
  tp.clearance_cost = pnh.param("clearance_cost", 3.0);
  if (!(tp.robot_radius > 0.0) || tp.clearance_cost < 0.0) {
    ROS_ERROR("master_explorer: ~robot_radius must be positive and ~clearance_cost >= 0");
    return false;
  }
  lp.planner.frontier.robot_width = pnh.param("robot_width", 0.80);
  lp.planner.blacklist_radius = pnh.param("blacklist_radius", 0.6);
  lp.planner.centre_shift = pnh.param("path_centre_shift", 0.0);
  lp.planner.max_failures = pnh.param("max_failures", 2);

  // prospects (eq. 4.3-4.7) and strategy (5.4)
  auto& pp = lp.strategy.prospect;
  pp.a = pnh.param("a", 1.0);
  pp.b = pnh.param("b", 1.0);
  pp.l_min = pnh.param("l_min", 0.0);
  pp.normalize_distance = pnh.param("normalize_distance", true);
  pp.use_localizability = pnh.param("use_localizability", true);
  pp.use_coordination = pnh.param("use_coordination", true);
  pp.localizability.visibility_range = pnh.param("visibility_range", 6.0);
  pp.localizability.no_feature_cost = pnh.param("no_feature_cost", 10.0);
  pp.burgard_beta = pnh.param("burgard_beta", 1.0);
  const std::string method = pnh.param<std::string>("selection", "prospect");
  if (!ex::parseSelectionMethod(method, &pp.method)) {
    ROS_ERROR("master_explorer: ~selection must be prospect | nearest | burgard, got '%s'",
              method.c_str());
    return false;
  }
  lp.coordination_range = pnh.param("coordination_range", 4.0);
  lp.strategy.name = pnh.param<std::string>("strategy", "frontier");
  lp.strategy.subareas = pnh.param("subareas", 4);
  lp.strategy.t_task = pnh.param("t_task", 10.0);
  std::vector<double> area;
  if (pnh.getParam("area", area) && !area.empty()) {
    if (area.size() != 4 || !(area[2] > area[0]) || !(area[3] > area[1])) {
      ROS_ERROR("master_explorer: ~area must be [min_x, min_y, max_x, max_y] (map frame)");
      return false;
    }
    lp.strategy.area = ex::Area{area[0], area[1], area[2], area[3]};
  }
  std::string err;
  if (!ex::makeStrategy(lp.strategy, &err)) {
    ROS_ERROR("master_explorer: %s", err.c_str());
    return false;
  }
  return true;
}

bool readLoop(ros::NodeHandle pnh, MasterExplorerConfig* cfg) {
  auto& lp = cfg->loop;
  auto& nav = lp.nav;
  // general approach
  lp.sweep_speed = pnh.param("sweep_speed", 0.8);
  lp.sweep_angle = pnh.param("sweep_angle", 2.0 * M_PI);
  lp.stereo_captures = pnh.param("stereo_captures", 4);
  nav.timeout_factor = pnh.param("navigation_timeout_factor", 3.0);
  nav.blocked_timeout = pnh.param("blocked_timeout", 15.0);
  nav.stuck_timeout = pnh.param("stuck_timeout", 20.0);
  nav.park_radius = pnh.param("park_radius", 0.0);
  nav.park_keep_away = pnh.param("park_keep_away", 3.0);
  nav.no_go_radius = pnh.param("no_go_radius", 0.25);
  nav.max_blocked_replans = std::max(1, pnh.param("max_blocked_replans", 4));
  lp.wait_period = pnh.param("wait_period", 3.0);
  cfg->position_period = std::max(0.1, pnh.param("position_period", 2.0));
  cfg->edge_map_period = std::max(0.2, pnh.param("edge_map_period", 4.0));
  lp.ack_refresh = std::max(1.0, pnh.param("ack_refresh", 15.0));
  lp.reservation_timeout = pnh.param("reservation_timeout", 60.0);
  lp.task_spacing = pnh.param("task_spacing", 3.0);
  cfg->grid_wall_period = std::max(0.0, pnh.param("grid_wall_period", 0.5));
  nav.control_gap = pnh.param("control_gap", 1.0);
  nav.driver_max_step = pnh.param("driver_max_step", 0.2);
  if (!(nav.driver_max_step > 0.0) || !(nav.park_radius >= 0.0) ||
      !(lp.planner.centre_shift >= 0.0) || !(nav.no_go_radius >= 0.0)) {
    ROS_ERROR(
        "master_explorer: ~driver_max_step must be positive, ~park_radius, ~path_centre_shift "
        "and ~no_go_radius >= 0");
    return false;
  }
  if (!(nav.control_gap > 0.1)) {
    ROS_ERROR("master_explorer: ~control_gap must exceed the 0.1 s control period");
    return false;
  }
  lp.trail_clear_radius = pnh.param("trail_clear_radius", 0.45);
  lp.plan_robot_free_radius = pnh.param("plan_robot_free_radius", 0.0);
  lp.obstacle_memory = pnh.param("obstacle_memory", 0.0);
  lp.blacklist_retries = std::max(0, pnh.param("blacklist_retries", 2));
  nav.early_arrival_radius = pnh.param("early_arrival_radius", 0.6);
  cfg->slave_strategy = pnh.param<std::string>("slave_strategy", "distributed");
  if (cfg->slave_strategy != "distributed" && cfg->slave_strategy != "centralized") {
    ROS_ERROR("master_explorer: ~slave_strategy must be distributed | centralized");
    return false;
  }
  lp.centralized = cfg->slave_strategy == "centralized";
  auto& fp = lp.follower;
  // the node's defaults where they differ from the library's
  fp.max_linear = 0.3;
  fp.goal_tolerance = 0.3;
  fp.obstacle_stop = 0.55;
  fp.front_half_width = 0.40;
  fp.body_offset = 0.05;
  exploration::readFollowerParams([&pnh](const char* k, double* v) { pnh.param(k, *v, *v); }, &fp);
  const std::string bad_follower = exploration::followerParamsError(fp);
  if (!bad_follower.empty()) {
    ROS_ERROR("master_explorer: follower: %s", bad_follower.c_str());
    return false;
  }
  if (!(lp.sweep_speed > 0.0) || !(fp.max_linear > 0.0) || !(fp.max_angular > 0.0)) {
    ROS_ERROR("master_explorer: ~sweep_speed, ~max_linear and ~max_angular must be positive");
    return false;
  }
  return true;
}

bool readScanPlanning(ros::NodeHandle pnh, MasterExplorerConfig* cfg) {
  auto& sp = cfg->loop.scan_planning;
  auto& v = sp.view;
  sp.enabled = pnh.param("view_planning", true);
  sp.period = pnh.param("view_period", 5.0);
  sp.robot_body_radius = pnh.param("view_robot_body_radius", 0.6);
  sp.min_step = pnh.param("view_min_step", 2);
  sp.max_total = pnh.param("view_max_scans", 60);
  sp.min_new_cells_exploring = pnh.param("view_min_new_cells_exploring", 0);
  v.range = pnh.param("view_range", v.range);
  v.min_range = pnh.param("view_min_range", v.min_range);
  v.half_cone = pnh.param("view_half_cone", v.half_cone);
  v.sensor_height = pnh.param("view_sensor_height", v.sensor_height);
  v.wall_z_min = pnh.param("view_wall_z_min", v.wall_z_min);
  v.wall_z_max = pnh.param("view_wall_z_max", v.wall_z_max);
  v.min_height_fraction = pnh.param("view_min_height_fraction", v.min_height_fraction);
  v.max_incidence = pnh.param("view_max_incidence", v.max_incidence);
  v.candidate_spacing = pnh.param("view_candidate_spacing", v.candidate_spacing);
  v.headings = pnh.param("view_headings", v.headings);
  v.min_clearance = pnh.param("view_min_clearance", v.min_clearance);
  v.reach_clearance = pnh.param("view_reach_clearance", v.reach_clearance);
  v.unsettled_fraction = pnh.param("view_unsettled_fraction", v.unsettled_fraction);
  v.min_new_cells = pnh.param("view_min_new_cells", v.min_new_cells);
  v.min_new_fraction = pnh.param("view_min_new_fraction", v.min_new_fraction);
  v.landmark_bonus = pnh.param("view_landmark_bonus", v.landmark_bonus);
  const std::string err = ex::validateViewPlannerParams(v);
  if (!err.empty()) {
    ROS_ERROR("master_explorer: ~view_*: %s", err.c_str());
    return false;
  }
  const std::string err2 = ex::validateScanPlanningParams(sp);
  if (!err2.empty()) {
    ROS_ERROR("master_explorer: %s", err2.c_str());
    return false;
  }
  return true;
}
}  // namespace

bool readMasterExplorerParams(ros::NodeHandle nh, ros::NodeHandle pnh, MasterExplorerConfig* cfg) {
  return readTeam(nh, pnh, cfg) && readGrid(pnh, cfg) && readPlanner(pnh, cfg) &&
         readLoop(pnh, cfg) && readScanPlanning(pnh, cfg);
}

}  // namespace exploration_ros
}  // namespace coop_mapping
