// Cooperative-strategy simulator of thesis 5.4, 5.5 and 7.1 ("a simulation package ... to study
// in more details the performance of the system"). ROS-free and discrete-event: every robot has
// its next event time and the earliest event is processed next (ties by robot index), so a run
// is deterministic and far faster than real time.
//
// It contains no strategy of its own; it only wires the project's libraries together:
//   - world, laser ray casting, line of sight: coop_sim (sim::World::castRay);
//   - occupancy grid, frontier regions, distance transform, prospect values, master strategies
//     frontier | subareas | dynamic and the baselines nearest | utility (Burgard):
//     coop_exploration (ExplorationPlanner + makeStrategy);
//   - slave task allocation (Alg. 5.2, Alg. 5.3, the v1 variants) and route ordering:
//     coop_allocation.
//
// Master phase (5.4): each master repeats the movement step of 5.4.1: extract features at its
// stop (t_task per stop, also at the start: the "(N + 1)" of the formulas), plan with its
// strategy (eq. 4.1-4.7 on its grid), drive along the distance-transform path at its speed (at
// most max_step_m per movement step), inserting a 360-degree laser scan every scan_spacing_m.
// Coordinated strategies share one team grid (instant edge-map exchange, 5.2.1) and each
// master's acknowledged target (eq. 4.4 reservations) and strategy events (sub-area reserved /
// finished, feature extracted); all of it travels through the project's protocol core
// (sim_network.h: responders + endpoints of 5.2.2 over a simulated network with latency and
// seeded packet loss, which the protocol's retransmissions turn into delay): each master plans
// on its own scans fused with the edge maps it received, with the targets and events it
// received. Uncoordinated "nearest" masters have private grids and no messages. Features become
// visible by line of sight within feature_range; each found feature becomes a task (a place 1 m in
// front of it) of the finding master's step (Alg. 5.3 groups).
//
// Slave phase (5.5): after the exploration the task list of each master is allocated among its
// slaves with the chosen strategy; every slave orders its list (orderRoute), drives the
// distance-transform paths on its master's final map and scans scan_time_s per task.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace strategy_sim {

struct SimConfig {
  /// "steps": the discrete-event model of 5.4.1 above (the thesis' ch. 5 figures); "robots":
  /// the robots' own decision classes time-stepped on simulated kinematics (robots_model.h).
  std::string model = "steps";
  /// robots model: the directory of master_explorer.yaml, odete_sim.yaml, slave_agent.yaml and
  /// urdf/ (the parameters of the ROS run); empty: the package's config/ (next to its worlds).
  std::string robot_config_dir;
  /// robots model: when each robot's nodes start (s; masters first, missing: 0): a ROS run's
  /// robots start their sweeps up to a control period apart.
  std::vector<double> start_delays_s;
  /// robots model: the masters plan scan places for wall coverage (two_masters.launch
  /// view_planning; make demo sets it); false: a task where a master stops for a sweep.
  bool view_planning = false;
  std::string world = "computer_center_60x20";
  int masters = 2;                           ///< 1-2
  int slaves = 0;                            ///< 0-20 (split between the masters' teams)
  std::string master_strategy = "subareas";  ///< single|frontier|subareas|dynamic|nearest|utility
  std::string slave_strategy =
      "distributed";           ///< centralized|distributed|centralized_v1|distributed_v1
  std::vector<double> speeds;  ///< masters first, then slaves; missing -> last given or 0.2
  double sensor_range = 8.0;   ///< laser range (m), LMS200
  double feature_range = 6.0;  ///< stereo range for features (m)
  double t_task = 10.0;        ///< feature extraction per movement step (s), 5.4.1 case 2
  double scan_time = 30.0;     ///< RoSi scan per task (s)
  /// Distributed slaves' handover rule (allocation::HandoverRule): "balanced" (ours: early
  /// rebalancing + travel-aware idle handover, the negotiator's default) | "prospect" (thesis
  /// 4.3.3 idle handover only) | "none" (the Alg. 5.3 prediction stands).
  std::string handover = "balanced";
  double resolution = 0.2;      ///< grid cell (m), Table 4.1
  double max_step_m = 3.0;      ///< longest movement step before re-planning (m)
  double scan_spacing_m = 0.5;  ///< laser scans while driving
  int subareas = 7;             ///< n of 5.4.2
  int subarea_rows = 0;         ///< rows along the short axis (0: automatic, 1: thesis strips)
  double event_loss = 0.0;  ///< probability that a network packet is lost (protocol retransmits)
  double latency_s = 0.02;  ///< one-way network delay of a packet (s)
  /// E^l of eq. 4.3 from the features found so far (false: E^l neutral, pure navigation cost)
  bool localizability = true;
  double weight_a = 1.0;           ///< exponent a of E^d (eq. 4.5)
  double weight_b = 1.0;           ///< exponent b of E^l (eq. 4.5)
  bool normalize_distance = true;  ///< E^d / max E^d (false: metres, eq. 4.2 literally)
  double l_min = 0.0;              ///< 4.2.3 l_min on sum vis_j (0: off)
  double coordination_range =
      -1.0;  ///< eq. 4.4 radius around the other's target (< 0: sensor range)
  /// "world": start poses of the world file; "opposite": master2 starts at the far end of the
  /// long axis (5.4.3: the dynamic strategy needs opposite starts); "auto": opposite for
  /// dynamic, world otherwise.
  std::string starts = "auto";
  uint32_t seed = 1;
  double max_time_s = 50000.0;
  double coverage_sample_s = 10.0;
};

