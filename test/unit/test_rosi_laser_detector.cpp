// Laser robot detector (thesis 5.3.2, Alg. 5.1): a master's three beacons in a simulated
// RoSi scan give its pose relative to the slave within 1 cm and 1 degree.
#include <gtest/gtest.h>

#include <cmath>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/rosi/laser_detector.h"
#include "coop_mapping/rosi/synthetic_scene.h"

using namespace coop_mapping::rosi;

namespace {

struct Models {
  BeaconLayout layout;
  Eigen::Isometry3d base_from_rosi = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d master_beacon[3];  // left, right, head in the master base frame
};

Models loadModels() {
  Models m;
  std::string err;
  const std::string dir = std::string(COOP_SOURCE_DIR) + "/config/urdf/";
  auto master = coop_mapping::RobotModel::fromFile(dir + "odete2_master.urdf", &err);
  auto slave = coop_mapping::RobotModel::fromFile(dir + "odete2_slave.urdf", &err);
  EXPECT_TRUE(master && slave) << err;
  const char* names[3] = {"beacon_left", "beacon_right", "beacon_head"};
  for (int k = 0; k < 3; ++k) m.master_beacon[k] = *master->mount(names[k]);
  m.layout.left = m.master_beacon[0].translation().head<2>();
  m.layout.right = m.master_beacon[1].translation().head<2>();
  m.layout.head = m.master_beacon[2].translation().head<2>();
  m.base_from_rosi = *slave->mount("rosi");
  return m;
}

// The master at (x, y, theta) in the slave's base frame: body + beacons (r 3 cm, 20 cm tall).
SyntheticScene masterScene(const Models& m, double x, double y, double theta) {
  SyntheticScene s;
  const Eigen::Isometry3d rosi_from_base = m.base_from_rosi.inverse();
  s.addRoom({-6, -6, -0.8}, {10, 6, 2.2}, {200, 200, 200}, 0.25f);  // floor = base z 0
  Eigen::Isometry3d master = Eigen::Isometry3d::Identity();
  master.translation() = Eigen::Vector3d(x, y, 0.0);
  master.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Body (URDF visual box 0.70 x 0.55 x 0.40 at (0.05, 0, 0.25)), ordinary remission.
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.translation() = Eigen::Vector3d(0.05, 0, 0.25);
  s.addBox(rosi_from_base * master * body, {0.70, 0.55, 0.40}, {128, 128, 128}, 0.3f);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d c = rosi_from_base * master * m.master_beacon[k].translation();
    s.addCylinder(c - Eigen::Vector3d(0, 0, 0.10), 0.03, 0.20, {255, 255, 255}, 1.0f);
  }
  return s;
}

}  // namespace

TEST(RosiLaserDetector, CircleFitRecoversTheBeaconAxis) {
  std::vector<Eigen::Vector2d> pts;  // near half of a 3 cm circle centred at (3, 1)
  const Eigen::Vector2d c(3.0, 1.0);
  const double view = std::atan2(-c.y(), -c.x());
  for (int k = -8; k <= 8; ++k) {
    const double a = view + k * (M_PI / 2.0) / 9.0;
    pts.push_back(c + 0.03 * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  EXPECT_LT((fitCircleCentre(pts, 0.03) - c).norm(), 1e-5);
}

TEST(RosiLaserDetector, MasterPoseWithin1cmAnd1Degree) {
  const Models m = loadModels();
  const struct {
    double x, y, theta;
  } poses[] = {{3.0, 0.0, 0.0},           {3.5, 0.6, 0.5}, {2.8, -0.5, -0.8},
               {4.0, 0.3, M_PI * 0.75},    // 135 deg: Alg. 5.1's opposite-direction case
               {3.2, -0.4, -M_PI * 0.75},  // -135 deg
               {3.0, 0.2, M_PI / 2.0}};
  for (const auto& p : poses) {
    const SyntheticScene scene = masterScene(m, p.x, p.y, p.theta);
    ScanSpec spec;
    spec.noise_sigma = 0.005;  // LMS200 statistical error (Table B.3)
    spec.seed = 11;
    RangeImage img;
    std::string err;
    ASSERT_TRUE(assembleRangeImage(scene.scan(spec), GeometryConfig(), &img, nullptr, &err));
    const auto centres = detectBeacons(img, m.base_from_rosi, m.layout, BeaconDetectorConfig());
    ASSERT_EQ(centres.size(), 3u) << "pose " << p.x << " " << p.y << " " << p.theta;
    std::vector<Eigen::Vector2d> xy;
    for (const auto& c : centres) xy.push_back(c.head<2>());
    const auto pose = poseFromBeacons(xy, m.layout, BeaconDetectorConfig(), &err);
    ASSERT_TRUE(pose.has_value()) << err;
    EXPECT_LT(std::hypot(pose->x - p.x, pose->y - p.y), 0.01)
        << "pose " << p.x << " " << p.y << " " << p.theta << " got " << pose->x << " " << pose->y;
    EXPECT_LT(std::abs(std::remainder(pose->theta - p.theta, 2 * M_PI)), M_PI / 180.0)
        << "theta " << p.theta << " got " << pose->theta;
  }
}

TEST(RosiLaserDetector, WrongBeaconSetsAreRejected) {
  const Models m = loadModels();
  std::string err;
  EXPECT_FALSE(poseFromBeacons({{3, 0}, {3, 0.44}}, m.layout, BeaconDetectorConfig(), &err));
  EXPECT_NE(err.find("found 2"), std::string::npos) << err;
  // Three bright points that are not the beacon triangle.
  EXPECT_FALSE(
      poseFromBeacons({{3, 0}, {3, 1.0}, {4, 0.5}}, m.layout, BeaconDetectorConfig(), &err));
  EXPECT_NE(err.find("does not match"), std::string::npos) << err;
}
