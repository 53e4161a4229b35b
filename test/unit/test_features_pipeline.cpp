// Stages 1-4 end to end on synthetic renders (thesis 6.4.2): a door is accepted, the red bin
// of Fig. 6.20b rejected, an extinguisher accepted; correspondence, visibility, corners.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "coop_mapping/features/classification.h"
#include "coop_mapping/features/detection.h"
#include "coop_mapping/features/extractor.h"
#include "coop_mapping/features/segmentation.h"
#include "coop_mapping/features/synthetic_scene.h"

using namespace coop_mapping::features;
namespace sy = coop_mapping::features::synth;

namespace {

StereoCamera camera() { return StereoCamera(); }  // f = 500 px, B = 0.12 m, 640x480

/// A back wall at x = `dist` in front of a camera at the origin looking along +x.
sy::Scene wallScene(double dist) {
  sy::Scene s;
  s.walls.push_back(
      {Eigen::Vector2d(dist, -10), Eigen::Vector2d(dist, 10), 2.8, cv::Scalar(205, 215, 220)});
  return s;
}

sy::Door doorAt(double dist, double y) {
  sy::Door d;
  d.centre = Eigen::Vector2d(dist, y);
  d.normal_yaw = M_PI;  // facing the camera (-x)
  return d;
}

const Eigen::Isometry3d kPose = sy::opticalPose(0, 0, 1.1, 0);

/// A back wall at x = `dist` with one door on it at lateral offset y.
sy::Scene oneDoorScene(double dist, double y) {
  sy::Scene s = wallScene(dist);
  s.doors.push_back(doorAt(dist, y));
  return s;
}

/// The pair of `s` seen from kPose.
struct Pair {
  cv::Mat left, right;
  explicit Pair(const sy::Scene& s) { sy::render(s, camera(), kPose, &left, &right); }
};

/// Renders `s` from kPose and runs the extractor with `cfg` on the pair.
ExtractionResult extract(const sy::Scene& s, const FeatureConfig& cfg = FeatureConfig::defaults()) {
  const Pair p(s);
  return StereoFeatureExtractor(cfg).process(p.left, p.right, camera());
}

/// One classified feature, a door whose centre lies `depth` +- tol ahead (the reason of the
/// first rejection otherwise).
::testing::AssertionResult oneDoorAt(const ExtractionResult& res, double depth, double tol) {
  if (res.features.size() != 1)
    return ::testing::AssertionFailure()
           << res.features.size() << " features, first rejection: "
           << (res.rejected.empty() ? "-" : rejectionName(res.rejected[0].reason));
  const StereoFeature& f = res.features[0];
  if (f.cls != FeatureClass::DOOR)
    return ::testing::AssertionFailure() << "class " << className(f.cls);
  if (std::fabs(f.point.z() - depth) > tol)
    return ::testing::AssertionFailure()
           << "depth " << f.point.z() << ", expected " << depth << " +- " << tol;
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST(FeaturesPipeline, AcceptsDoorRejectsRedBinAcceptsExtinguisher) {
  sy::Scene s = oneDoorScene(5.0, 0.8);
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
  const Pair p(s);
  std::string err;
  const ExtractionResult res = StereoFeatureExtractor().process(p.left, p.right, camera(), &err);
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

TEST(FeaturesPipeline, CorrespondenceAlongEpipolarLines) {
  // Two doors side by side: each left hypothesis pairs with its own right one (the
  // disparity of a door at 5 m is f B / Z = 12 px), never with the neighbour.
  sy::Scene s = oneDoorScene(5.0, 1.2);
  s.doors.push_back(doorAt(5.0, -0.6));
  const Pair p(s);
  const cv::Mat& l = p.left;
  const FeatureConfig cfg = FeatureConfig::defaults();
  const Preprocessed pl = preprocess(l), pr = preprocess(p.right);
  const auto hl = detectFeatures(pl, segmentRegions(pl, cfg), cfg);
  const auto hr = detectFeatures(pr, segmentRegions(pr, cfg), cfg);
  ASSERT_EQ(hl.size(), 2u);
  ASSERT_EQ(hr.size(), 2u);
  const auto m = matchHypotheses(hl, hr, camera(), cfg);
  ASSERT_EQ(m.size(), 2u);
  for (const Correspondence& c : m) {
    const double d = hl[c.left].region.centroid.x - hr[c.right].region.centroid.x;
    EXPECT_NEAR(d, 500 * 0.12 / 4.992, 0.3);
    EXPECT_NEAR(hl[c.left].region.centroid.y, hr[c.right].region.centroid.y, 0.5);
  }
  // A door seen only by the left camera has no correspondence and is not classified.
  cv::Mat r_empty;
  sy::Scene wall_only = wallScene(5.0);
  sy::render(wall_only, camera(), kPose, nullptr, &r_empty);
  const ExtractionResult res = StereoFeatureExtractor().process(l, r_empty, camera());
  EXPECT_TRUE(res.features.empty());
  ASSERT_EQ(res.rejected.size(), 2u);
  EXPECT_EQ(res.rejected[0].reason, Rejection::NO_CORRESPONDENCE);
}

TEST(FeaturesPipeline, DoorSizedBlueRectangleWithoutFrameIsRejected) {
  // Fig. 6.13b: a door has a frame. The same blue leaf flush in the wall, without a frame,
  // passes the size test but has no outer frame edge on any side in either image.
  for (double frame : {0.08, 0.0}) {
    sy::Scene s = oneDoorScene(5.0, 0.3);
    s.doors[0].frame = frame;
    const ExtractionResult res = extract(s);
    if (frame > 0) {
      EXPECT_TRUE(oneDoorAt(res, 4.992, 0.08));
    } else {
      EXPECT_TRUE(res.features.empty());
      ASSERT_EQ(res.rejected.size(), 1u);
      EXPECT_EQ(res.rejected[0].reason, Rejection::NO_FRAME);
      EXPECT_NEAR(res.rejected[0].width, 1.0, 0.1);
    }
  }
}

TEST(FeaturesPipeline, HoughFrameLinesVariantFindsTheDoorToo) {
  // The 7.2 alternative: stage-3 border lines from a Hough transform of the edge strips.
  FeatureConfig cfg = FeatureConfig::defaults();
  cfg.frame_lines = FrameLines::kHough;
  const ExtractionResult res = extract(oneDoorScene(5.0, 0.3), cfg);
  ASSERT_TRUE(oneDoorAt(res, 4.992, 0.08));
  EXPECT_NEAR(res.features[0].width, 1.0, 0.05);
  EXPECT_NEAR(res.features[0].height, 2.0, 0.06);
  EXPECT_EQ(res.features[0].corners.size(), 2u);
}

TEST(FeaturesPipeline, CloseDoorCutAtTopAndBottomIsMatched) {
  // Close up (here 1.7 m: rows cover +-0.82 m around the camera height of 1.1 m) the image
  // cuts a door at the top and the bottom in both views; the correspondence then rests on
  // the centroid rows (no usable border row).
  const ExtractionResult res = extract(oneDoorScene(1.7, 0.0));
  ASSERT_EQ(res.left_hypotheses.size(), 1u);
  ASSERT_TRUE(res.left_hypotheses[0].clipped_top && res.left_hypotheses[0].clipped_bottom);
  ASSERT_TRUE(oneDoorAt(res, 1.692, 0.03));
  EXPECT_NEAR(res.features[0].width, 1.0, 0.05);
  EXPECT_GE(res.features[0].visible_fraction, 0.75);
}

TEST(FeaturesPipeline, ThreeQuartersVisibleRule) {
  // Door cut by the left image border, which sees the wall up to y = 319.5 * 4.992 / 500 =
  // 3.19 m; the leaf spans y - 0.5 .. y + 0.5: y = 2.70 shows about 90 % of the width in the
  // left image (less in the right one), y = 3.15 about 55 %.
  for (double y : {2.70, 3.15}) {
    const sy::Scene s = oneDoorScene(5.0, y);
    const ExtractionResult res = extract(s);
    const auto truth = sy::groundTruth(s, camera(), kPose);
    ASSERT_EQ(truth.size(), 1u);
    const double vis = std::min(truth[0].visible_left, truth[0].visible_right);
    if (vis >= 0.78) {
      ASSERT_EQ(res.features.size(), 1u)
          << "visible " << vis << " rejected "
          << (res.rejected.empty() ? "-" : rejectionName(res.rejected[0].reason));
      EXPECT_NEAR(res.features[0].visible_fraction, vis, 0.06);
      EXPECT_NEAR(res.features[0].height, 2.0, 0.08);
    } else {
      ASSERT_LT(vis, 0.72) << "y " << y;
      EXPECT_TRUE(res.features.empty()) << "visible " << vis;
      ASSERT_FALSE(res.rejected.empty());
      EXPECT_EQ(res.rejected[0].reason, Rejection::NOT_VISIBLE_ENOUGH);
    }
  }
}

TEST(FeaturesPipeline, UpperDoorCornersIn3DWithin2cmAt5m) {
  const sy::Scene s = oneDoorScene(5.0, 0.3);
  const ExtractionResult res = extract(s);
  ASSERT_TRUE(oneDoorAt(res, 4.992, 0.08));
  const StereoFeature& f = res.features[0];
  ASSERT_EQ(f.corners.size(), 2u);
  const auto truth = sy::groundTruth(s, camera(), kPose);
  const Eigen::Vector3d ul = truth[0].corner_ul, ur = truth[0].corner_ur;
  const Corner& a = f.corners[0].left.x < f.corners[1].left.x ? f.corners[0] : f.corners[1];
  const Corner& b = f.corners[0].left.x < f.corners[1].left.x ? f.corners[1] : f.corners[0];
  EXPECT_LT((a.point - ul).norm(), 0.02) << a.point.transpose() << " vs " << ul.transpose();
  EXPECT_LT((b.point - ur).norm(), 0.02) << b.point.transpose() << " vs " << ur.transpose();
  // Image positions within 1 px of the projected truth; covariance grows along the ray.
  const Eigen::Vector3d pu = camera().project(ul);
  EXPECT_LT(std::hypot(a.left.x - pu.x(), a.left.y - pu.y()), 1.0);
  EXPECT_GT(a.covariance(2, 2), a.covariance(0, 0));
  EXPECT_NEAR(std::sqrt(a.covariance(2, 2)),
              a.point.z() / a.disparity * FeatureConfig::defaults().disparity_sigma, 1e-3);
}

TEST(FeaturesPipeline, MeanShiftVariantFindsTheDoorToo) {
  FeatureConfig cfg = FeatureConfig::defaults();
  cfg.segmentation = Segmentation::kMeanShift;
  EXPECT_TRUE(oneDoorAt(extract(oneDoorScene(4.0, 0.0), cfg), 3.992, 0.1));
}

TEST(FeaturesPipeline, BadInputIsRejectedWithAReason) {
  const StereoFeatureExtractor ex;
  std::string err;
  cv::Mat good(480, 640, CV_8UC3, cv::Scalar(100, 100, 100));
  EXPECT_TRUE(ex.process(cv::Mat(), good, camera(), &err).features.empty());
  EXPECT_NE(err.find("empty"), std::string::npos) << err;
  EXPECT_TRUE(ex.process(good, cv::Mat(240, 320, CV_8UC3), camera(), &err).features.empty());
  EXPECT_NE(err.find("differ"), std::string::npos) << err;
  EXPECT_TRUE(ex.process(cv::Mat(480, 640, CV_8U), cv::Mat(480, 640, CV_8U), camera(), &err)
                  .features.empty());
  EXPECT_NE(err.find("3-channel"), std::string::npos) << err;
  StereoCamera small = camera();
  small.width = 320;
  EXPECT_TRUE(ex.process(good, good, small, &err).features.empty());
  EXPECT_NE(err.find("camera_info"), std::string::npos) << err;
}

TEST(FeaturesPipeline, StereoCameraFromCameraInfoProjections) {
  const double pl[12] = {500, 0, 319.5, 0, 0, 500, 239.5, 0, 0, 0, 1, 0};
  const double pr[12] = {500, 0, 319.5, -60, 0, 500, 239.5, 0, 0, 0, 1, 0};
  StereoCamera c;
  std::string err;
  ASSERT_TRUE(StereoCamera::fromProjection(pl, pr, 640, 480, &c, &err)) << err;
  EXPECT_DOUBLE_EQ(c.baseline, 0.12);
  EXPECT_DOUBLE_EQ(c.depth(12), 5.0);
  const Eigen::Vector3d p = c.triangulate(419.5, 139.5, 12);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), -1.0, 1e-12);
  const double bad[12] = {500, 0, 319.5, 60, 0, 500, 239.5, 0, 0, 0, 1, 0};
  EXPECT_FALSE(StereoCamera::fromProjection(pl, bad, 640, 480, &c, &err));
  EXPECT_NE(err.find("Tx"), std::string::npos);
  const double zero[12] = {0};
  EXPECT_FALSE(StereoCamera::fromProjection(zero, pr, 640, 480, &c, &err));
}
