// Stage 2 (thesis 6.2, Alg. 6.1, 6.4.2): colour segmentation O1, iterative region growing,
// reflection elimination and post-processing on images drawn with OpenCV.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "coop_mapping/features/segmentation.h"
#include "coop_mapping/features/synthetic_scene.h"

using namespace coop_mapping::features;

namespace {
const cv::Scalar kBlue(180, 90, 30), kRed(30, 30, 200), kGrey(200, 205, 210);

std::vector<Region> sorted(std::vector<Region> r) {
  std::sort(r.begin(), r.end(), [](const Region& a, const Region& b) {
    return std::make_pair(a.bbox.x, a.bbox.y) < std::make_pair(b.bbox.x, b.bbox.y);
  });
  return r;
}
}  // namespace

TEST(FeaturesSegmentation, O1MatchesReferenceWithHueWrap) {
  HsvReference red{0, 200, 150, 10, 90, 125};
  EXPECT_TRUE(matchesColour(cv::Vec3b(175, 200, 150), red));
  EXPECT_TRUE(matchesColour(cv::Vec3b(4, 220, 100), red));
  EXPECT_FALSE(matchesColour(cv::Vec3b(20, 200, 150), red));
  EXPECT_FALSE(matchesColour(cv::Vec3b(0, 60, 150), red));  // desaturated
  cv::Mat hsv(1, 4, CV_8UC3);
  hsv.at<cv::Vec3b>(0, 0) = cv::Vec3b(175, 200, 150);
  hsv.at<cv::Vec3b>(0, 1) = cv::Vec3b(3, 200, 150);
  hsv.at<cv::Vec3b>(0, 2) = cv::Vec3b(108, 200, 150);
  hsv.at<cv::Vec3b>(0, 3) = cv::Vec3b(60, 200, 150);
  const FeatureConfig cfg = FeatureConfig::defaults();  // door (blue) = 1, extinguisher = 2
  const cv::Mat o1 = colourSegmentation(hsv, cfg.classes);
  EXPECT_EQ(o1.at<uint8_t>(0, 0), 2);
  EXPECT_EQ(o1.at<uint8_t>(0, 1), 2);
  EXPECT_EQ(o1.at<uint8_t>(0, 2), 1);
  EXPECT_EQ(o1.at<uint8_t>(0, 3), 0);
}

TEST(FeaturesSegmentation, RegionGrowingGivesTheExactRegionSet) {
  cv::Mat img(150, 200, CV_8UC3, kGrey);
  cv::rectangle(img, cv::Rect(20, 10, 40, 80), kBlue, cv::FILLED);   // A: 3200 px
  cv::rectangle(img, cv::Rect(100, 30, 40, 40), kBlue, cv::FILLED);  // B: 1600 px
  cv::rectangle(img, cv::Rect(150, 100, 30, 40), kRed, cv::FILLED);  // C: 1200 px
  cv::rectangle(img, cv::Rect(62, 40, 2, 2), kBlue, cv::FILLED);     // speck near A: merged
  cv::rectangle(img, cv::Rect(170, 10, 3, 3), kBlue, cv::FILLED);    // isolated speck: rejected
  const FeatureConfig cfg = FeatureConfig::defaults();
  const Preprocessed pre = preprocess(img);
  const std::vector<Region> r = sorted(segmentRegions(pre, cfg));
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].class_index, 0);
  EXPECT_EQ(r[0].bbox, cv::Rect(20, 10, 44, 80));  // A plus the merged speck
  EXPECT_EQ(r[0].pixels, 3200 + 4);
  EXPECT_EQ(r[1].class_index, 0);
  EXPECT_EQ(r[1].bbox, cv::Rect(100, 30, 40, 40));
  EXPECT_EQ(r[1].pixels, 1600);
  EXPECT_EQ(r[2].class_index, 1);
  EXPECT_EQ(r[2].bbox, cv::Rect(150, 100, 30, 40));
  EXPECT_EQ(r[2].pixels, 1200);
  EXPECT_NEAR(r[1].centroid.x, 119.5, 1e-9);
  EXPECT_NEAR(r[1].centroid.y, 49.5, 1e-9);
  // Regions are disjoint (6.2.1 condition 2): the labels of growRegions say so.
  cv::Mat labels;
  const cv::Mat o1 = colourSegmentation(pre.hsv, cfg.classes);
  const std::vector<Region> raw = growRegions(o1, pre.hsv, cfg.grow_epsilon, &labels);
  EXPECT_EQ(raw.size(), 5u);
  size_t total = 0;
  for (const Region& x : raw) total += x.points.size();
  EXPECT_EQ(static_cast<int>(total), cv::countNonZero(labels >= 0));
}

