// rostest: positions and maps master1 -> slave1 (and a 48,000-point cloud slave1 -> master1)
// through the real coordinator node; exactly once and in order; invalid data refused with a
// reason; unregistered senders refused.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <mutex>

#include "coop_mapping/ros/coordinator_client.h"

using coop_mapping::CoordinatorClient;
namespace p = coop_mapping::protocol;

#include "coop_test/ros_wait.h"

namespace {
template <typename Pred>
bool waitFor(Pred pred, double seconds) {
  return coop_test::waitForAsync(pred, seconds);
}

coop_mapping::ScanResult makeScan(size_t points) {
  coop_mapping::ScanResult s;
  s.task_id = 7;
  s.slave = "slave1";
  s.scan_pose.position.x = 1.5;
  s.scan_pose.orientation.w = 1.0;
  s.cloud.header.frame_id = "slave1/rosi";
  sensor_msgs::PointCloud2Modifier mod(s.cloud);
  mod.setPointCloud2Fields(
      4, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
      sensor_msgs::PointField::FLOAT32, "intensity", 1, sensor_msgs::PointField::FLOAT32);
  mod.resize(points);
  sensor_msgs::PointCloud2Iterator<float> x(s.cloud, "x"), y(s.cloud, "y"), z(s.cloud, "z"),
      in(s.cloud, "intensity");
  for (size_t i = 0; i < points; ++i, ++x, ++y, ++z, ++in) {
    *x = static_cast<float>(std::cos(i * 0.001) * (2.0 + i % 7));
    *y = static_cast<float>(std::sin(i * 0.001) * (2.0 + i % 5));
    *z = static_cast<float>((i % 300) * 0.01);
    *in = static_cast<float>(i % 255);
  }
  return s;
}

struct Robot {
  explicit Robot(const std::string& name) : client(ros::NodeHandle(), name, "/team1") {
    client.onPosition(
        [this](const std::string& src, p::PositionId id, const coop_mapping::Position& pos) {
          std::lock_guard<std::mutex> l(mu);
          positions.push_back({src, id, pos});
        });
    client.onScan([this](const std::string& src, const coop_mapping::ScanResult& s) {
      std::lock_guard<std::mutex> l(mu);
      scans.push_back(s);
      scan_from = src;
    });
    client.onGrid([this](const std::string&, const nav_msgs::OccupancyGrid& g) {
      std::lock_guard<std::mutex> l(mu);
      grids.push_back(g);
    });
    client.onEdgeMap([this](const std::string&, const coop_mapping::EdgeMap& e) {
      std::lock_guard<std::mutex> l(mu);
      edges.push_back(e);
    });
    client.onFeatureMap([this](const std::string&, const coop_mapping::FeatureMap& f) {
      std::lock_guard<std::mutex> l(mu);
      features.push_back(f);
    });
    client.onDeliveryFailed([this](const std::string& dst, uint64_t seq, const std::string& why) {
      std::lock_guard<std::mutex> l(mu);
      failures.push_back(dst + "#" + std::to_string(seq) + ": " + why);
    });
  }
  size_t count(size_t (Robot::*f)() const) const { return (this->*f)(); }
  size_t nPositions() const {
    std::lock_guard<std::mutex> l(mu);
    return positions.size();
  }
  size_t nFailures() const {
    std::lock_guard<std::mutex> l(mu);
    return failures.size();
  }
  struct Pos {
    std::string source;
    p::PositionId id;
    coop_mapping::Position pos;
  };
  CoordinatorClient client;
  mutable std::mutex mu;
  std::vector<Pos> positions;
  std::vector<coop_mapping::ScanResult> scans;
  std::string scan_from;
  std::vector<nav_msgs::OccupancyGrid> grids;
  std::vector<coop_mapping::EdgeMap> edges;
  std::vector<coop_mapping::FeatureMap> features;
  std::vector<std::string> failures;
};

class Transfer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    master = new Robot("master1");
    slave = new Robot("slave1");
    // Both clients answer the responder's VERIFY: wait until it reports them up.
    ASSERT_TRUE(waitFor(
        [] { return master->client.isUp("master1") && master->client.isUp("slave1"); }, 20.0))
        << "team_status never showed master1 and slave1 up";
  }
  static Robot* master;
  static Robot* slave;
};
Robot* Transfer::master = nullptr;
Robot* Transfer::slave = nullptr;
}  // namespace

TEST_F(Transfer, PositionsArriveOnceInOrder) {
  const size_t before = slave->nPositions();
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    coop_mapping::Position pos;
    pos.pose.x = i;
    pos.pose.y = -0.5 * i;
    pos.pose.theta = 0.25;
    if (i == 0) {
      coop_mapping::Task t;
      t.id = 42;
      t.place.x = 3.0;
      pos.tasks.push_back(t);
    }
    std::string err;
    ASSERT_TRUE(master->client.sendPosition("slave1", p::PositionId::SLAVE_DESTINATION, pos, &err))
        << err;
  }
  ASSERT_TRUE(waitFor([&] { return slave->nPositions() >= before + n; }, 20.0))
      << "got " << slave->nPositions() - before << " of " << n;
  ros::WallDuration(0.3).sleep();  // nothing more (no duplicates) may arrive
  std::lock_guard<std::mutex> l(slave->mu);
  ASSERT_EQ(slave->positions.size(), before + n);
  for (int i = 0; i < n; ++i) {
    const auto& got = slave->positions[before + i];
    EXPECT_EQ(got.source, "master1");
    EXPECT_EQ(got.id, p::PositionId::SLAVE_DESTINATION);
    ASSERT_DOUBLE_EQ(got.pos.pose.x, i) << "out of order at " << i;
    EXPECT_DOUBLE_EQ(got.pos.pose.y, -0.5 * i);
  }
  ASSERT_EQ(slave->positions[before].pos.tasks.size(), 1u);
  EXPECT_EQ(slave->positions[before].pos.tasks[0].id, 42u);
}