struct RobotResult {
  std::string name;
  std::string role;  ///< master | slave
  double speed = 0.0;
  double path_length_m = 0.0;
  double navigation_time_s = 0.0;  ///< driving
  double task_time_s = 0.0;        ///< feature extraction (masters) / scanning (slaves)
  double idle_time_s = 0.0;        ///< waiting until the phase ended
  int steps = 0;                   ///< movement steps (masters) / tasks driven to (slaves)
  int tasks_done = 0;              ///< features extracted (masters) / places scanned (slaves)
  double finished_s = 0.0;
  std::vector<std::pair<double, double>> path;  ///< world points driven
  std::vector<std::array<double, 3>>
      stops;  ///< masters: x, y, heading of every stop (feature extraction)
  /// masters: the first exploration target chosen (world frame; map frame = master1's start)
  bool has_first_target = false;
  std::pair<double, double> first_target{0.0, 0.0}, first_target_map{0.0, 0.0};
  double first_target_s = 0.0;  ///< when it was chosen
  /// robots model: the targets of every frontier region of that first plan (map frame), the
  /// candidates the strategy ranked
  std::vector<std::pair<double, double>> first_candidates_map;
};

struct SimTask {
  uint32_t id = 0;
  double x = 0.0, y = 0.0;
  int master = 0;
  uint32_t group = 0;
  double time = 0.0;
  int slave = -1;  ///< index into results.robots after allocation
};

struct SimResult {
  std::string world;
  std::string model;
  std::string master_strategy, slave_strategy;
  double exploration_time_s = 0.0;
  double slave_time_s = 0.0;   ///< makespan of the slave phase
  double total_time_s = 0.0;   ///< exploration + slave phase
  double coverage = 0.0;       ///< reachable free cells seen Open by the team
  double overlap_ratio = 0.0;  ///< cells seen by >= 2 masters / cells seen by any
  int features_total = 0;
  int features_found = 0;
  int events_sent = 0,
      events_lost = 0;  ///< strategy events sent; lost = reported failed by the protocol
  /// protocol traffic: messages sent / delivered / failed, packets, packets lost, payload bytes
  uint64_t messages_sent = 0, messages_delivered = 0, messages_failed = 0;
  uint64_t packets = 0, packets_lost = 0, payload_bytes = 0;
  double message_latency_mean_s = 0.0, message_latency_max_s = 0.0;
  std::vector<RobotResult> robots;
  std::vector<SimTask> tasks;
  /// robots model: every scan a slave made, its true base pose in the world (x, y, theta),
  /// the slave's index into robots and the sim time at the end of the scan (model_eval
  /// --scan-poses predicts the model of these places)
  struct Scan {
    double x = 0.0, y = 0.0, theta = 0.0;
    int robot = -1;
    double t = 0.0;
  };
  std::vector<Scan> scans;
  std::vector<std::pair<double, double>> coverage_over_time;  ///< (t, coverage)
  /// cells (row-major, grid layout) first seen by master k (k+1), 0 = unseen, 255 = solid truth
  std::vector<uint8_t> first_seen;
  int grid_width = 0, grid_height = 0;
  double origin_x = 0.0, origin_y = 0.0;
  /// final partition (strategy's owned areas per master): min_x, min_y, max_x, max_y
  std::vector<std::vector<std::array<double, 4>>> owned_areas;
};

/// @brief Checks a configuration; empty string when valid, else one line.
std::string validateConfig(const SimConfig& config);

/// @brief Runs the simulation on `world`. Returns false with *error on a bad configuration.
bool simulate(const sim::World& world, const SimConfig& config, SimResult* result,
              std::string* error);

/// @brief Loads config.world and runs simulate().
bool simulate(const SimConfig& config, SimResult* result, std::string* error);

/// @brief The JSON document of the CLI (stdout).
std::string toJson(const SimResult& result, const SimConfig& config);

/// @brief Draws the final partition, paths, features and tasks (like Figs. 5.10-5.16).
bool writePng(const sim::World& world, const SimResult& result, const std::string& file,
              std::string* error);

}  // namespace strategy_sim
}  // namespace coop_mapping