TEST(FeaturesSegmentation, UnionFindLabellingEqualsTheAlgorithm61Flood) {
  // growRegions (raster union-find) against the literal stack flood of Alg. 6.1 on noisy
  // images with touching shades, specks and both classes: the same regions, in the same
  // order, with the same pixel sets and the same label image.
  cv::RNG rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    cv::Mat hsv(120, 160, CV_8UC3);
    rng.fill(hsv, cv::RNG::UNIFORM, cv::Scalar(95, 120, 60), cv::Scalar(122, 255, 255));
    cv::Mat o1(hsv.size(), CV_8U);
    rng.fill(o1, cv::RNG::UNIFORM, 0, 3);  // classes 0 (none), 1, 2 interleaved
    cv::rectangle(o1, cv::Rect(10 + trial, 20, 60, 70), cv::Scalar(1), cv::FILLED);
    cv::rectangle(o1, cv::Rect(90, 10 + trial, 40, 90), cv::Scalar(2), cv::FILLED);
    for (const double eps : {6.0, 15.0, 40.0}) {
      cv::Mat la, lb;
      const std::vector<Region> a = growRegions(o1, hsv, eps, &la);
      const std::vector<Region> b = growRegionsFlood(o1, hsv, eps, &lb);
      ASSERT_EQ(a.size(), b.size()) << "trial " << trial << " eps " << eps;
      EXPECT_EQ(cv::countNonZero(la != lb), 0);
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].class_index, b[i].class_index);
        EXPECT_EQ(a[i].bbox, b[i].bbox);
        EXPECT_EQ(a[i].pixels, b[i].pixels);
        auto less = [](const cv::Point& p, const cv::Point& q) {
          return std::make_pair(p.y, p.x) < std::make_pair(q.y, q.x);
        };
        std::vector<cv::Point> pa = a[i].points, pb = b[i].points;
        std::sort(pa.begin(), pa.end(), less);
        std::sort(pb.begin(), pb.end(), less);
        EXPECT_TRUE(pa == pb);
      }
    }
  }
}

TEST(FeaturesSegmentation, GrowingCriterionSplitsDifferentShadesOfOneClass) {
  // Two touching blue patches whose hues differ by more than epsilon allows: two regions.
  cv::Mat hsv(40, 80, CV_8UC3, cv::Scalar(108, 200, 150));
  hsv(cv::Rect(40, 0, 40, 40)).setTo(cv::Scalar(117, 200, 150));
  cv::Mat o1 = cv::Mat::ones(hsv.size(), CV_8U), labels;
  EXPECT_EQ(growRegions(o1, hsv, 10, &labels).size(), 2u);
  EXPECT_EQ(growRegions(o1, hsv, 40, &labels).size(), 1u);
}

TEST(FeaturesSegmentation, IterativeGrowingHandlesAFullImageRegion) {
  // A recursive implementation would overflow the stack on 307,200 pixels.
  cv::Mat img(480, 640, CV_8UC3, kBlue);
  const std::vector<Region> r = segmentRegions(preprocess(img), FeatureConfig::defaults());
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].pixels, 640 * 480);
  EXPECT_EQ(r[0].bbox, cv::Rect(0, 0, 640, 480));
}

TEST(FeaturesSegmentation, ReflectionIsEliminatedWithTheGradientImage) {
  // A blue door with a soft specular band across it: O1 splits it in two, the reflection
  // elimination joins the halves and fills the band.
  cv::Mat img(200, 200, CV_8UC3, kGrey);
  const cv::Rect door(60, 20, 60, 150);
  cv::rectangle(img, cv::Rect(52, 12, 76, 166), cv::Scalar(60, 60, 70), cv::FILLED);  // frame
  cv::rectangle(img, door, kBlue, cv::FILLED);
  for (int y = door.y; y < door.y + door.height; ++y)
    for (int x = door.x; x < door.x + door.width; ++x) {
      const double a = 0.85 * std::exp(-(y - 95.0) * (y - 95.0) / (2 * 8.0 * 8.0));
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<uint8_t>(p[k] + a * (255 - p[k]));
    }
  const FeatureConfig cfg = FeatureConfig::defaults();
  const Preprocessed pre = preprocess(img);
  cv::Mat labels;
  const cv::Mat o1 = colourSegmentation(pre.hsv, cfg.classes);
  const std::vector<Region> grown = growRegions(o1, pre.hsv, cfg.grow_epsilon, &labels);
  ASSERT_EQ(grown.size(), 2u);  // the highlight cuts the door in two
  const std::vector<Region> r = segmentRegions(pre, cfg);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].bbox, door);
  // The band's pixels on the door border itself (high gradient against the frame) stay out.
  EXPECT_GE(r[0].pixels + r[0].reflection_pixels, 0.99 * door.area());
  EXPECT_LE(r[0].pixels + r[0].reflection_pixels, door.area());
  EXPECT_GT(r[0].reflection_pixels, 0);
}

