// rostest of stereo_features (issue 6): the node on odete_sim's stereo stream publishes the
// doors in view of master1 at its start pose in corridor_30x10 (ground truth from the world
// file via coop_sim), with door corners and a debug image; a second instance (namespace
// badcam) is fed by this test with bad input and then with a good synthetic pair.
#include <coop_mapping/LandmarkObservationArray.h>
#include <cv_bridge/cv_bridge.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>

#include <opencv2/imgproc.hpp>
#include <sstream>

#include "coop_mapping/features/synthetic_scene.h"
#include "coop_mapping/sim/world.h"

namespace sy = coop_mapping::features::synth;
using coop_mapping::LandmarkObservation;
using coop_mapping::LandmarkObservationArray;

namespace {

template <typename Pred>
bool waitFor(Pred pred, double wall_seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (pred()) return true;
    ros::WallDuration(0.01).sleep();
  }
  return pred();
}

}  // namespace

TEST(FeaturesStereoNode, PublishesTheDoorsInViewOfTheSimulatedMaster) {
  ros::NodeHandle nh;
  std::vector<LandmarkObservationArray> got;
  bool debug_ok = false;
  ros::Subscriber s = nh.subscribe<LandmarkObservationArray>(
      "master1/landmarks", 10,
      [&](const coop_mapping::LandmarkObservationArrayConstPtr& m) { got.push_back(*m); });
  ros::Subscriber d = nh.subscribe<sensor_msgs::Image>(
      "master1/stereo_features/debug_image", 2, [&](const sensor_msgs::ImageConstPtr& m) {
        debug_ok = m->encoding == sensor_msgs::image_encodings::BGR8 && m->width == 640 &&
                   m->height == 480;
      });
  ASSERT_TRUE(waitFor([&] { return got.size() >= 3 && debug_ok; }, 90.0))
      << "landmark arrays: " << got.size() << ", debug image: " << debug_ok;

  // Ground truth: the doors of the world seen from master1's start pose, 2-8 m ahead.
  std::string err;
  auto world = coop_mapping::sim::World::load("corridor_30x10", &err);
  ASSERT_TRUE(world) << err;
  auto start = world->startPose("master1");
  ASSERT_TRUE(start);
  std::vector<Eigen::Vector3d> expected;  // door centres in master1/base_link
  for (const auto& lm : world->landmarks()) {
    if (lm.type != coop_mapping::sim::LandmarkType::DOOR) continue;
    const Eigen::Vector3d c = lm.centre();
    const double dx = c.x() - start->x, dy = c.y() - start->y;
    const double x = std::cos(start->theta) * dx + std::sin(start->theta) * dy;
    const double y = -std::sin(start->theta) * dx + std::cos(start->theta) * dy;
    // In the camera's field of view (+-30 deg) and 2-6 m away: fully visible doors.
    if (x > 2.0 && x < 6.0 && std::fabs(std::atan2(y, x)) < 0.5) expected.emplace_back(x, y, c.z());
  }
  ASSERT_GE(expected.size(), 2u);
  const LandmarkObservationArray& last = got.back();
  EXPECT_EQ(last.header.frame_id, "master1/stereo_left_optical");
  for (const Eigen::Vector3d& e : expected) {
    double best = 1e9;
    const LandmarkObservation* hit = nullptr;
    for (const LandmarkObservation& o : last.observations) {
      if (o.landmark_class != LandmarkObservation::CLASS_DOOR) continue;
      const double dist =
          (Eigen::Vector3d(o.point_base.x, o.point_base.y, o.point_base.z) - e).norm();
      if (dist < best) {
        best = dist;
        hit = &o;
      }
    }
    std::ostringstream seen;
    for (const LandmarkObservation& o : last.observations)
      seen << " [class " << int(o.landmark_class) << " at " << o.point_base.x << ","
           << o.point_base.y << "," << o.point_base.z << "]";
    ASSERT_NE(hit, nullptr) << "no door near " << e.transpose() << "; seen:" << seen.str();
    // A door 5 m away measured from its two vertical borders: within 0.3 m.
    EXPECT_LT(best, 0.3) << "door at " << e.transpose();
    EXPECT_NEAR(hit->height, 2.0, 0.3);
    EXPECT_GT(hit->visibility, 0.2);
    EXPECT_LT(hit->visibility, 0.5);  // 2 m / ~5 m
    EXPECT_GT(hit->covariance[0], 0.0);
    EXPECT_NEAR(
        hit->range,
        std::sqrt(std::pow(hit->point_base.x - 0.2, 2) + std::pow(hit->point_base.y - 0.06, 2) +
                  std::pow(hit->point_base.z - 1.1, 2)),
        1e-6);
  }
  int corners = 0;
  for (const LandmarkObservation& o : last.observations)
    corners += o.landmark_class == LandmarkObservation::CLASS_DOOR_CORNER;
  EXPECT_GE(corners, 2);
}

