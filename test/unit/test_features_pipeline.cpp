// Stages 1-4 end to end on synthetic renders (thesis 6.4.2): a door is accepted, the red bin
// of Fig. 6.20b rejected, an extinguisher accepted; correspondence, visibility, corners.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "coop_mapping/features/classification.h"
#include "coop_mapping/features/extractor.h"
#include "coop_mapping/features/synthetic_scene.h"

using namespace coop_mapping::features;
namespace sy = coop_mapping::features::synth;

namespace {

StereoCamera camera() { return StereoCamera(); }  // f = 500 px, B = 0.12 m, 640x480

/// A back wall at x = `dist` in front of a camera at the origin looking along +x.
sy::Scene wallScene(double dist) {
  sy::Scene s;
  s.walls.push_back({Eigen::Vector2d(dist, -10), Eigen::Vector2d(dist, 10), 2.8, cv::Scalar(205, 215, 220)});
  return s;
}

sy::Door doorAt(double dist, double y) {
  sy::Door d;
  d.centre = Eigen::Vector2d(dist, y);
  d.normal_yaw = M_PI;  // facing the camera (-x)
  return d;
}

const Eigen::Isometry3d kPose = sy::opticalPose(0, 0, 1.1, 0);

}  // namespace

TEST(FeaturesPipeline, AcceptsDoorRejectsRedBinAcceptsExtinguisher) {
  sy::Scene s = wallScene(5.0);
  s.doors.push_back(doorAt(5.0, 0.8));
  sy::Cylinder ext;
  ext.centre = Eigen::Vector2d(4.9, -0.6);
  s.cylinders.push_back(ext);
  sy::Cylinder bin;  // same red, wrong size (Fig. 6.20b)
  bin.centre = Eigen::Vector2d(4.5, -1.5);
  bin.radius = 0.2;
  bin.height = 0.6;
  bin.z0 = 0;
  bin.cls = FeatureClass::UNKNOWN;
  s.cylinders.push_back(bin);
  cv::Mat l, r;
  sy::render(s, camera(), kPose, &l, &r);
  StereoFeatureExtractor ex;
  std::string err;
  const ExtractionResult res = ex.process(l, r, camera(), &err);
  EXPECT_TRUE(err.empty()) << err;
  int doors = 0, exts = 0;
  for (const StereoFeature& f : res.features) {
    if (f.cls == FeatureClass::DOOR) {
      ++doors;
      // Door centre (5.0 - 0.008, 0.8, 1.0) in the world = optical (-0.8, 0.1, 4.992).
      EXPECT_NEAR(f.point.x(), -0.8, 0.03);
      EXPECT_NEAR(f.point.y(), 0.1, 0.03);
      EXPECT_NEAR(f.point.z(), 4.992, 0.08);
      EXPECT_NEAR(f.width, 1.0, 0.05);
      EXPECT_NEAR(f.height, 2.0, 0.06);
      EXPECT_NEAR(f.visibility, 2.0 / f.point.norm(), 1e-9);
    }
    if (f.cls == FeatureClass::EXTINGUISHER) ++exts;
  }
  EXPECT_EQ(doors, 1);
  EXPECT_EQ(exts, 1);
  bool bin_rejected = false;
  for (const RejectedFeature& rj : res.rejected)
    if (rj.reason == Rejection::WRONG_SIZE && rj.class_index == 1) bin_rejected = true;
  EXPECT_TRUE(bin_rejected);
  EXPECT_EQ(res.features.size(), 2u);
}