TEST_F(Transfer, RangeImageOf48kPoints) {
  const coop_mapping::ScanResult scan = makeScan(48000);
  std::string err;
  ASSERT_TRUE(slave->client.sendScan("master1", scan, &err)) << err;
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> l(master->mu);
        return !master->scans.empty();
      },
      20.0));
  std::lock_guard<std::mutex> l(master->mu);
  ASSERT_EQ(master->scans.size(), 1u);
  EXPECT_EQ(master->scan_from, "slave1");
  const auto& got = master->scans[0];
  EXPECT_EQ(got.cloud.width * got.cloud.height, 48000u);
  EXPECT_EQ(got.cloud.data, scan.cloud.data);  // byte-identical after chunking
  EXPECT_EQ(got.task_id, 7u);
  EXPECT_DOUBLE_EQ(got.scan_pose.position.x, 1.5);
}

TEST_F(Transfer, GridEdgeAndFeatureMaps) {
  nav_msgs::OccupancyGrid g;
  g.info.width = 200;
  g.info.height = 100;
  g.info.resolution = 0.05f;
  g.info.origin.orientation.w = 1.0;
  g.data.assign(200 * 100, -1);
  for (size_t i = 0; i < g.data.size(); i += 3) g.data[i] = 100;
  coop_mapping::EdgeMap e;
  e.resolution = 0.05f;
  e.scan_pose.x = 1.0;
  e.sensor_range = 8.0f;
  geometry_msgs::Point32 pt;
  pt.x = 2.0f;
  e.obstacles.push_back(pt);
  coop_mapping::FeatureMap f;
  coop_mapping::Landmark lm;
  lm.id = 3;
  lm.position.x = 4.0;
  f.landmarks.push_back(lm);
  std::string err;
  ASSERT_TRUE(master->client.sendFeatureMap("slave1", f, &err)) << err;
  ASSERT_TRUE(master->client.sendGrid("slave1", g, &err)) << err;
  ASSERT_TRUE(master->client.sendEdgeMap("slave1", e, &err)) << err;
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> l(slave->mu);
        return !slave->grids.empty() && !slave->edges.empty() && !slave->features.empty();
      },
      20.0));
  std::lock_guard<std::mutex> l(slave->mu);
  EXPECT_EQ(slave->grids[0].data, g.data);
  EXPECT_EQ(slave->edges[0].obstacles.size(), 1u);
  EXPECT_EQ(slave->features[0].landmarks[0].id, 3u);
}

TEST_F(Transfer, BadInputIsRefusedWithAReason) {
  std::string err;
  coop_mapping::Position bad;
  bad.pose.x = std::nan("");
  EXPECT_FALSE(master->client.sendPosition("slave1", p::PositionId::ACTUAL, bad, &err));
  EXPECT_NE(err.find("NaN"), std::string::npos) << err;

  coop_mapping::ScanResult cloud = makeScan(100);
  cloud.cloud.data.resize(cloud.cloud.data.size() - 5);
  EXPECT_FALSE(slave->client.sendScan("master1", cloud, &err));
  EXPECT_NE(err.find("malformed point cloud"), std::string::npos) << err;

  // Unknown destination: the responder's R_VERIFY names it, reported as a failure.
  const size_t before = master->nFailures();
  coop_mapping::Position ok;
  EXPECT_TRUE(master->client.sendPosition("nobody", p::PositionId::ACTUAL, ok, &err)) << err;
  ASSERT_TRUE(waitFor([&] { return master->nFailures() > before; }, 10.0));
  {
    std::lock_guard<std::mutex> l(master->mu);
    EXPECT_NE(master->failures.back().find("unknown destination 'nobody'"), std::string::npos)
        << master->failures.back();
  }
  // A robot that is not a registered member may not send.
  Robot stranger("intruder");
  EXPECT_TRUE(stranger.client.sendPosition("slave1", p::PositionId::ACTUAL, ok, &err));
  ASSERT_TRUE(waitFor([&] { return stranger.nFailures() > 0; }, 10.0));
  {
    std::lock_guard<std::mutex> l(stranger.mu);
    EXPECT_NE(stranger.failures[0].find("not a registered member of team1"), std::string::npos)
        << stranger.failures[0];
  }
  // Traffic still flows afterwards.
  const size_t got = slave->nPositions();
  EXPECT_TRUE(master->client.sendPosition("slave1", p::PositionId::ACTUAL, ok, &err)) << err;
  EXPECT_TRUE(waitFor([&] { return slave->nPositions() == got + 1; }, 10.0));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "coordinator_transfer_test");
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}
