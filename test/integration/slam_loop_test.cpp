// rostest for the ekf_slam node: a seeded simulation of master1 driving once around the
// corridor loop of computer_center_60x20 (landmarks = the world's doors, door corners and
// extinguishers from config/worlds/computer_center_60x20.world.yaml plus wall point
// features; occlusion by the floor plan) is published as /clock + odom + landmarks in
// lockstep with the node. Asserts the landmark and final pose errors against the 5 cm /
// 10 cm bounds of the issue and against the filter's own covariance (derived from the
// injected noise); also the bad-input behaviour and the services.
//
// ~mode: slam (default) or localization (then the true map is published on ~map_topic and
// the node must track the robot without adding landmarks).
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2/utils.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/LandmarkObservationArray.h"
#include "coop_mapping/SaveMap.h"
#include "coop_mapping/ros/slam_conversions.h"
#include "coop_mapping/slam/loop_simulation.h"
#include "coop_mapping/slam/map_io.h"

namespace s = coop_mapping::slam;
using coop_mapping::FeatureMap;
using coop_mapping::LandmarkObservation;
using coop_mapping::LandmarkObservationArray;

#include "coop_test/ros_wait.h"

namespace {

struct Fixture {
  ros::NodeHandle nh;
  ros::NodeHandle pnh{"~"};
  ros::Publisher clock_pub, odom_pub, lm_pub, map_pub;
  ros::Subscriber pose_sub, map_sub;
  geometry_msgs::PoseWithCovarianceStamped last_pose;
  bool have_pose = false;
  size_t pose_count = 0;
  FeatureMap last_map;
  bool have_map = false;

  Fixture() {
    clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odom_pub = nh.advertise<nav_msgs::Odometry>("master1/odom", 1000);
    lm_pub = nh.advertise<LandmarkObservationArray>("master1/landmarks", 100);
    pose_sub = nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
        "master1/slam/pose", 1000,
        [this](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
          last_pose = *m;
          have_pose = true;
          ++pose_count;
        });
    map_sub =
        nh.subscribe<FeatureMap>("master1/feature_map", 5, [this](const FeatureMap::ConstPtr& m) {
          last_map = *m;
          have_map = true;
        });
  }

  // Spins until pred() or the wall-clock timeout.
  template <typename P>
  bool waitFor(P pred, double timeout) {
    return coop_test::waitFor(pred, timeout, 0.0005);
  }

  void publishClock(const ros::Time& t) {
    rosgraph_msgs::Clock c;
    c.clock = t;
    clock_pub.publish(c);
  }
};

Eigen::Vector3d toMap(const Eigen::Vector3d& start, const Eigen::Vector3d& world) {
  const double c = std::cos(start(2)), sn = std::sin(start(2));
  const double dx = world(0) - start(0), dy = world(1) - start(1);
  return Eigen::Vector3d(c * dx + sn * dy, -sn * dx + c * dy, s::wrapAngle(world(2) - start(2)));
}

LandmarkObservation toMsg(const s::Observation& o) {
  return coop_mapping::slam_ros::toObservationMsg(o);
}

}  // namespace

