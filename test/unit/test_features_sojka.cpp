// The Sojka corner detector (thesis 6.4.3) on synthetic images drawn with OpenCV.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "coop_mapping/features/sojka.h"

using namespace coop_mapping::features;

TEST(FeaturesSojka, FindsTheCornersOfARectangleWithinOnePixel) {
  cv::Mat img(240, 320, CV_8U, cv::Scalar(40));
  const cv::Rect rect(80, 60, 140, 100);  // pixels 80..219 x 60..159
  cv::rectangle(img, rect, cv::Scalar(200), cv::FILLED);
  // Geometric corners in pixel-centre coordinates.
  const std::vector<cv::Point2d> truth = {
      {79.5, 59.5}, {219.5, 59.5}, {79.5, 159.5}, {219.5, 159.5}};
  const std::vector<SojkaCorner> c =
      detectSojkaCorners(img, cv::Rect(0, 0, 320, 240), SojkaParams());
  ASSERT_EQ(c.size(), 4u);
  for (const cv::Point2d& t : truth) {
    double best = 1e9;
    const SojkaCorner* bc = nullptr;
    for (const SojkaCorner& k : c) {
      const double d = cv::norm(k.position - t);
      if (d < best) {
        best = d;
        bc = &k;
      }
    }
    EXPECT_LT(best, 1.0) << "corner " << t;
    ASSERT_NE(bc, nullptr);
    EXPECT_NEAR(bc->angle, M_PI / 2, 0.25);  // a right angle
  }
}

TEST(FeaturesSojka, NoCornersOnAStraightEdgeOrFlatImage) {
  cv::Mat img(100, 100, CV_8U, cv::Scalar(50));
  cv::rectangle(img, cv::Rect(0, 0, 50, 100), cv::Scalar(200), cv::FILLED);
  EXPECT_TRUE(detectSojkaCorners(img, cv::Rect(10, 10, 80, 80), SojkaParams()).empty());
  cv::Mat flat(100, 100, CV_8U, cv::Scalar(90));
  EXPECT_TRUE(detectSojkaCorners(flat, cv::Rect(0, 0, 100, 100), SojkaParams()).empty());
}

TEST(FeaturesSojka, OnlyTheRegionOfInterestIsSearched) {
  cv::Mat img(240, 320, CV_8U, cv::Scalar(40));
  cv::rectangle(img, cv::Rect(80, 60, 140, 100), cv::Scalar(200), cv::FILLED);
  const auto c = detectSojkaCorners(img, cv::Rect(65, 45, 30, 30), SojkaParams());
  ASSERT_EQ(c.size(), 1u);
  EXPECT_LT(cv::norm(c[0].position - cv::Point2d(79.5, 59.5)), 1.0);
}

TEST(FeaturesSojka, AnObtuseCornerHasItsAngleAndLowContrastIsRejectedByApparency) {
  cv::Mat img(200, 200, CV_8U, cv::Scalar(40));
  std::vector<cv::Point> poly = {
      {100, 100}, {190, 100}, {190, 190}, {20, 190}};  // 135 deg at (100,100)
  cv::fillConvexPoly(img, poly, cv::Scalar(200));
  auto c = detectSojkaCorners(img, cv::Rect(85, 85, 30, 30), SojkaParams());
  ASSERT_FALSE(c.empty());
  EXPECT_LT(cv::norm(c[0].position - cv::Point2d(100, 99.5)), 1.5);
  EXPECT_NEAR(c[0].angle, 3 * M_PI / 4, 0.3);
  cv::Mat faint(240, 320, CV_8U, cv::Scalar(100));
  cv::rectangle(faint, cv::Rect(80, 60, 140, 100), cv::Scalar(112), cv::FILLED);
  SojkaParams p;
  p.min_gradient = 2;
  EXPECT_TRUE(detectSojkaCorners(faint, cv::Rect(0, 0, 320, 240), p).empty());
}