TEST(FeaturesStereoNode, BadInputIsSkippedAndTheNodeKeepsRunning) {
  ros::NodeHandle nh;
  std::vector<LandmarkObservationArray> got;
  ros::Subscriber s = nh.subscribe<LandmarkObservationArray>(
      "badcam/landmarks", 10,
      [&](const coop_mapping::LandmarkObservationArrayConstPtr& m) { got.push_back(*m); });
  ros::Publisher pl = nh.advertise<sensor_msgs::Image>("badcam/stereo/left/image_raw", 2);
  ros::Publisher pr = nh.advertise<sensor_msgs::Image>("badcam/stereo/right/image_raw", 2);
  ros::Publisher il =
      nh.advertise<sensor_msgs::CameraInfo>("badcam/stereo/left/camera_info", 2, true);
  ros::Publisher ir =
      nh.advertise<sensor_msgs::CameraInfo>("badcam/stereo/right/camera_info", 2, true);
  ASSERT_TRUE(
      waitFor([&] { return pl.getNumSubscribers() > 0 && pr.getNumSubscribers() > 0; }, 30.0));

  // A good synthetic pair: a door 4 m ahead (the features' own renderer).
  const coop_mapping::features::StereoCamera cam;
  sy::Scene scene;
  scene.walls.push_back(
      {Eigen::Vector2d(4.0, -10), Eigen::Vector2d(4.0, 10), 2.8, cv::Scalar(205, 215, 220)});
  sy::Door door;
  door.centre = Eigen::Vector2d(4.0, 0.2);
  door.normal_yaw = M_PI;
  scene.doors.push_back(door);
  cv::Mat left, right;
  sy::render(scene, cam, sy::opticalPose(0, 0, 1.1, 0), &left, &right);
  uint32_t seq = 0;
  auto send = [&](const cv::Mat& l, const cv::Mat& r, const std::string& enc) {
    std_msgs::Header h;
    h.stamp = ros::Time::now() + ros::Duration(0.001 * (++seq));
    h.frame_id = "badcam/stereo_left_optical";
    pl.publish(cv_bridge::CvImage(h, enc, l).toImageMsg());
    h.frame_id = "badcam/stereo_right_optical";
    pr.publish(cv_bridge::CvImage(h, enc, r).toImageMsg());
  };
  auto noOutputFor = [&](double secs) {
    const size_t n = got.size();
    waitFor([] { return false; }, secs);
    return got.size() == n;
  };
  // 1. No camera_info yet: skipped.
  send(left, right, "bgr8");
  EXPECT_TRUE(noOutputFor(1.5));
  sensor_msgs::CameraInfo info;
  info.width = 640;
  info.height = 480;
  info.header.frame_id = "badcam/stereo_left_optical";
  info.P = {cam.fx, 0, cam.cx, 0, 0, cam.fy, cam.cy, 0, 0, 0, 1, 0};
  il.publish(info);
  info.header.frame_id = "badcam/stereo_right_optical";
  info.P[3] = -cam.fx * cam.baseline;
  ir.publish(info);
  waitFor([] { return false; }, 0.5);
  // 2. Unexpected encoding.
  cv::Mat grey_l, grey_r;
  cv::cvtColor(left, grey_l, cv::COLOR_BGR2GRAY);
  cv::cvtColor(right, grey_r, cv::COLOR_BGR2GRAY);
  send(grey_l, grey_r, "mono8");
  EXPECT_TRUE(noOutputFor(1.0));
  // 3. Mismatched sizes.
  cv::Mat small;
  cv::resize(right, small, cv::Size(320, 240));
  send(left, small, "bgr8");
  EXPECT_TRUE(noOutputFor(1.0));
  // 4. Empty images.
  send(cv::Mat(0, 0, CV_8UC3), cv::Mat(0, 0, CV_8UC3), "bgr8");
  EXPECT_TRUE(noOutputFor(1.0));
  // 5. The node is still alive: a good pair gives the door.
  ASSERT_TRUE(waitFor(
      [&] {
        if (got.empty()) send(left, right, "bgr8");
        return !got.empty();
      },
      20.0));
  int doors = 0;
  for (const LandmarkObservation& o : got.back().observations) {
    if (o.landmark_class != LandmarkObservation::CLASS_DOOR) continue;
    ++doors;
    EXPECT_NEAR(o.point.z, 3.992, 0.1);
    EXPECT_NEAR(o.point.x, -0.2, 0.05);
  }
  EXPECT_EQ(doors, 1);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "features_stereo_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