TEST(FeaturesSegmentation, SparseStageOneGivesTheSameRegionsAsTheFullImages) {
  // preprocessSparse (HSV and O1 only around sampled class colours) against preprocess +
  // colourSegmentation: O1 equal everywhere, HSV equal wherever O1 is set, and the same
  // regions after reflections and post-processing, by day and by night with noise.
  namespace sy = coop_mapping::features::synth;
  const FeatureConfig cfg = FeatureConfig::defaults();
  for (const bool night : {false, true}) {
    sy::Scene s;
    s.walls.push_back(
        {Eigen::Vector2d(6, -10), Eigen::Vector2d(6, 10), 2.8, cv::Scalar(205, 215, 220)});
    for (const double y : {-2.0, 0.6, 2.5}) {
      sy::Door d;
      d.centre = Eigen::Vector2d(6.0, y);
      d.normal_yaw = M_PI;
      d.highlight = y > 0 && y < 1;
      s.doors.push_back(d);
    }
    sy::Cylinder ext;
    ext.centre = Eigen::Vector2d(5.9, -0.8);
    s.cylinders.push_back(ext);
    s.night = night;
    s.noise_sigma = night ? 6 : 2;
    s.seed = night ? 3 : 4;
    cv::Mat l, r;
    sy::render(s, StereoCamera(), sy::opticalPose(0, 0, 1.1, 0.1), &l, &r);
    const Preprocessed full = preprocess(l);
    const cv::Mat o1 = colourSegmentation(full.hsv, cfg.classes);
    Preprocessed sparse;
    preprocessSparse(l, cfg.classes, &sparse);
    ASSERT_GT(cv::countNonZero(o1), 1000);
    EXPECT_EQ(cv::countNonZero(o1 != sparse.o1), 0) << "night " << night;
    cv::Mat diff;
    cv::absdiff(full.hsv, sparse.hsv, diff);
    int bad = 0;
    for (int y = 0; y < o1.rows; ++y)
      for (int x = 0; x < o1.cols; ++x)
        bad += o1.at<uint8_t>(y, x) != 0 && diff.at<cv::Vec3b>(y, x) != cv::Vec3b(0, 0, 0);
    EXPECT_EQ(bad, 0);
    EXPECT_EQ(cv::countNonZero(full.gray != sparse.gray), 0);
    const std::vector<Region> a = sorted(segmentRegions(full, cfg)),
                              b = sorted(segmentRegions(sparse, cfg));
    ASSERT_EQ(a.size(), b.size()) << "night " << night;
    ASSERT_GE(a.size(), 4u);
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].bbox, b[i].bbox);
      EXPECT_EQ(a[i].pixels, b[i].pixels);
      EXPECT_EQ(a[i].reflection_pixels, b[i].reflection_pixels);
    }
  }
}

TEST(FeaturesSegmentation, SparseStageOneReusedAcrossFramesEqualsAFreshOne) {
  // preprocessSparse clears only the tiles the previous frame wrote: a Preprocessed reused
  // over frames whose doors move (tiles written before, not now, and new ones) holds the
  // same HSV and O1 images as a fresh one, zeros outside the candidate tiles included.
  namespace sy = coop_mapping::features::synth;
  const FeatureConfig cfg = FeatureConfig::defaults();
  Preprocessed reused;
  int compared = 0;
  for (const double y : {-2.0, 1.5, -0.5, 2.2}) {
    sy::Scene s;
    s.walls.push_back(
        {Eigen::Vector2d(5, -10), Eigen::Vector2d(5, 10), 2.8, cv::Scalar(205, 215, 220)});
    sy::Door d;
    d.centre = Eigen::Vector2d(5.0, y);
    d.normal_yaw = M_PI;
    s.doors.push_back(d);
    s.noise_sigma = 2;
    s.seed = 5;
    cv::Mat l, r;
    sy::render(s, StereoCamera(), sy::opticalPose(0, 0, 1.1, 0.0), &l, &r);
    Preprocessed fresh;
    preprocessSparse(l, cfg.classes, &fresh);
    preprocessSparse(l, cfg.classes, &reused);
    ASSERT_GT(cv::countNonZero(fresh.o1), 1000) << "y " << y;
    EXPECT_EQ(cv::countNonZero(fresh.o1 != reused.o1), 0) << "y " << y;
    cv::Mat diff;
    cv::absdiff(fresh.hsv, reused.hsv, diff);
    EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << "y " << y;
    ++compared;
  }
  EXPECT_EQ(compared, 4);
  // After a full preprocess() into the same buffers (no zeros anywhere) the sparse one
  // starts from scratch again.
  cv::Mat l, r;
  sy::Scene s;
  s.walls.push_back(
      {Eigen::Vector2d(5, -10), Eigen::Vector2d(5, 10), 2.8, cv::Scalar(205, 215, 220)});
  sy::render(s, StereoCamera(), sy::opticalPose(0, 0, 1.1, 0.0), &l, &r);
  preprocess(l, &reused);
  preprocessSparse(l, cfg.classes, &reused);
  EXPECT_EQ(cv::countNonZero(reused.o1), 0);
  EXPECT_EQ(cv::countNonZero(reused.hsv.reshape(1)), 0);
}
