// rostest of rosi_capture: a scan of a known scene is assembled, published with its scanning
// pose from tf, its doors found at their true places and the red bin not; the master's
// beacons give its pose; malformed lines, a stalled scanner and wrong camera images are
// reported as such and never published as a complete scan. In replay mode the node assembles
// the same lines into the same scan once the driver's scan_finished comes, and refuses requests.
#include <coop_mapping/LandmarkObservationArray.h>
#include <coop_mapping/RobotPoseDetection.h>
#include <coop_mapping/RosiScanStatus.h>
#include <coop_mapping/ScanResult.h>
#include <coop_mapping/StartScan.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/UInt32.h>
#include <visualization_msgs/Marker.h>

#include <cmath>
#include <string>
#include <vector>

#include "rosi_test_scene.h"

namespace {

struct Listener {
  std::vector<coop_mapping::ScanResult> done;
  std::vector<coop_mapping::RosiScanStatus> status;
  std::vector<coop_mapping::LandmarkObservationArray> features;
  std::vector<coop_mapping::RobotPoseDetection> master;
  std::vector<visualization_msgs::Marker> mesh;
  ros::Subscriber s1, s2, s3, s4, s5;
  explicit Listener(ros::NodeHandle& nh) {
    s1 = nh.subscribe<coop_mapping::ScanResult>("slave1/rosi/scan_done", 5,
                                                [this](const auto& m) { done.push_back(*m); });
    s2 = nh.subscribe<coop_mapping::RosiScanStatus>(
        "slave1/rosi/scan_status", 5, [this](const auto& m) { status.push_back(*m); });
    s3 = nh.subscribe<coop_mapping::LandmarkObservationArray>(
        "slave1/rosi/features", 5, [this](const auto& m) { features.push_back(*m); });
    s4 = nh.subscribe<coop_mapping::RobotPoseDetection>(
        "slave1/rosi/master_pose", 5, [this](const auto& m) { master.push_back(*m); });
    s5 = nh.subscribe<visualization_msgs::Marker>("slave1/rosi/mesh", 5,
                                                  [this](const auto& m) { mesh.push_back(*m); });
  }
  void clear() { done.clear(), status.clear(), features.clear(), master.clear(), mesh.clear(); }
};

// Waits (wall time) for a status of `task`; returns its index or -1.
int waitStatus(Listener& l, uint32_t task, double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    for (size_t k = 0; k < l.status.size(); ++k)
      if (l.status[k].task_id == task) return static_cast<int>(k);
    ros::WallDuration(0.02).sleep();
  }
  return -1;
}

coop_mapping::StartScan::Response scan(ros::NodeHandle& nh, uint32_t task, double duration) {
  auto client = nh.serviceClient<coop_mapping::StartScan>("slave1/rosi/scan");
  EXPECT_TRUE(client.waitForExistence(ros::Duration(20.0)));
  coop_mapping::StartScan srv;
  srv.request.task_id = task;
  srv.request.duration = duration;
  EXPECT_TRUE(client.call(srv));
  return srv.response;
}

void settle(Listener& l, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::WallTime::now() < end) {
    ros::spinOnce();
    ros::WallDuration(0.02).sleep();
  }
}

// The first request of a test: rosi_capture refuses scans ("not ready") until the scanner's
// line topic is connected, which takes a variable time on a loaded machine; ask again until then.
coop_mapping::StartScan::Response scanWhenReady(ros::NodeHandle& nh, Listener& l, uint32_t task,
                                                double duration) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(30.0);
  coop_mapping::StartScan::Response res = scan(nh, task, duration);
  while (!res.accepted && res.message.find("not ready") != std::string::npos &&
         ros::WallTime::now() < end) {
    settle(l, 0.2);
    res = scan(nh, task, duration);
  }
  return res;
}

}  // namespace