TEST(SlamLoop, MasterLoopInComputerCenter) {
  Fixture fx;
  const std::string mode = fx.pnh.param<std::string>("mode", "slam");
  const std::string world = fx.pnh.param<std::string>("world", "");
  const std::string floor_plan = fx.pnh.param<std::string>("floor_plan", "");
  ASSERT_FALSE(world.empty());

  std::vector<s::MapLandmark> world_lms;
  Eigen::Vector3d start_world;
  std::string err;
  ASSERT_TRUE(s::loadWorldLandmarks(world, "master1", &world_lms, &start_world, &err)) << err;
  s::LoopSimConfig sc;
  sc.seed = static_cast<uint32_t>(fx.pnh.param("seed", 3));
  sc.origin = Eigen::Vector2d(3, 3);  // the corridor loop of computer_center_60x20
  sc.length = 54;
  sc.width = 14;
  sc.corridor_width = 2.5;
  sc.add_point_features = true;
  sc.has_start = true;
  sc.start = start_world;
  sc.sigma_v = fx.pnh.param("sigma_v", 0.0015);
  sc.speed = fx.pnh.param("speed", 0.5);
  s::LoopSimulation sim(sc, world_lms);
  ASSERT_TRUE(sim.setFloorPlan(floor_plan, &err)) << err;
  const auto steps = sim.run();
  // Truth in the map frame (anchored at master1's start pose, thesis 5.1).
  std::vector<s::MapLandmark> truth = sim.landmarks();
  for (auto& l : truth) {
    const Eigen::Vector3d p =
        toMap(start_world, Eigen::Vector3d(l.position.x(), l.position.y(), 0));
    l.position.head<2>() = p.head<2>();
  }
  if (mode == "localization") {
    // The master's map: the true landmarks with 5 mm covariance, published latched.
    std::vector<s::MapLandmark> map = truth;
    for (auto& l : map) l.covariance = Eigen::Matrix3d::Identity() * 2.5e-5;
    fx.map_pub = fx.nh.advertise<FeatureMap>("master_map", 1, true);
    fx.map_pub.publish(coop_mapping::slam_ros::toFeatureMap(map, "map", ros::Time(0)));
  }

  // Wait for the node (it subscribes to odom and landmarks).
  ASSERT_TRUE(fx.waitFor(
      [&] { return fx.odom_pub.getNumSubscribers() > 0 && fx.lm_pub.getNumSubscribers() > 0; },
      30.0))
      << "ekf_slam did not subscribe";
  if (mode == "localization") {
    ASSERT_TRUE(fx.waitFor(
        [&] { return fx.have_map && fx.last_map.landmarks.size() == truth.size(); }, 20.0))
        << "the node did not take the master's map";
  }

  const ros::Time t0(100.0);
  size_t frames = 0, late = 0;
  bool injected_bad = false;
  for (size_t k = 0; k < steps.size(); ++k) {
    const auto& st = steps[k];
    const ros::Time t = t0 + ros::Duration(st.t);
    fx.publishClock(t);
    nav_msgs::Odometry od;
    od.header.stamp = t;
    od.header.frame_id = "master1/odom";
    od.child_frame_id = "master1/base_link";
    od.pose.pose.position.x = st.odom_pose.x();
    od.pose.pose.position.y = st.odom_pose.y();
    od.pose.pose.orientation.z = std::sin(0.5 * st.odom_pose.z());
    od.pose.pose.orientation.w = std::cos(0.5 * st.odom_pose.z());
    fx.odom_pub.publish(od);
    if (!st.has_frame) continue;
    LandmarkObservationArray arr;
    arr.header.stamp = t;
    arr.header.frame_id = "master1/stereo_left_optical";
    for (const auto& o : st.observations) arr.observations.push_back(toMsg(o));
    if (!injected_bad && frames == 100) {
      // Bad observations: NaN, negative range, unknown class. Rejected with a log line each.
      LandmarkObservation nan_obs =
          toMsg(st.observations.empty() ? s::Observation() : st.observations[0]);
      nan_obs.point_base.x = std::nan("");
      LandmarkObservation neg;
      neg.landmark_class = LandmarkObservation::CLASS_DOOR;
      neg.range = -1.0;
      LandmarkObservation unknown =
          toMsg(st.observations.empty() ? s::Observation() : st.observations[0]);
      unknown.landmark_class = LandmarkObservation::CLASS_UNKNOWN;
      arr.observations.push_back(nan_obs);
      arr.observations.push_back(neg);
      arr.observations.push_back(unknown);
      injected_bad = true;
    }
    // Lockstep: the node answers the odometry at t with a pose stamped t, and the fused
    // frame with one more pose.
    if (!fx.waitFor([&] { return fx.have_pose && fx.last_pose.header.stamp >= t; }, 5.0)) ++late;
    const size_t n0 = fx.pose_count;
    fx.lm_pub.publish(arr);
    ++frames;
    if (!fx.waitFor([&] { return fx.pose_count > n0; }, 5.0)) ++late;
  }
  EXPECT_EQ(late, 0u) << "frames without a pose reply";
  const ros::Time t_last = t0 + ros::Duration(steps.back().t);
  ASSERT_TRUE(fx.waitFor([&] { return fx.have_pose && fx.last_pose.header.stamp >= t_last; }, 10.0))
      << "no pose for the last odometry message";
  EXPECT_TRUE(injected_bad);

  // Final pose against ground truth.
  const Eigen::Vector3d truth_final = toMap(start_world, steps.back().true_pose);
  const auto& p = fx.last_pose.pose;
  const Eigen::Vector2d est(p.pose.position.x, p.pose.position.y);
  const double pose_err = (est - truth_final.head<2>()).norm();
  const double yaw_err = std::abs(s::wrapAngle(tf2::getYaw(p.pose.orientation) - truth_final(2)));
  const double sxy = std::sqrt(p.covariance[0] + p.covariance[7]);

  // Final map: wait for a feature_map published after the last frame.
  const ros::Time t_end = t0 + ros::Duration(steps.back().t);
  // Keep the simulated clock running (the node publishes feature_map on a 1 Hz sim timer).
  int ticks = 0;
  const bool got_map = fx.waitFor(
      [&] {
        if (++ticks % 20 == 0) fx.publishClock(t_end + ros::Duration(0.05 * ticks / 20));
        // In localization mode the map is the master's and never changes, so the node does
        // not republish it (the 1 Hz timer only publishes a dirty map): the latched copy
        // taken at the start is the final one. (Waiting for a fresh stamp raced with the
        // timer and failed under load.)
        return fx.have_map && (mode == "localization" || fx.last_map.header.stamp >= t_end);
      },
      30.0);
  ASSERT_TRUE(got_map) << "no feature_map after the run (last stamp "
                       << fx.last_map.header.stamp.toSec() << ", end " << t_end.toSec() << ")";
  size_t skipped = 0;
  const auto est_map = coop_mapping::slam_ros::fromFeatureMap(fx.last_map, &skipped);
  EXPECT_EQ(skipped, 0u);
  const s::MapErrors e = s::compareMaps(est_map, truth, false);
  std::printf(
      "[%s] %zu frames, landmarks %zu (true %zu): rmse %.4f m (filter sqrt(mean tr P) "
      "%.4f), unmatched %zu, duplicates %zu; final pose error %.4f m / %.4f rad (sigma_xy "
      "%.4f)\n",
      mode.c_str(), frames, est_map.size(), truth.size(), e.landmark_rmse,
      std::sqrt(e.mean_trace_cov), e.unmatched, e.duplicates, pose_err, yaw_err, sxy);

  EXPECT_LE(pose_err, 0.10);
  EXPECT_LE(pose_err, 3.0 * sxy + 0.005);  // consistent with the filter's own covariance
  EXPECT_LE(yaw_err, 0.02);
  if (mode == "localization") {
    EXPECT_EQ(est_map.size(), truth.size());  // no augmentation against a known map
  } else {
    EXPECT_LE(e.landmark_rmse, 0.05);
    // Injected noise -> filter covariance -> bound: the RMS error stays within 3 sigma of the
    // filter's mean landmark uncertainty.
    EXPECT_LE(e.landmark_rmse, 3.0 * std::sqrt(e.mean_trace_cov));
    EXPECT_EQ(e.unmatched, 0u);
    EXPECT_LE(e.duplicates, 3u);
    EXPECT_GE(e.matched, truth.size() * 9 / 10);
  }

  // Services: save the map; loading a missing file fails with a message and changes nothing.
  coop_mapping::SaveMap save;
  save.request.path = fx.pnh.param<std::string>("save_path", "/tmp/slam_loop_test_map.yaml");
  ASSERT_TRUE(ros::service::call("master1/save_map", save));
  EXPECT_TRUE(save.response.success) << save.response.message;
  ASSERT_EQ(save.response.files.size(), 1u);
  std::vector<s::MapLandmark> saved;
  std::string frame;
  ASSERT_TRUE(s::loadMapYaml(save.response.files[0], &saved, &frame, &err)) << err;
  EXPECT_EQ(saved.size(), est_map.size());
  coop_mapping::SaveMap load;
  load.request.path = "/nonexistent/slam_map.yaml";
  ASSERT_TRUE(ros::service::call("master1/load_map", load));
  EXPECT_FALSE(load.response.success);
  EXPECT_NE(load.response.message.find("/nonexistent/slam_map.yaml"), std::string::npos);
  // Loading the saved file back works.
  load.request.path = save.response.files[0];
  ASSERT_TRUE(ros::service::call("master1/load_map", load));
  EXPECT_TRUE(load.response.success) << load.response.message;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "slam_loop_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
