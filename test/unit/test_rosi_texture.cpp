// Texture from the RoSi camera (thesis 6.5.3): a known coloured patch lands on the right
// points, points hidden from the camera get no colour, bad images are rejected.
#include <gtest/gtest.h>

#include <cmath>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/rosi/synthetic_scene.h"
#include "coop_mapping/rosi/texture.h"

using namespace coop_mapping::rosi;

namespace {

const cv::Vec3b kWall(200, 200, 200), kPatch(0, 0, 255), kBox(0, 255, 0);  // bgr

struct Fixture {
  SyntheticScene scene;
  CameraModel cam = makeRosiCamera(640, 480, 70.0 * M_PI / 180.0);
  RangeImage img;
  TextureStats stats;
};

void capture(Fixture* f) {
  std::string err;
  ASSERT_TRUE(
      assembleRangeImage(f->scene.scan(ScanSpec()), GeometryConfig(), &f->img, nullptr, &err))
      << err;
  const cv::Mat bgr = f->scene.render(f->cam);
  ASSERT_TRUE(applyTexture(bgr, f->cam, TextureConfig(), &f->img, &f->stats, &err)) << err;
}

bool isColour(const std::array<uint8_t, 3>& rgb, const cv::Vec3b& bgr) {
  return rgb[0] == bgr[2] && rgb[1] == bgr[1] && rgb[2] == bgr[0];
}

}  // namespace

TEST(RosiTexture, CameraMountMatchesTheUrdf) {
  std::string err;
  auto model = coop_mapping::RobotModel::fromFile(
      std::string(COOP_SOURCE_DIR) + "/config/urdf/odete2_slave.urdf", &err);
  ASSERT_TRUE(model.has_value()) << err;
  auto mount = model->mount("rosi_camera_optical", "rosi");
  ASSERT_TRUE(mount.has_value());
  const CameraModel cam = makeRosiCamera(640, 480, 1.2);
  EXPECT_TRUE(cam.camera_from_rosi.inverse().matrix().isApprox(mount->matrix(), 1e-9))
      << mount->matrix();
}

TEST(RosiTexture, ColouredPatchLandsOnTheRightPoints) {
  Fixture f;
  f.scene.addRoom({-6, -5, -0.8}, {4, 5, 2.2}, kWall);
  Eigen::Isometry3d patch = Eigen::Isometry3d::Identity();
  patch.translation() = Eigen::Vector3d(3.98, 0.3, 0.4);  // on the front wall, 4 m ahead
  f.scene.addBox(patch, {0.02, 0.6, 0.4}, kPatch);
  capture(&f);
  ASSERT_GT(f.stats.coloured, 5000u);
  size_t in_patch = 0, in_patch_red = 0, around = 0, around_red = 0;
  for (size_t k = 0; k < f.img.size(); ++k) {
    if (!f.img.valid[k]) continue;
    const Eigen::Vector3f& p = f.img.points[k];
    if (p.x() < 3.9f) continue;  // front wall and patch only
    const double dy = std::abs(p.y() - 0.3), dz = std::abs(p.z() - 0.4);
    if (dy < 0.3 - 0.02 && dz < 0.2 - 0.02) {  // inside, 2 cm from the border
      ++in_patch;
      EXPECT_TRUE(f.img.coloured[k]) << p.transpose();
      in_patch_red += isColour(f.img.rgb[k], kPatch);
    } else if ((dy > 0.32 || dz > 0.22) && dy < 1.0 && dz < 0.8 && f.img.coloured[k]) {
      ++around;
      around_red += isColour(f.img.rgb[k], kPatch);
    }
  }
  ASSERT_GT(in_patch, 100u);
  EXPECT_EQ(in_patch_red, in_patch);  // every patch point has the patch colour
  ASSERT_GT(around, 200u);
  EXPECT_EQ(around_red, 0u);  // and no point outside it
}

TEST(RosiTexture, PointsHiddenFromTheCameraGetNoColour) {
  Fixture f;
  f.scene.addRoom({-6, -5, -0.8}, {4, 5, 2.2}, kWall);
  // A box 2 m ahead; the camera 15 cm above the scanner sees the wall behind it differently.
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
  box.translation() = Eigen::Vector3d(2.0, 0.0, -0.1);
  f.scene.addBox(box, {0.3, 0.8, 0.6}, kBox);
  capture(&f);
  const Eigen::Vector3d cam_o = f.cam.camera_from_rosi.inverse().translation();
  size_t hidden = 0, hidden_uncoloured = 0, visible = 0, visible_coloured = 0, wrong = 0;
  for (size_t k = 0; k < f.img.size(); ++k) {
    if (!f.img.valid[k] || f.img.pixel_u[k] < 0.0f) continue;  // in the camera's view only
    const Eigen::Vector3d p = f.img.points[k].cast<double>();
    const Eigen::Vector3d d = (p - cam_o).normalized();
    double t = 0.0;
    f.scene.raycast(cam_o, d, 1e3, &t);
    const double dist = (p - cam_o).norm();
    if (t < dist - 0.05) {  // ground truth: the camera sees something nearer
      ++hidden;
      hidden_uncoloured += !f.img.coloured[k];
      if (f.img.coloured[k] && isColour(f.img.rgb[k], kBox)) ++wrong;
    } else if (t > dist - 0.01) {
      ++visible;
      visible_coloured += f.img.coloured[k];
    }
  }
  ASSERT_GT(hidden, 200u);  // the geometry really produces hidden points
  EXPECT_GT(f.stats.occluded, 0u);
  EXPECT_GE(static_cast<double>(hidden_uncoloured), 0.95 * hidden);
  EXPECT_LE(static_cast<double>(wrong), 0.02 * hidden);  // the box's colour is not on the wall
  EXPECT_GE(static_cast<double>(visible_coloured), 0.97 * visible);
}

TEST(RosiTexture, WrongImageIsRejected) {
  Fixture f;
  f.scene.addRoom({-6, -5, -0.8}, {4, 5, 2.2}, kWall);
  std::string err;
  ASSERT_TRUE(
      assembleRangeImage(f.scene.scan(ScanSpec()), GeometryConfig(), &f.img, nullptr, &err));
  cv::Mat small(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_FALSE(applyTexture(small, f.cam, TextureConfig(), &f.img, nullptr, &err));
  EXPECT_NE(err.find("320x240"), std::string::npos) << err;
  cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(0));
  EXPECT_FALSE(applyTexture(grey, f.cam, TextureConfig(), &f.img, nullptr, &err));
  CameraModel bad = f.cam;
  bad.K(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(applyTexture(f.scene.render(f.cam), bad, TextureConfig(), &f.img, nullptr, &err));
}
