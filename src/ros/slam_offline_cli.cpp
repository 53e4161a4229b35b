// Command line of `ekf_offline` (CLI11). See doc/slam.md.
#include "coop_mapping/ros/slam_offline_cli.h"

#include <ros/package.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "coop_mapping/ros/slam_offline.h"

namespace coop_mapping {
namespace slam_ros {

namespace {
// --simulate: writes a simulated loop bag (and its truth map) and returns the exit code.
int simulateCli(const std::string& simulate, const std::string& world, const std::string& robot,
                const std::string& floor_plan, uint32_t seed, bool with_ids, double sim_sigma_v) {
  std::string err;
  slam::LoopSimConfig sc;
  sc.seed = seed;
  sc.with_ids = with_ids;
  sc.sigma_v = sim_sigma_v;
  std::vector<slam::MapLandmark> lms;
  if (!world.empty()) {
    Eigen::Vector3d s0;
    if (!slam::loadWorldLandmarks(world, robot, &lms, &s0, &err)) {
      std::fprintf(stderr, "ekf_offline: %s\n", err.c_str());
      return 1;
    }
    // The corridor loop of computer_center_60x20 (the built-in loop world).
    sc.origin = Eigen::Vector2d(3, 3);
    sc.length = 54;
    sc.width = 14;
    sc.add_point_features = true;
    sc.has_start = true;
    sc.start = s0;
  }
  if (!simulateBag(simulate, sc, lms, floor_plan, robot, &err)) {
    std::fprintf(stderr, "ekf_offline: %s\n", err.c_str());
    return 1;
  }
  std::printf("wrote %s and %s.truth_map.yaml\n", simulate.c_str(), simulate.c_str());
  return 0;
}

void printResult(const OfflineResult& res) {
  std::printf(
      "%zu odometry messages, %zu frames, %zu observations (%zu rejected), %zu landmarks, "
      "%.2f s CPU\n",
      res.odom_messages, res.frames, res.observations, res.rejected, res.landmarks,
      res.cpu_seconds);
  if (res.has_ground_truth)
    std::printf("final pose error %.4f m / %.4f rad, pose RMSE %.4f m\n", res.final_pose_error,
                res.final_yaw_error, res.pose_rmse);
  if (res.landmark_rmse >= 0)
    std::printf("landmark RMSE %.4f m over %zu landmarks\n", res.landmark_rmse,
                res.landmarks_compared);
  std::printf("wrote %s, %s, %s\n", res.map_file.c_str(), res.trajectory_file.c_str(),
              res.errors_file.c_str());
}
}  // namespace

int runOfflineCli(int argc, char** argv) {
  CLI::App app{
      "ekf_offline: EKF-SLAM (thesis appendix A) over a rosbag of odometry + landmark "
      "observations; writes feature_map.yaml, trajectory.csv and errors.json"};
  OfflineOptions opt;
  const std::string pkg = ros::package::getPath("coop_mapping");  // "" when not found
  std::string config = pkg + "/config/ekf_slam.yaml";
  opt.urdf = pkg + "/config/urdf/odete2_master.urdf";
  std::vector<double> start;
  double sigma_v = -1;
  std::string mode;
  // Simulation (writes a bag instead of reading one)
  std::string simulate, world, floor_plan, robot = "master1";
  uint32_t seed = 1;
  bool with_ids = false;
  double sim_sigma_v = 0.0015;
  app.add_option("--bag", opt.bag, "input bag (odom, landmarks, optional ground_truth/pose)");
  app.add_option("--out-dir", opt.out_dir, "output directory")->capture_default_str();
  app.add_option("--config", config, "ekf_slam.yaml-style parameters")->capture_default_str();
  app.add_option("--urdf", opt.urdf, "robot URDF (sensor mounts)")->capture_default_str();
  app.add_option("--truth-map", opt.truth_map,
                 "true landmarks (feature map YAML) for the landmark error; in localization "
                 "mode the map to localize against");
  app.add_option("--mode", mode, "slam | localization (overrides the config)");
  app.add_option("--odom-topic", opt.odom_topic, "default: first topic ending in 'odom'");
  app.add_option("--landmarks-topic", opt.landmarks_topic, "default: first '*landmarks' topic");
  app.add_option("--ground-truth-topic", opt.ground_truth_topic,
                 "default: first '*ground_truth/pose' topic");
  app.add_option("--start", start, "start pose x y theta (default: first ground truth, else 0)")
      ->expected(3);
  app.add_option("--association-log", opt.association_log,
                 "CSV: one row per observation (outcome, landmark, d^2, point with the filter's "
                 "and the true pose)");
  bool stamp_dt = false;
  app.add_flag("--stamp-dt", stamp_dt,
               "process noise over the odometry stamps' difference (default: over the time the "
               "wheels turned, from the odometry twist)");
  app.add_flag("--hold-odometry", opt.hold_odometry,
               "a landmark frame's pose is the last odometry sample at or before its stamp "
               "(default: interpolated)");
  app.add_option("--sigma-v", sigma_v, "wheel speed noise sigma_v (overrides the config)");
  app.add_option("--simulate", simulate, "write a simulated loop bag to this path and exit");
  app.add_option("--seed", seed, "simulation seed")->capture_default_str();
  app.add_option("--world", world, "world YAML for --simulate (doors, extinguishers, start)");
  app.add_option("--floor-plan", floor_plan, "map_server YAML for occlusion in --simulate");
  app.add_option("--robot", robot, "robot namespace of the simulated topics")
      ->capture_default_str();
  app.add_flag("--with-ids", with_ids, "simulated observations carry the true landmark id");
  app.add_option("--sim-sigma-v", sim_sigma_v, "simulated wheel speed noise")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  opt.motion_dt = !stamp_dt;
  if (!simulate.empty())
    return simulateCli(simulate, world, robot, floor_plan, seed, with_ids, sim_sigma_v);
  std::string err;
  if (opt.bag.empty()) {
    std::fprintf(stderr, "ekf_offline: --bag is required (or --simulate)\n");
    return 2;
  }
  if (!loadEkfConfig(config, &opt.config, &err)) {
    std::fprintf(stderr, "ekf_offline: %s\n", err.c_str());
    return 1;
  }
  if (!mode.empty()) {
    if (mode != "slam" && mode != "localization") {
      std::fprintf(stderr, "ekf_offline: --mode must be slam or localization\n");
      return 2;
    }
    opt.config.mode = mode == "slam" ? slam::Mode::kSlam : slam::Mode::kLocalization;
  }
  if (sigma_v >= 0) opt.config.sigma_v = sigma_v;
  if (start.size() == 3) {
    opt.has_start = true;
    opt.start = Eigen::Vector3d(start[0], start[1], start[2]);
  }
  OfflineResult res;
  if (!runOffline(opt, &res, &err)) {
    std::fprintf(stderr, "ekf_offline: %s\n", err.c_str());
    return 1;
  }
  printResult(res);
  return 0;
}

}  // namespace slam_ros
}  // namespace coop_mapping