TEST(RosiCapture, ScanIsAssembledAndItsDoorsFound) {
  ros::NodeHandle nh;
  Listener l(nh);
  settle(l, 1.5);  // camera image + info, tf
  const auto res = scanWhenReady(nh, l, 42, 0.0);
  ASSERT_TRUE(res.accepted) << res.message;
  const int k = waitStatus(l, 42, 30.0);
  ASSERT_GE(k, 0) << "no scan status for task 42";
  settle(l, 0.5);
  const auto& st = l.status[k];
  EXPECT_TRUE(st.complete) << st.message;
  EXPECT_EQ(st.lines_received, 120u);
  EXPECT_EQ(st.lines_rejected, 0u);

  // The range image: 120 lines x 401 points in a closed room, x, y, z, intensity, rgb.
  ASSERT_EQ(l.done.size(), 1u);
  const auto& done = l.done[0];
  EXPECT_EQ(done.task_id, 42u);
  EXPECT_EQ(done.slave, "slave1");
  EXPECT_EQ(done.cloud.header.frame_id, "slave1/rosi");
  EXPECT_EQ(done.cloud.width * done.cloud.height, 120u * 401u);
  // The image layout for map_fusion's scan-order mesh: every cell of the closed room returns.
  EXPECT_EQ(done.image_width, 401u);
  EXPECT_EQ(done.image_height, 120u);
  ASSERT_EQ(done.image_mask.size(), (120u * 401u + 7) / 8);
  size_t cells = 0;
  for (uint8_t b : done.image_mask) cells += static_cast<size_t>(__builtin_popcount(b));
  EXPECT_EQ(cells, static_cast<size_t>(done.cloud.width) * done.cloud.height);
  std::vector<std::string> fields;
  for (const auto& f : done.cloud.fields) fields.push_back(f.name);
  EXPECT_EQ(fields, (std::vector<std::string>{"x", "y", "z", "intensity", "rgb"}));
  // Scanning pose from tf: map -> slave1/base_link (1, 2, yaw 0.3) then base -> rosi (0.2, 0, 0.8).
  EXPECT_NEAR(done.scan_pose.position.x, 1.0 + 0.2 * std::cos(0.3), 1e-6);
  EXPECT_NEAR(done.scan_pose.position.y, 2.0 + 0.2 * std::sin(0.3), 1e-6);
  EXPECT_NEAR(done.scan_pose.position.z, 0.8, 1e-6);
  EXPECT_NEAR(2.0 * std::atan2(done.scan_pose.orientation.z, done.scan_pose.orientation.w), 0.3,
              1e-6);

  // Both doors at their true places (leaf centres), no extinguisher from the red bin.
  ASSERT_EQ(l.features.size(), 1u);
  const auto& obs = l.features[0];
  EXPECT_EQ(obs.header.frame_id, "slave1/rosi");
  int a = 0, b = 0;
  for (const auto& o : obs.observations) {
    EXPECT_EQ(o.landmark_class, coop_mapping::LandmarkObservation::CLASS_DOOR);
    const Eigen::Vector3d p(o.point.x, o.point.y, o.point.z);
    if ((p - rosi_test::kDoorA).norm() < 0.05) ++a;
    if ((p - rosi_test::kDoorB).norm() < 0.05) ++b;
    EXPECT_NEAR(o.point_base.x, o.point.x + rosi_test::kRosiX, 1e-9);
    EXPECT_NEAR(o.point_base.z, o.point.z + rosi_test::kRosiZ, 1e-9);
    EXPECT_NEAR(o.width, 1.0, 0.15);
    EXPECT_NEAR(o.height, 2.0, 0.15);
  }
  EXPECT_EQ(obs.observations.size(), 2u);
  EXPECT_EQ(a, 1);
  EXPECT_EQ(b, 1);

  // The master from its beacons, in the slave's base frame.
  ASSERT_EQ(l.master.size(), 1u);
  EXPECT_EQ(l.master[0].header.frame_id, "slave1/base_link");
  EXPECT_NEAR(l.master[0].pose.x, rosi_test::kMasterX, 0.02);
  EXPECT_NEAR(l.master[0].pose.y, rosi_test::kMasterY, 0.02);
  EXPECT_NEAR(l.master[0].pose.theta, rosi_test::kMasterTheta, 2.0 * M_PI / 180.0);

  // The mesh as a coloured triangle list.
  ASSERT_EQ(l.mesh.size(), 1u);
  EXPECT_EQ(l.mesh[0].type, visualization_msgs::Marker::TRIANGLE_LIST);
  EXPECT_GT(l.mesh[0].points.size(), 3u * 80000u);
  EXPECT_EQ(l.mesh[0].points.size() % 3, 0u);
  EXPECT_EQ(l.mesh[0].colors.size(), l.mesh[0].points.size());
}

