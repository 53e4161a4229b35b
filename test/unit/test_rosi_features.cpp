// Geometric features (thesis 6.5.2, Alg. 6.3/6.4): a door is classified and a red bin
// rejected, seen frontally and at 45 degrees; the view-angle correction; the 2-8 m window.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "coop_mapping/rosi/geometric_features.h"
#include "coop_mapping/rosi/synthetic_scene.h"

using namespace coop_mapping::rosi;

namespace {

const cv::Vec3b kWall(190, 190, 190), kDoorBlue(170, 60, 20), kRed(20, 20, 210);  // bgr

struct Result {
  std::vector<GeometricFeature> features;
  std::vector<RegionDecision> decisions;
  RangeImage img;
};

Result run(const SyntheticScene& scene, double noise = 0.005) {
  Result r;
  ScanSpec spec;
  spec.noise_sigma = noise;
  std::string err;
  EXPECT_TRUE(assembleRangeImage(scene.scan(spec), GeometryConfig(), &r.img, nullptr, &err)) << err;
  const CameraModel cam = makeRosiCamera(1280, 960, 70.0 * M_PI / 180.0);
  const cv::Mat bgr = scene.render(cam);
  EXPECT_TRUE(applyTexture(bgr, cam, TextureConfig(), &r.img, nullptr, &err)) << err;
  r.features =
      extractGeometricFeatures(bgr, defaultFeatureClasses(), FeatureConfig(), &r.img, &r.decisions);
  for (const auto& d : r.decisions)
    std::cout << "region " << d.region_id << " class " << d.class_index << ": "
              << (d.accepted ? "accepted " : "rejected ") << d.reason << "\n";
  return r;
}

// A room (floor 0.8 m below the RoSi), a door and a red bin on the floor.
SyntheticScene doorScene(const Eigen::Vector3d& door_centre, double door_yaw) {
  SyntheticScene s;
  s.addRoom({-6, -5, -0.8}, {7, 5, 2.2}, kWall);
  s.addDoor(door_centre, door_yaw, 1.0, 2.0, kDoorBlue);
  Eigen::Isometry3d bin = Eigen::Isometry3d::Identity();
  bin.translation() = Eigen::Vector3d(3.0, 1.3, -0.55);
  s.addBox(bin, {0.4, 0.4, 0.5}, kRed);
  return s;
}

void expectDoorAndNoBin(const Result& r, const Eigen::Vector3d& centre) {
  int doors = 0;
  for (const auto& f : r.features) {
    EXPECT_EQ(f.name, "door") << "unexpected " << f.name << " at " << f.centre.transpose();
    if (f.name != "door") continue;
    ++doors;
    EXPECT_EQ(f.landmark_class, 1);
    EXPECT_LT((f.centre - centre).norm(), 0.05) << f.centre.transpose();
    EXPECT_NEAR(f.width, 1.0, 0.1);
    EXPECT_NEAR(f.height, 2.0, 0.1);
  }
  EXPECT_EQ(doors, 1);
  // The red bin passes the 2D filter (taller than wide) and is rejected by its 3D size.
  bool bin_rejected = false;
  for (const auto& d : r.decisions) {
    if (d.class_index == 1 && !d.accepted &&
        d.reason.find("size does not match") != std::string::npos) {
      bin_rejected = true;
      EXPECT_GT(d.width, 0.3) << d.reason;  // box faces at an angle: up to 0.4 sqrt(2)
    }
  }
  EXPECT_TRUE(bin_rejected);
}

}  // namespace

TEST(RosiFeatures, DoorSeenFrontallyIsClassifiedAndTheBinRejected) {
  const Eigen::Vector3d centre(4.5, -0.7, 0.2);   // leaf from the floor (-0.8) to 1.2 m
  const Result r = run(doorScene(centre, M_PI));  // facing the scanner
  expectDoorAndNoBin(r, centre);
  for (const auto& f : r.features) {
    EXPECT_LT(std::abs(f.view_angle), 0.1);
    EXPECT_GT(-f.normal.x(), 0.95);  // faces the scanner
  }
}

