// The parameters of the "robots" model of coop_sim (sim_models.h): the values the ROS run
// uses, read with yaml-cpp from the same files the launch files load (config/master_explorer.yaml,
// config/slave_agent.yaml, config/odete_sim.yaml, config/rosi_capture.yaml) and the robots' URDFs
// (config/urdf/), with the node's defaults for keys a file leaves out
// (ros/master_explorer_params.cpp, ros/slave_agent.cpp, ros/sim_odete.cpp). The launch files'
// per-robot settings are applied by the model itself (peers, slaves, strategy, grid 40 m growing,
// view_planning off: two_masters.launch / robot_master.launch defaults).
#pragma once

#include <optional>
#include <string>

#include "coop_mapping/allocation/slave_task_executor.h"
#include "coop_mapping/exploration/master_exploration_loop.h"
#include "coop_mapping/sim/lms200.h"
#include "coop_mapping/sim/robot_shape.h"

namespace coop_mapping {
namespace strategy_sim {

/// One robot type's body and sensors (URDF + odete_sim.yaml).
struct RobotBody {
  sim::RobotShape shape;  ///< collision disc + the parts the others' lasers see
  double wheel_distance = 0.5;
  sim::Pose2 laser_mount;  ///< laser in base_link (planar)
  double laser_z = 0.3;
};

struct RobotsConfig {
  exploration::MasterLoopParams master;  ///< master_explorer.yaml (robot, peers, slaves unset)
  double position_period = 2.0;          ///< master_explorer ~position_period
  double edge_map_period = 4.0;          ///< master_explorer ~edge_map_period
  double task_period = 5.0;              ///< the node's task timer
  allocation::ExecutorParams slave;      ///< slave_agent.yaml (self, master, team unset)
  double slave_control_rate = 10.0;      ///< slave_agent ~control_rate
  double rosi_scan_time = 6.0;           ///< rosi_capture.yaml scan_time (request duration 0)
  // odete_sim.yaml
  double odom_rate = 50.0, scan_rate = 10.0, cmd_timeout = 0.5;
  double max_speed = 1.2, max_angular = 1.5;
  sim::Lms200Config laser;
  int seed = 1;
  RobotBody master_body, slave_body;
};

/// @brief The config directory of the package (next to the built-in worlds), "" if unknown.
std::string defaultRobotConfigDir();

/// @brief Reads `dir`'s master_explorer.yaml, slave_agent.yaml, odete_sim.yaml, rosi_capture.yaml
/// and urdf/odete2_{master,slave}.urdf. False with one line in *error (file and key) otherwise.
bool loadRobotsConfig(const std::string& dir, RobotsConfig* out, std::string* error);

}  // namespace strategy_sim
}  // namespace coop_mapping