TEST(RosiCapture, ReplayModeAssemblesTheSameScanFromTheLines) {
  ros::NodeHandle nh;
  Listener l(nh);
  std::vector<coop_mapping::ScanResult> replayed;
  std::vector<coop_mapping::RosiScanStatus> replay_status;
  auto rs = nh.subscribe<coop_mapping::ScanResult>("replay1/rosi/scan_done", 5,
                                                   [&](const auto& m) { replayed.push_back(*m); });
  auto rst = nh.subscribe<coop_mapping::RosiScanStatus>(
      "replay1/rosi/scan_status", 5, [&](const auto& m) { replay_status.push_back(*m); });
  auto finished = nh.advertise<std_msgs::UInt32>("replay1/rosi/scan_finished", 5);
  settle(l, 1.0);
  ASSERT_GT(finished.getNumSubscribers(), 0u) << "the replay-mode node does not listen";

  // A request to the replay-mode node is refused: it has no scanner to start.
  auto replay_scan = nh.serviceClient<coop_mapping::StartScan>("replay1/rosi/scan");
  ASSERT_TRUE(replay_scan.waitForExistence(ros::Duration(20.0)));
  coop_mapping::StartScan srv;
  srv.request.task_id = 7;
  ASSERT_TRUE(replay_scan.call(srv));
  EXPECT_FALSE(srv.response.accepted);
  EXPECT_NE(srv.response.message.find("replay"), std::string::npos) << srv.response.message;

  // scan_finished for a scan it never saw: a warning, nothing published.
  std_msgs::UInt32 stray;
  stray.data = 4242;
  finished.publish(stray);
  settle(l, 0.5);
  EXPECT_TRUE(replayed.empty());

  // A live scan of 20 lines; the replay-mode node collects the same lines and publishes the
  // same scan when the driver's scan_finished comes (task id = scan id).
  const auto res = scan(nh, 43, 1.0);
  ASSERT_TRUE(res.accepted) << res.message;
  ASSERT_GE(waitStatus(l, 43, 20.0), 0);
  settle(l, 0.3);
  ASSERT_EQ(l.done.size(), 1u);
  EXPECT_TRUE(replayed.empty()) << "replay mode published before scan_finished";
  std_msgs::UInt32 fin;
  fin.data = res.scan_id;
  finished.publish(fin);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10.0);
  while (replayed.empty() && ros::WallTime::now() < end) settle(l, 0.05);
  ASSERT_EQ(replayed.size(), 1u);
  EXPECT_EQ(replayed[0].task_id, res.scan_id);
  EXPECT_EQ(replayed[0].cloud.width * replayed[0].cloud.height, 20u * 401u);
  EXPECT_EQ(replayed[0].cloud.data, l.done[0].cloud.data);
  EXPECT_NEAR(replayed[0].scan_pose.position.x, l.done[0].scan_pose.position.x, 1e-9);
  EXPECT_NEAR(replayed[0].scan_pose.position.y, l.done[0].scan_pose.position.y, 1e-9);

  // Lines lost on the way (task 900 rejects every 10th line): partial, not published.
  replayed.clear();
  replay_status.clear();
  const auto bad = scan(nh, 900, 1.0);
  ASSERT_TRUE(bad.accepted) << bad.message;
  ASSERT_GE(waitStatus(l, 900, 20.0), 0);
  settle(l, 0.3);
  fin.data = bad.scan_id;
  finished.publish(fin);
  const ros::WallTime end2 = ros::WallTime::now() + ros::WallDuration(10.0);
  auto statusOfBad = [&]() -> const coop_mapping::RosiScanStatus* {
    for (const auto& st : replay_status)
      if (st.scan_id == bad.scan_id) return &st;
    return nullptr;
  };
  while (!statusOfBad() && ros::WallTime::now() < end2) settle(l, 0.05);
  const auto* st = statusOfBad();
  ASSERT_NE(st, nullptr) << "no replay status for scan " << bad.scan_id;
  EXPECT_FALSE(st->complete) << st->message;
  EXPECT_NE(st->message.find("partial"), std::string::npos) << st->message;
  EXPECT_TRUE(replayed.empty());
  settle(l, 0.5);
}

TEST(RosiCapture, BadInputIsReportedAndNeverPublishedAsComplete) {
  ros::NodeHandle nh;
  Listener l(nh);
  settle(l, 0.5);
  // 900: every 10th line is too short -> rejected -> the scan is partial.
  // 901: the scanner stalls after half the lines -> partial at the timeout.
  // 902: lines without rotation angle -> rejected -> partial.
  for (uint32_t task : {900u, 901u, 902u}) {
    l.clear();
    const auto res = scan(nh, task, 1.0);  // 20 lines
    ASSERT_TRUE(res.accepted) << res.message;
    const int k = waitStatus(l, task, 20.0);
    ASSERT_GE(k, 0) << "no status for task " << task;
    settle(l, 0.3);
    const auto& st = l.status[k];
    EXPECT_FALSE(st.complete) << task;
    EXPECT_NE(st.message.find("partial"), std::string::npos) << st.message;
    EXPECT_EQ(st.lines_expected, 20u);
    EXPECT_LT(st.lines_received, 20u);
    if (task != 901) {
      EXPECT_EQ(st.lines_rejected, 2u) << task;
    } else {
      EXPECT_EQ(st.lines_received, 10u);
    }
    EXPECT_TRUE(l.done.empty()) << "partial scan " << task << " published as complete";
    settle(l, 0.5);  // let the scanner finish its lines
  }
  // 903: camera images of the wrong size: the scan is complete but without texture/features.
  l.clear();
  const auto res = scan(nh, 903, 1.0);
  ASSERT_TRUE(res.accepted) << res.message;
  const int k = waitStatus(l, 903, 20.0);
  ASSERT_GE(k, 0);
  settle(l, 0.3);
  EXPECT_TRUE(l.status[k].complete) << l.status[k].message;
  EXPECT_NE(l.status[k].message.find("no camera image"), std::string::npos) << l.status[k].message;
  EXPECT_EQ(l.status[k].features, 0u);
  ASSERT_EQ(l.done.size(), 1u);
  EXPECT_EQ(l.done[0].task_id, 903u);

  // A request while a scan runs is refused as busy.
  l.clear();
  settle(l, 1.0);
  const auto first = scan(nh, 50, 1.0);
  ASSERT_TRUE(first.accepted);
  const auto second = scan(nh, 51, 1.0);
  EXPECT_FALSE(second.accepted);
  EXPECT_NE(second.message.find("busy"), std::string::npos) << second.message;
  EXPECT_GE(waitStatus(l, 50, 20.0), 0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rosi_capture_test");
  return RUN_ALL_TESTS();
}
