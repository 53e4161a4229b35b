// gtest of the offline filter (ekf_offline core): a simulated bag with ground truth is
// written with the rosbag API, then filtered; outputs and errors are checked. No ROS master.
#include <gtest/gtest.h>
#include <ros/time.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "coop_mapping/ros/slam_offline.h"
#include "coop_mapping/slam/map_io.h"

namespace sr = coop_mapping::slam_ros;
namespace s = coop_mapping::slam;

namespace {
std::string tmpDir(const std::string& name) {
  const auto d = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

s::LoopSimConfig smallLoop(bool with_ids) {
  s::LoopSimConfig sc;
  sc.seed = 5;
  sc.length = 30;
  sc.width = 12;
  sc.with_ids = with_ids;
  return sc;
}
}  // namespace

class SlamOffline : public ::testing::TestWithParam<bool> {};

TEST_P(SlamOffline, SimulatedBagWithGroundTruth) {
  ros::Time::init();
  const bool with_ids = GetParam();
  const std::string dir = tmpDir(with_ids ? "slam_offline_ids" : "slam_offline_noids");
  const std::string bag = dir + "/loop.bag";
  std::string err;
  const s::LoopSimConfig sc = smallLoop(with_ids);
  ASSERT_TRUE(sr::simulateBag(bag, sc, {}, "", "master1", &err)) << err;
  sr::OfflineOptions opt;
  opt.bag = bag;
  opt.out_dir = dir + "/out";
  opt.urdf = std::string(COOP_SOURCE_DIR) + "/config/urdf/odete2_master.urdf";
  opt.truth_map = bag + ".truth_map.yaml";
  opt.config.sigma_v = sc.sigma_v;
  opt.config.sigma_range = sc.sigma_range;
  opt.config.sigma_bearing = opt.config.sigma_elevation = sc.sigma_bearing;
  sr::OfflineResult res;
  ASSERT_TRUE(sr::runOffline(opt, &res, &err)) << err;
  EXPECT_TRUE(res.has_ground_truth);
  EXPECT_GT(res.frames, 100u);
  EXPECT_EQ(res.odom_messages, s::LoopSimulation(sc).run().size());
  EXPECT_LE(res.final_pose_error, 0.10);
  EXPECT_LE(res.landmark_rmse, 0.05);
  EXPECT_GE(res.landmark_rmse, 0.0);
  std::vector<s::MapLandmark> truth, est;
  std::string frame;
  ASSERT_TRUE(s::loadMapYaml(opt.truth_map, &truth, &frame, &err)) << err;
  ASSERT_TRUE(s::loadMapYaml(res.map_file, &est, &frame, &err)) << err;
  EXPECT_EQ(frame, "map");
  EXPECT_GE(res.landmarks_compared, truth.size() * 9 / 10);
  EXPECT_LE(est.size(), truth.size() + 2);
  if (with_ids) {
    // The ids of the observations are kept: every estimate is the true landmark of its id.
    const s::MapErrors e = s::compareMaps(est, truth, true);
    EXPECT_EQ(e.matched, est.size());
    EXPECT_LE(e.landmark_rmse, 0.05);
  }
  // Trajectory: header + one row per odometry message.
  std::ifstream csv(res.trajectory_file);
  size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, res.odom_messages + 1);
  std::ifstream ej(res.errors_file);
  const auto j = nlohmann::json::parse(ej);
  EXPECT_NEAR(j["final_pose_error_m"].get<double>(), res.final_pose_error, 1e-12);
  EXPECT_EQ(j["covariance_repairs"].get<uint64_t>(), 0u);
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutIds, SlamOffline, ::testing::Bool());

TEST(SlamOfflineErrors, MissingBagAndBadConfig) {
  ros::Time::init();
  sr::OfflineOptions opt;
  opt.bag = "/nonexistent/x.bag";
  opt.urdf = std::string(COOP_SOURCE_DIR) + "/config/urdf/odete2_master.urdf";
  opt.out_dir = tmpDir("slam_offline_err");
  sr::OfflineResult res;
  std::string err;
  EXPECT_FALSE(sr::runOffline(opt, &res, &err));
  EXPECT_NE(err.find("/nonexistent/x.bag"), std::string::npos);
  s::EkfConfig cfg;
  EXPECT_TRUE(sr::loadEkfConfig(std::string(COOP_SOURCE_DIR) + "/config/ekf_slam.yaml", &cfg, &err))
      << err;
  EXPECT_DOUBLE_EQ(cfg.gate_chi2, 11.345);
  const std::string bad = opt.out_dir + "/bad.yaml";
  std::ofstream(bad) << "sigma_v: [1, 2]\n";
  EXPECT_FALSE(sr::loadEkfConfig(bad, &cfg, &err));
  EXPECT_NE(err.find("sigma_v"), std::string::npos);
}
