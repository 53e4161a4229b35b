// Stereo rendering: projection, disparity f B / Z, ground truth of landmarks (issue 3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "coop_mapping/sim/renderer.h"
#include "coop_test/sim_plans.h"

using namespace coop_mapping::sim;

namespace {
using coop_test::box20;

// Optical frame at (x, y, z) looking along world +x (x_o = -y, y_o = -z, z_o = +x).
Eigen::Isometry3d cameraLookingX(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  T.linear() = R;
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// Centroid of the pixels of one exact colour.
bool centroid(const cv::Mat& img, const cv::Vec3b& bgr, cv::Point2d* c, int* n) {
  double su = 0, sv = 0;
  *n = 0;
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      if (img.at<cv::Vec3b>(v, u) == bgr) {
        su += u;
        sv += v;
        ++*n;
      }
    }
  }
  if (*n == 0) return false;
  *c = cv::Point2d(su / *n, sv / *n);
  return true;
}
}  // namespace

TEST(SimRender, ProjectionMatrices) {
  const auto K = CameraIntrinsics::centred(640, 480, 500.0);
  const auto P = stereoProjection(K, 0.12);
  EXPECT_DOUBLE_EQ(P.left[0], 500.0);
  EXPECT_DOUBLE_EQ(P.left[2], 319.5);
  EXPECT_DOUBLE_EQ(P.left[3], 0.0);
  EXPECT_DOUBLE_EQ(P.right[3], -500.0 * 0.12);  // Tx = -f B
}

// A small fronto-parallel target at a known 3D point lands at the predicted pixel in both
// images; the disparity is f B / Z.
TEST(SimRender, KnownPointProjectsWithDisparityFBOverZ) {
  const World w = World::fromGrid(box20(), 3.0);
  const auto K = CameraIntrinsics::centred(640, 480, 500.0);
  const double B = 0.12;
  StereoRig rig(w, K, B);
  const Eigen::Isometry3d T = cameraLookingX(2.0, 5.0, 1.1);
  // Target centre in the LEFT optical frame: X = 0.3 (right), Y = -0.2 (up), Z = 4.
  const double X = 0.3, Y = -0.2, Z = 4.0;
  const Eigen::Vector3d pw = T * Eigen::Vector3d(X, Y, Z);
  std::vector<Primitive> extra(1);
  Primitive& t = extra[0];
  t.kind = Primitive::BOX;
  t.centre = Eigen::Vector2d(pw.x() + 0.001, pw.y());  // front face exactly at depth Z
  t.yaw = 0.0;
  t.half_x = 0.001;
  t.half_y = 0.10;
  t.z0 = pw.z() - 0.10;
  t.z1 = pw.z() + 0.10;
  t.colour = Rgb{255, 0, 255};
  t.robot_id = 7;
  RenderOptions o;
  o.noise_sigma = 0.0;
  o.brightness = 1e3;  // saturate: the target is exactly (255, 0, 255)
  RenderOutput L, R;
  rig.renderPair(T, o, &extra, &L, &R);
  ASSERT_EQ(L.image.cols, 640);
  ASSERT_EQ(L.image.type(), CV_8UC3);
  cv::Point2d cl, cr;
  int nl, nr;
  ASSERT_TRUE(centroid(L.image, cv::Vec3b(255, 0, 255), &cl, &nl));
  ASSERT_TRUE(centroid(R.image, cv::Vec3b(255, 0, 255), &cr, &nr));
  const double ul = K.fx * X / Z + K.cx, vl = K.fy * Y / Z + K.cy;
  const double ur = K.fx * (X - B) / Z + K.cx;
  EXPECT_NEAR(cl.x, ul, 0.5);
  EXPECT_NEAR(cl.y, vl, 0.5);
  EXPECT_NEAR(cr.x, ur, 0.5);
  EXPECT_NEAR(cr.y, vl, 0.5);
  EXPECT_NEAR(cl.x - cr.x, K.fx * B / Z, 0.5);
  // Size: 0.2 m at 4 m = 25 px square.
  EXPECT_NEAR(nl, 25 * 25, 2 * 25 + 1);
  // Renderer::project agrees.
  cv::Point2d px;
  double depth;
  ASSERT_TRUE(Renderer::project(T, K, pw, &px, &depth));
  EXPECT_NEAR(px.x, ul, 1e-9);
  EXPECT_NEAR(px.y, vl, 1e-9);
  EXPECT_NEAR(depth, Z, 1e-9);
}

TEST(SimRender, WallFloorCeilingLayout) {
  const World w = World::fromGrid(box20(), 3.0);
  const auto K = CameraIntrinsics::centred(640, 480, 500.0);
  Renderer r(w);
  RenderOptions o;
  o.noise_sigma = 0;
  RenderOutput out;
  const Eigen::Isometry3d T = cameraLookingX(9.8, 5.0, 1.0);  // wall at x = 19.8: Z = 10
  r.render(T, K, o, nullptr, &out);
  // Wall rows in the centre column: from cy + f (1 - 3) / 10 = 139.5 to cy + f * 1 / 10 = 289.5.
  const cv::Vec3b floor_px = out.image.at<cv::Vec3b>(300, 320),
                  wall_px = out.image.at<cv::Vec3b>(200, 320),
                  ceil_px = out.image.at<cv::Vec3b>(130, 320);
  EXPECT_NE(floor_px, wall_px);
  EXPECT_NE(ceil_px, wall_px);
  // Edge rows: row 139 is ceiling, 140 wall; 289 wall (baseboard), 290 floor.
  EXPECT_NE(out.image.at<cv::Vec3b>(139, 320), out.image.at<cv::Vec3b>(141, 320));
  EXPECT_EQ(out.image.at<cv::Vec3b>(141, 320), out.image.at<cv::Vec3b>(200, 320));
}