TEST(RosiFeatures, DoorSeenAt45DegreesIsClassifiedWithTheViewAngleCorrection) {
  const Eigen::Vector3d centre(4.0, -1.0, 0.2);
  const double to_sensor = std::atan2(-centre.y(), -centre.x());
  const Result r = run(doorScene(centre, to_sensor + M_PI / 4.0));
  expectDoorAndNoBin(r, centre);
  for (const auto& f : r.features) {
    if (f.name != "door") continue;
    EXPECT_TRUE(f.side_view);
    EXPECT_NEAR(std::abs(f.view_angle), M_PI / 4.0, 0.05);
  }
}

TEST(RosiFeatures, ExtinguisherIsClassified) {
  SyntheticScene s;
  s.addRoom({-6, -5, -0.8}, {7, 5, 2.2}, kWall);
  s.addCylinder({3.0, 0.5, -0.3}, 0.075, 0.4, kRed);  // wall-mounted height
  const Result r = run(s);
  ASSERT_EQ(r.features.size(), 1u);
  EXPECT_EQ(r.features[0].name, "extinguisher");
  EXPECT_NEAR(r.features[0].centre.y(), 0.5, 0.03);
  EXPECT_NEAR(r.features[0].centre.z(), -0.1, 0.03);
}

TEST(RosiFeatures, OutsideTheDistanceWindowIsRejected) {
  // A door 1.7 m ahead is closer than 2 m (it also still fits in the image).
  SyntheticScene s;
  s.addRoom({-6, -5, -0.8}, {7, 5, 2.2}, kWall);
  s.addDoor({1.7, -0.2, -0.1}, M_PI, 0.5, 1.0, kDoorBlue);
  FeatureConfig cfg;
  std::vector<FeatureClassSpec> classes = defaultFeatureClasses();
  classes[0].width = 0.5;
  classes[0].height = 1.0;
  ScanSpec spec;
  RangeImage img;
  std::string err;
  ASSERT_TRUE(assembleRangeImage(s.scan(spec), GeometryConfig(), &img, nullptr, &err));
  const CameraModel cam = makeRosiCamera(1280, 960, 70.0 * M_PI / 180.0);
  const cv::Mat bgr = s.render(cam);
  ASSERT_TRUE(applyTexture(bgr, cam, TextureConfig(), &img, nullptr, &err));
  std::vector<RegionDecision> dec;
  EXPECT_TRUE(extractGeometricFeatures(bgr, classes, cfg, &img, &dec).empty());
  ASSERT_FALSE(dec.empty());
  EXPECT_NE(dec[0].reason.find("distance outside"), std::string::npos) << dec[0].reason;
  cfg.min_distance = 1.0;  // the same door inside a wider window is found
  EXPECT_EQ(extractGeometricFeatures(bgr, classes, cfg, &img, &dec).size(), 1u);
}

TEST(RosiFeatures, RegionGrowingFindsTallRegionsAndRejectsWideOnes) {
  cv::Mat img(200, 300, CV_8UC3, cv::Scalar(190, 190, 190));
  cv::rectangle(img, cv::Rect(20, 20, 40, 120), cv::Scalar(170, 60, 20), cv::FILLED);   // tall
  cv::rectangle(img, cv::Rect(120, 50, 150, 40), cv::Scalar(170, 60, 20), cv::FILLED);  // wide
  cv::Mat labels;
  const auto regions = growRegions(img, defaultFeatureClasses(), FeatureConfig(), &labels);
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_EQ(regions[0].bbox, cv::Rect(20, 20, 40, 120));
  EXPECT_EQ(regions[0].pixels, 40 * 120);
  EXPECT_EQ(labels.at<int>(80, 40), regions[0].id);
  EXPECT_EQ(labels.at<int>(5, 5), -1);
  RangeImage empty;
  std::vector<RegionDecision> dec;
  extractGeometricFeatures(img, defaultFeatureClasses(), FeatureConfig(), &empty, &dec);
  ASSERT_EQ(dec.size(), 2u);
  bool wide_rejected = false;
  for (const auto& d : dec) wide_rejected |= d.reason.find("wider than tall") != std::string::npos;
  EXPECT_TRUE(wide_rejected);
}
