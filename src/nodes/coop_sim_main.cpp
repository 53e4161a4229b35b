// coop_sim: command-line cooperative-strategy simulator (thesis 5.4, 5.5, 7.1), no ROS.
// Prints the run's JSON on stdout; exit 0 on success, 1 with one line on stderr otherwise.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "coop_mapping/strategy_sim/simulator.h"

namespace ss = coop_mapping::strategy_sim;

int main(int argc, char** argv) {
  ss::SimConfig c;
  std::string speeds, png;
  int masters = 0;
  CLI::App app{"coop_sim: cooperative-strategy simulator (thesis 5.4, 5.5, 7.1)"};
  app.add_option("--model", c.model,
                 "steps (discrete-event 5.4.1, default) | robots (the robots' own classes, "
                 "time-stepped)");
  app.add_option("--robot-config", c.robot_config_dir,
                 "robots model: directory of master_explorer.yaml, slave_agent.yaml, "
                 "odete_sim.yaml, rosi_capture.yaml, urdf/ (default: the package's config/)");
  app.add_option("--start-delays", c.start_delays_s,
                 "robots model: s after the start at which each robot's nodes start (masters "
                 "first), e.g. 0,0.1")
      ->delimiter(',');
  app.add_flag("--view-planning", c.view_planning,
               "robots model: the masters plan scan places for wall coverage (make demo)");
  app.add_option("--max-time", c.max_time_s, "sim seconds before a run is cut off");
  app.add_option("--world", c.world, "built-in world name or world/map YAML path");
  app.add_option("--masters", masters, "number of masters 1-2 (default: 1 for single, else 2)");
  app.add_option("--slaves", c.slaves, "number of slaves 0-20");
  app.add_option("--master-strategy", c.master_strategy,
                 "single|frontier|subareas|dynamic|nearest|utility");
  app.add_option("--slave-strategy", c.slave_strategy,
                 "centralized|distributed|centralized_v1|distributed_v1");
  app.add_option("--speeds", speeds, "m/s per robot, masters first: v1,v2,...");
  app.add_option("--sensor-range", c.sensor_range, "laser range (m)");
  app.add_option("--feature-range", c.feature_range, "feature (stereo) range (m)");
  app.add_option("--t-task", c.t_task, "feature extraction time per movement step (s)");
  app.add_option("--scan-time", c.scan_time, "RoSi scan time per task (s)");
  app.add_option("--handover", c.handover, "distributed slaves' handover: balanced|prospect|none");
  app.add_option("--max-step", c.max_step_m, "longest movement step (m)");
  app.add_option("--subareas", c.subareas, "number of sub-areas along the long axis (5.4.2)");
  app.add_option("--subarea-rows", c.subarea_rows,
                 "sub-area rows along the short axis (0: automatic, 1: strips)");
  app.add_option("--resolution", c.resolution, "grid cell size (m)");
  app.add_option("--loss", c.event_loss,
                 "probability that a network packet is lost (the protocol retransmits)");
  app.add_option("--latency", c.latency_s, "one-way network delay per packet (s)");
  bool no_loc = false;
  app.add_flag("--no-localizability", no_loc, "E^l neutral (prospect = navigation cost only)");
  app.add_option("--weight-a", c.weight_a, "exponent a of E^d (eq. 4.5)");
  app.add_option("--weight-b", c.weight_b, "exponent b of E^l (eq. 4.5)");
  bool raw_distance = false;
  app.add_flag("--raw-distance", raw_distance, "E^d in metres (eq. 4.2) instead of normalised");
  app.add_option("--l-min", c.l_min, "l_min of 4.2.3 on sum vis_j (0: off)");
  app.add_option("--coordination-range", c.coordination_range,
                 "eq. 4.4 radius (m, default: sensor range)");
  app.add_option("--starts", c.starts, "auto|world|opposite");
  app.add_option("--seed", c.seed, "random seed");
  app.add_option("--png", png, "write a picture of the final partition and paths");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "coop_sim: " << e.what() << std::endl;
    return 1;
  }
  c.localizability = !no_loc;
  c.normalize_distance = !raw_distance;
  c.masters = masters > 0 ? masters : (c.master_strategy == "single" ? 1 : 2);
  if (masters < 0) c.masters = masters;
  if (!speeds.empty()) {
    std::stringstream ss(speeds);
    std::string item;
    while (std::getline(ss, item, ',')) {
      try {
        size_t used = 0;
        c.speeds.push_back(std::stod(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        std::cerr << "coop_sim: bad --speeds '" << speeds << "': expected numbers like 0.2,0.3"
                  << std::endl;
        return 1;
      }
    }
  }
  std::string error = ss::validateConfig(c);
  if (!error.empty()) {
    std::cerr << "coop_sim: " << error << std::endl;
    return 1;
  }
  auto world = coop_mapping::sim::World::load(c.world, &error);
  if (!world) {
    std::cerr << "coop_sim: bad world: " << error << std::endl;
    return 1;
  }
  ss::SimResult result;
  if (!ss::simulate(*world, c, &result, &error)) {
    std::cerr << "coop_sim: " << error << std::endl;
    return 1;
  }
  if (!png.empty() && !ss::writePng(*world, result, png, &error)) {
    std::cerr << "coop_sim: " << error << std::endl;
    return 1;
  }
  std::cout << ss::toJson(result, c) << std::endl;
  return 0;
}