TEST(SimRender, DoorGroundTruth) {
  std::string err;
  const auto w = World::load("corridor_30x10", &err);
  ASSERT_TRUE(w) << err;
  const auto K = CameraIntrinsics::centred(640, 480, 500.0);
  Renderer r(*w);
  // Door 0 is on the north wall (y = 6.2) at x = 8: look at it from the corridor (y = 4.2).
  const Landmark& d = w->landmarks()[0];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;  // looking +y: x_o = +x, y_o = -z, z_o = +y
  R.col(0) = Eigen::Vector3d(1, 0, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(0, 1, 0);
  T.linear() = R;
  T.translation() = Eigen::Vector3d(d.position.x(), 4.2, 1.1);
  const RenderOutput gt = r.groundTruth(T, K);
  const LandmarkTruth* t = nullptr;
  for (const auto& l : gt.landmarks) {
    if (l.landmark_id == d.id) t = &l;
  }
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->in_front);
  EXPECT_GT(t->visible_fraction, 0.95);
  // Camera at 1.1 m, 2.04 m from the leaf: the top corners are in view, the bottom ones
  // below the image (v = cy + f 1.1 / 2.04 > 480).
  EXPECT_TRUE(t->corners_visible[2]);
  EXPECT_TRUE(t->corners_visible[3]);
  EXPECT_FALSE(t->corners_visible[0]);
  EXPECT_GT(t->corners_px[0].y, 480.0);
  // Leaf 1 m wide at Z = 2 + depth: about 500 / 2.04 = 245 px wide, plus the frame.
  const double Zd = 2.0 + d.depth;
  EXPECT_NEAR(t->corners_px[1].x - t->corners_px[0].x, K.fx * d.width / Zd, 1e-6);
  EXPECT_GE(t->bbox.width, static_cast<int>(K.fx * d.width / Zd) - 2);
  EXPECT_GT(t->pixels, 0.9 * (K.fx * d.width / Zd) * std::min(480.0, K.fy * d.height / Zd) * 0.5);
  // The leaf is blue in the image.
  RenderOptions o;
  o.noise_sigma = 0;
  RenderOutput img;
  r.render(T, K, o, nullptr, &img);
  if (std::getenv("COOP_SIM_DUMP")) {
    cv::imwrite(std::string(std::getenv("COOP_SIM_DUMP")) + "/door.png", img.image);
    Eigen::Isometry3d along = cameraLookingX(3.0, 5.0, 1.1);
    RenderOptions od;
    RenderOutput dump;
    r.render(along, K, od, nullptr, &dump);
    cv::imwrite(std::string(std::getenv("COOP_SIM_DUMP")) + "/corridor.png", dump.image);
    od.night = true;
    r.render(along, K, od, nullptr, &dump);
    cv::imwrite(std::string(std::getenv("COOP_SIM_DUMP")) + "/corridor_night.png", dump.image);
  }
  const cv::Vec3b c = img.image.at<cv::Vec3b>(
      static_cast<int>(0.5 * (t->corners_px[0].y + t->corners_px[3].y)), 320);
  EXPECT_GT(c[0], 2 * c[2]);  // B > 2 R
  // A landmark behind the camera is not visible.
  Eigen::Isometry3d back = T;
  back.linear().col(2) *= -1;
  back.linear().col(0) *= -1;
  const RenderOutput gt2 = r.groundTruth(back, K);
  for (const auto& l : gt2.landmarks) {
    if (l.landmark_id == d.id) {
      EXPECT_EQ(l.pixels, 0);
    }
  }
}

TEST(SimRender, NightIsDarkerAndNoiseIsSeeded) {
  const World w = World::fromGrid(box20(), 3.0);
  const auto K = CameraIntrinsics::centred(640, 480, 500.0);
  Renderer r(w);
  const Eigen::Isometry3d T = cameraLookingX(5.0, 5.0, 1.1);
  RenderOptions day, night;
  night.night = true;
  RenderOutput a, b, c;
  r.render(T, K, day, nullptr, &a);
  r.render(T, K, night, nullptr, &b);
  EXPECT_LT(cv::mean(b.image)[1], 0.6 * cv::mean(a.image)[1]);
  r.render(T, K, day, nullptr, &c);
  EXPECT_EQ(cv::norm(a.image, c.image, cv::NORM_L1), 0.0);  // same seed, same frame
  day.noise_seed = 2;
  r.render(T, K, day, nullptr, &c);
  EXPECT_GT(cv::norm(a.image, c.image, cv::NORM_L1), 0.0);
}
