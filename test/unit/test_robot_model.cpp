// The URDF loader returns the documented mounts of both robots (config/urdf/*.urdf).
#include <gtest/gtest.h>

#include <cmath>

#include "coop_mapping/common/robot_model.h"

using coop_mapping::RobotModel;

namespace {
const std::string kDir = std::string(COOP_SOURCE_DIR) + "/config/urdf/";

RobotModel load(const std::string& name) {
  std::string err;
  auto m = RobotModel::fromFile(kDir + name, &err);
  EXPECT_TRUE(m.has_value()) << err;
  return *m;
}

void expectTranslation(const RobotModel& m, const std::string& link, double x, double y, double z) {
  auto t = m.mount(link);
  ASSERT_TRUE(t.has_value()) << link;
  EXPECT_NEAR(t->translation().x(), x, 1e-9) << link;
  EXPECT_NEAR(t->translation().y(), y, 1e-9) << link;
  EXPECT_NEAR(t->translation().z(), z, 1e-9) << link;
}
}  // namespace

TEST(RobotModel, MasterMounts) {
  RobotModel m = load("odete2_master.urdf");
  EXPECT_EQ(m.rootLink(), "base_link");
  expectTranslation(m, "laser", 0.30, 0.0, 0.30);
  expectTranslation(m, "stereo_left_optical", 0.20, 0.06, 1.10);
  expectTranslation(m, "stereo_right_optical", 0.20, -0.06, 1.10);
  expectTranslation(m, "beacon_left", 0.0, 0.22, 0.75);
  expectTranslation(m, "beacon_right", 0.0, -0.22, 0.75);
  expectTranslation(m, "beacon_head", 0.32, 0.0, 0.75);
  // Optical frame: z forward (= base x), x right (= base -y), y down (= base -z).
  auto opt = m.mount("stereo_left_optical");
  ASSERT_TRUE(opt);
  const Eigen::Matrix3d r = opt->rotation();
  EXPECT_TRUE((r.col(2) - Eigen::Vector3d::UnitX()).norm() < 1e-9) << r;
  EXPECT_TRUE((r.col(0) + Eigen::Vector3d::UnitY()).norm() < 1e-9) << r;
  EXPECT_TRUE((r.col(1) + Eigen::Vector3d::UnitZ()).norm() < 1e-9) << r;
  ASSERT_TRUE(m.wheelDistance());
  EXPECT_NEAR(*m.wheelDistance(), 0.50, 1e-12);
  ASSERT_TRUE(m.baseline("stereo_left_optical", "stereo_right_optical"));
  EXPECT_NEAR(*m.baseline("stereo_left_optical", "stereo_right_optical"), 0.12, 1e-12);
  // The right camera sits at +x (Tx = -f*B convention) in the left optical frame.
  auto lr = m.mount("stereo_right_optical", "stereo_left_optical");
  ASSERT_TRUE(lr);
  EXPECT_NEAR(lr->translation().x(), 0.12, 1e-9);
}

TEST(RobotModel, SlaveMounts) {
  RobotModel m = load("odete2_slave.urdf");
  expectTranslation(m, "laser", 0.30, 0.0, 0.30);
  expectTranslation(m, "rosi", 0.20, 0.0, 0.80);
  expectTranslation(m, "rosi_camera_optical", 0.22, 0.0, 0.95);
  expectTranslation(m, "cube_left", 0.0, 0.22, 1.10);
  expectTranslation(m, "cube_right", 0.0, -0.22, 1.10);
  expectTranslation(m, "cube_head", 0.32, 0.0, 1.10);
  ASSERT_TRUE(m.wheelDistance());
  EXPECT_NEAR(*m.wheelDistance(), 0.50, 1e-12);
  bool found = false;
  for (const auto& j : m.joints()) {
    if (j.joint == "rosi_rotation_joint") {
      found = true;
      EXPECT_EQ(j.type, "continuous");
      EXPECT_TRUE((j.axis - Eigen::Vector3d::UnitX()).norm() < 1e-12);
    }
  }
  EXPECT_TRUE(found);
}

TEST(RobotModel, ErrorsNameTheProblem) {
  std::string err;
  EXPECT_FALSE(RobotModel::fromFile("/nonexistent/robot.urdf", &err));
  EXPECT_NE(err.find("/nonexistent/robot.urdf"), std::string::npos) << err;
  err.clear();
  EXPECT_FALSE(RobotModel::fromXml("<robot name='x'><link name='a'/><joint", &err));
  EXPECT_FALSE(err.empty());
  RobotModel m = load("odete2_master.urdf");
  EXPECT_FALSE(m.mount("no_such_link").has_value());
  EXPECT_FALSE(m.baseline("no_such_link", "laser").has_value());
}

TEST(RobotModel, MountRelativeToAnotherLink) {
  RobotModel m = load("odete2_master.urdf");
  auto t = m.mount("laser", "stereo_link");
  ASSERT_TRUE(t);
  EXPECT_NEAR(t->translation().x(), 0.10, 1e-9);
  EXPECT_NEAR(t->translation().z(), -0.80, 1e-9);
}
