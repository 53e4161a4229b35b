// rostest node playing master1 for one slave (robot_slave.launch: odete_sim with noisy
// odometry, RoSi, ekf_slam in localization-only mode, slave_agent) in lab_20x20 (thesis
// 3.5.2, 4.3.3): sends the command packet (task list, the world's doors and extinguishers as
// the feature-based map, the floor plan as the grid) and compares, at every scan place, the
// scanning pose the slave reports (the EKF pose corrected by the scan's own RoSi features)
// and the pure-odometry pose (known start + odom) with the ground truth
// (ground_truth/pose, evaluation only). Asserts: every place scanned; the EKF error mean
// below ~max_mean_error and below the odometry's. Bad input on the way: an empty feature map
// first (odometry only until the real one), a feature map in another frame, a NaN initial
// pose (one WARN each, the nodes keep running); a NaN landmark is refused by the sender.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <Eigen/Geometry>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>

#include "allocation_world_grid.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/ros/coordinator_client.h"
#include "coop_mapping/sim/world.h"
#include "coop_mapping/slam/loop_simulation.h"

using namespace coop_mapping;

namespace {

struct Stamped {
  ros::Time t;
  Eigen::Vector3d p;  // x, y, yaw
};

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

Eigen::Vector3d compose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::cos(a(2)), s = std::sin(a(2));
  return {a(0) + c * b(0) - s * b(1), a(1) + s * b(0) + c * b(1), wrap(a(2) + b(2))};
}

/// Latest sample at or before t (the robot stands still while it scans).
bool at(const std::deque<Stamped>& h, const ros::Time& t, Eigen::Vector3d* p) {
  const Stamped* best = nullptr;
  for (const auto& s : h)
    if (s.t <= t) best = &s;
  if (!best) return false;
  *p = best->p;
  return true;
}

}  // namespace

TEST(SlaveAgentLocalization, EkfBeatsOdometryAtTheScanPlaces) {
  ros::NodeHandle nh, pnh("~");
  std::string slave, world_name, world_file, urdf;
  pnh.param<std::string>("slave", slave, "slave1");
  pnh.param<std::string>("world", world_name, "lab_20x20");
  pnh.param<std::string>("world_file", world_file, "");
  pnh.param<std::string>("urdf", urdf, "");
  double timeout = 600.0, max_mean_error = 0.15, map_sigma = 0.05;
  pnh.param("timeout", timeout, timeout);
  pnh.param("max_mean_error", max_mean_error, max_mean_error);
  pnh.param("map_sigma", map_sigma, map_sigma);
  std::vector<double> places;
  pnh.param("places", places, std::vector<double>{});
  ASSERT_GE(places.size(), 2u);
  ASSERT_EQ(places.size() % 2, 0u);

  std::string err;
  const auto world = sim::World::load(world_name, &err);
  ASSERT_TRUE(world.has_value()) << err;
  const auto anchor = world->startPose("master1");
  ASSERT_TRUE(anchor.has_value());
  const auto model = RobotModel::fromFile(urdf, &err);
  ASSERT_TRUE(model.has_value()) << err;
  const auto rosi_mount = model->mount("rosi");
  ASSERT_TRUE(rosi_mount.has_value());

  // The master's feature-based map: the world's doors (+ top corners) and extinguishers in
  // the map frame (world rotated/translated so that master1's start is the origin).
  std::vector<slam::MapLandmark> lms;
  Eigen::Vector3d unused;
  ASSERT_TRUE(slam::loadWorldLandmarks(world_file, "", &lms, &unused, &err)) << err;
  FeatureMap fb;
  fb.header.frame_id = "map";
  const double ca = std::cos(anchor->theta), sa = std::sin(anchor->theta);
  for (const auto& l : lms) {
    Landmark m;
    m.id = l.id;
    m.landmark_class = l.landmark_class;
    const double dx = l.position.x() - anchor->x, dy = l.position.y() - anchor->y;
    m.position.x = ca * dx + sa * dy;
    m.position.y = -sa * dx + ca * dy;
    m.position.z = l.position.z();
    m.covariance[0] = m.covariance[4] = m.covariance[8] = map_sigma * map_sigma;
    m.times_observed = 10;
    fb.landmarks.push_back(m);
  }

  std::mutex mu;
  std::deque<Stamped> gt, odom;
  std::optional<Eigen::Vector3d> start;
  std::vector<ScanResult> scans;
  std::map<uint32_t, std::string> done;
  std::map<ros::Time, double> sigma_at;  // EKF frame pose: largest position std dev (m)
  bool have_position = false;
  auto gt_sub = nh.subscribe<geometry_msgs::PoseStamped>(
      "/" + slave + "/ground_truth/pose", 50, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mu);
        gt.push_back({m->header.stamp,
                      {m->pose.position.x, m->pose.position.y, yawOf(m->pose.orientation)}});
        if (gt.size() > 20000) gt.pop_front();
      });
  auto odom_sub = nh.subscribe<nav_msgs::Odometry>(
      "/" + slave + "/odom", 100, [&](const nav_msgs::Odometry::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mu);
        odom.push_back(
            {m->header.stamp,
             {m->pose.pose.position.x, m->pose.pose.position.y, yawOf(m->pose.pose.orientation)}});
        if (odom.size() > 50000) odom.pop_front();
      });
  auto init_sub = nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      "/" + slave + "/initialpose", 2,
      [&](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mu);
        const auto& p = m->pose.pose;
        if (!start && std::isfinite(p.position.x))
          start = Eigen::Vector3d(p.position.x, p.position.y, yawOf(p.orientation));
      });
  auto frame_sub = nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      "/" + slave + "/slam/frame_pose", 20,
      [&](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
        const auto& c = m->pose.covariance;
        const double a = c[0], b = c[1], d = c[7];
        const double lmax = 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + b * b);
        std::lock_guard<std::mutex> l(mu);
        sigma_at[m->header.stamp] = std::sqrt(std::max(0.0, lmax));
      });
  CoordinatorClient client(nh, "master1", "/team1");
  client.onScan([&](const std::string&, const ScanResult& s) {
    std::lock_guard<std::mutex> l(mu);
    scans.push_back(s);
  });
  client.onPosition([&](const std::string& src, protocol::PositionId id, const Position& p) {
    std::lock_guard<std::mutex> l(mu);
    if (id == protocol::PositionId::ACTUAL) have_position = true;
    if (id == protocol::PositionId::MASTER_DESTINATION)
      for (const auto& t : p.tasks)
        if (t.state == Task::STATE_DONE) done[t.id] = src;
  });
  ros::AsyncSpinner spinner(2);
  spinner.start();

  const ros::WallTime wall0 = ros::WallTime::now();
  while (ros::ok()) {
    {
      std::lock_guard<std::mutex> l(mu);
      if (have_position && start) break;
    }
    ASSERT_LT((ros::WallTime::now() - wall0).toSec(), 90.0)
        << "the slave never reported a position or no initialpose";
    ros::WallDuration(0.05).sleep();
  }

  // Bad input: a NaN initial pose (ekf_slam and slave_agent refuse it, one WARN each).
  {
    // Published on the real topic by a second, non-latched publisher.
    auto pub =
        nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("/" + slave + "/initialpose", 1);
    const ros::WallTime w0 = ros::WallTime::now();
    while (pub.getNumSubscribers() < 3 && (ros::WallTime::now() - w0).toSec() < 10.0)
      ros::WallDuration(0.05).sleep();
    geometry_msgs::PoseWithCovarianceStamped nan;
    nan.header.frame_id = "map";
    nan.pose.pose.position.x = std::nan("");
    nan.pose.pose.orientation.w = 1.0;
    pub.publish(nan);
    ros::WallDuration(0.5).sleep();
  }

  std::vector<Task> tasks;
  for (size_t k = 0; k < places.size() / 2; ++k) {
    Task t;
    t.id = static_cast<uint32_t>(20 + k);
    t.place.x = places[2 * k];
    t.place.y = places[2 * k + 1];
    t.group = static_cast<uint32_t>(k);
    t.detection_time = ros::Time(1.0 + k);
    t.master = "master1";
    t.assigned_slave = slave;  // the master's list for this one slave
    tasks.push_back(t);
  }
  Position command;
  command.header.frame_id = "map";
  command.tasks = tasks;
  // Bad input the sender refuses: a NaN landmark.
  {
    FeatureMap nan_map = fb;
    nan_map.landmarks.front().position.y = std::nan("");
    EXPECT_FALSE(client.sendFeatureMap(slave, nan_map, &err));
    EXPECT_NE(err.find("NaN"), std::string::npos) << err;
  }
  FeatureMap other_frame = fb;
  other_frame.header.frame_id = "master2/odom";
  ASSERT_TRUE(client.sendPosition(slave, protocol::PositionId::SLAVE_DESTINATION, command, &err))
      << err;
  ASSERT_TRUE(client.sendFeatureMap(slave, FeatureMap(), &err)) << err;  // empty: odometry only
  ASSERT_TRUE(client.sendFeatureMap(slave, other_frame, &err)) << err;   // refused by the slave
  ASSERT_TRUE(client.sendFeatureMap(slave, fb, &err)) << err;
  const auto grid = allocation_test::worldGrid(*world, anchor->x, anchor->y, 0.1);
  ASSERT_TRUE(client.sendGrid(slave, grid, &err)) << err;

  const ros::Time t0 = ros::Time::now();
  while (ros::ok() && (ros::Time::now() - t0).toSec() < timeout) {
    {
      std::lock_guard<std::mutex> l(mu);
      if (done.size() >= tasks.size() && scans.size() >= tasks.size()) break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> l(mu);
  ASSERT_EQ(scans.size(), tasks.size()) << "not every place was scanned";
  ASSERT_EQ(done.size(), tasks.size());

  // Errors at the scan places (the sensor poses reduced to the base).
  const Eigen::Isometry3d mount_inv = rosi_mount->inverse();
  double sum_ekf = 0, sum_odo = 0, max_ekf = 0;
  for (const auto& s : scans) {
    Eigen::Isometry3d sensor = Eigen::Isometry3d::Identity();
    sensor.translation() =
        Eigen::Vector3d(s.scan_pose.position.x, s.scan_pose.position.y, s.scan_pose.position.z);
    const auto& q = s.scan_pose.orientation;
    sensor.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    const Eigen::Isometry3d base = sensor * mount_inv;
    const Eigen::Vector3d ekf(base.translation().x(), base.translation().y(),
                              std::atan2(base.linear()(1, 0), base.linear()(0, 0)));
    Eigen::Vector3d truth, od;
    ASSERT_TRUE(at(gt, s.header.stamp, &truth)) << "no ground truth at the scan of " << s.task_id;
    ASSERT_TRUE(at(odom, s.header.stamp, &od)) << "no odometry at the scan of " << s.task_id;
    const Eigen::Vector3d odo = compose(*start, od);
    const double e_ekf = (ekf.head<2>() - truth.head<2>()).norm();
    const double e_odo = (odo.head<2>() - truth.head<2>()).norm();
    ASSERT_TRUE(sigma_at.count(s.header.stamp))
        << "the scan pose of task " << s.task_id << " is not an EKF frame pose";
    const double sigma = sigma_at[s.header.stamp];
    ROS_INFO(
        "test: task %u at (%.2f, %.2f): EKF error %.3f m / %.1f deg (EKF sigma %.3f m), "
        "odometry %.3f m / %.1f deg",
        s.task_id, truth(0), truth(1), e_ekf, std::fabs(wrap(ekf(2) - truth(2))) * 180 / M_PI,
        sigma, e_odo, std::fabs(wrap(odo(2) - truth(2))) * 180 / M_PI);
    // Consistency: within 3 sigma of the filter's own position uncertainty, plus the RoSi
    // feature point's error (map_sigma: the door centre from a partial view of the leaf).
    EXPECT_LE(e_ekf, 3.0 * sigma + map_sigma) << "task " << s.task_id;
    sum_ekf += e_ekf;
    sum_odo += e_odo;
    max_ekf = std::max(max_ekf, e_ekf);
  }
  const double mean_ekf = sum_ekf / scans.size(), mean_odo = sum_odo / scans.size();
  ROS_INFO("test: %zu scans, mean position error EKF %.3f m (max %.3f), odometry %.3f m",
           scans.size(), mean_ekf, max_ekf, mean_odo);
  EXPECT_LE(mean_ekf, max_mean_error);
  EXPECT_LT(mean_ekf, mean_odo) << "the EKF did not improve on odometry";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "slave_agent_localization_test");
  return RUN_ALL_TESTS();
}
