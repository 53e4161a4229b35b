// Visual robot detector (thesis 5.3.1, Alg. 5.1) on noise-free synthetic renders of the
// slave's cube target; the camera mount comes from the master's URDF.
#include <gtest/gtest.h>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/features/robot_detector.h"
#include "coop_mapping/features/synthetic_scene.h"

using namespace coop_mapping::features;
namespace sy = coop_mapping::features::synth;

namespace {

Eigen::Isometry3d cameraMount() {
  std::string err;
  auto model = coop_mapping::RobotModel::fromFile(
      std::string(COOP_SOURCE_DIR) + "/config/urdf/odete2_master.urdf", &err);
  EXPECT_TRUE(model) << err;
  auto m = model->mount("stereo_left_optical");
  EXPECT_TRUE(m);
  return *m;
}

RobotDetectorConfig slaveConfig() {
  std::string err;
  auto slave = coop_mapping::RobotModel::fromFile(
      std::string(COOP_SOURCE_DIR) + "/config/urdf/odete2_slave.urdf", &err);
  EXPECT_TRUE(slave) << err;
  RobotDetectorConfig c;
  c.cube_left = slave->mount("cube_left")->translation();
  c.cube_right = slave->mount("cube_right")->translation();
  c.cube_head = slave->mount("cube_head")->translation();
  return c;
}

double angleError(double a, double b) {
  return std::fabs(std::atan2(std::sin(a - b), std::cos(a - b)));
}

}  // namespace

TEST(FeaturesRobotDetector, Alg51QuadrantsFromTheHeadPoint) {
  const RobotDetectorConfig cfg;
  for (double th :
       {0.0, M_PI / 4, -M_PI / 4, 3 * M_PI / 4, -3 * M_PI / 4, M_PI / 2, -M_PI / 2, M_PI - 0.01}) {
    const Eigen::Rotation2Dd R(th);
    const Eigen::Vector2d base(4.0, -1.0);
    auto w = [&](const Eigen::Vector3d& c) {
      const Eigen::Vector2d p = base + R * c.head<2>();
      return Eigen::Vector3d(p.x(), p.y(), c.z());
    };
    double x, y, t;
    // Left/right given in the "wrong" order on purpose: Alg. 5.1 decides which is which.
    ASSERT_TRUE(
        poseFromCubes(w(cfg.cube_right), w(cfg.cube_left), w(cfg.cube_head), cfg, &x, &y, &t));
    EXPECT_NEAR(x, 4.0, 1e-9);
    EXPECT_NEAR(y, -1.0, 1e-9);
    EXPECT_LT(angleError(t, th), 1e-9) << "theta " << th;
  }
}

TEST(FeaturesRobotDetector, PoseWithin5mmAnd2DegOnNoiseFreeRenders) {
  const Eigen::Isometry3d mount = cameraMount();
  const RobotDetectorConfig cfg = slaveConfig();
  const RobotDetector det(cfg, mount);
  const StereoCamera cam;
  struct Case {
    double x, y, th;
  };
  // 2.5-6.5 m (5.3.1), headings as in Fig. 5.7/5.8 (0, +-135, 175 deg) where no cube hides
  // another one in the image (an overlap gives no detection, tested below).
  const std::vector<Case> cases = {
      {2.6, 0.0, 0.0},  {2.6, 0.0, 175 * M_PI / 180}, {3.5, -1.0, -3 * M_PI / 4},
      {3.5, 0.0, 0.0},  {3.5, 1.0, 3 * M_PI / 4},     {4.5, -1.0, 175 * M_PI / 180},
      {4.5, 0.0, 0.0},  {5.5, 0.0, 175 * M_PI / 180}, {5.5, 1.0, 0.0},
      {5.5, -1.0, 0.0}, {6.3, 0.0, 175 * M_PI / 180}, {6.3, -1.0, 0.0},
      {6.3, 1.0, 0.0}};
  double worst_pos = 0, worst_ang = 0;
  for (const Case& c : cases) {
    sy::Scene s;
    s.walls.push_back(
        {Eigen::Vector2d(12, -10), Eigen::Vector2d(12, 10), 2.8, cv::Scalar(205, 215, 220)});
    s.robots.push_back({c.x, c.y, c.th});
    cv::Mat l, r;
    sy::render(s, cam, mount, &l, &r);
    std::string why;
    const std::vector<RobotDetection> d = det.detect(l, r, cam, &why);
    ASSERT_EQ(d.size(), 1u) << "case " << c.x << "," << c.y << "," << c.th << ": " << why;
    const double pe = std::hypot(d[0].x - c.x, d[0].y - c.y), ae = angleError(d[0].theta, c.th);
    // 5 mm (thesis 5.3.1) up to 5.5 m. Beyond, the depth error grows with Z^2 / (f B):
    // at 6.3 m a centroid disparity error of 0.02 px (anti-aliasing of the render) is 12 mm.
    const double bound = c.x <= 5.5 ? 0.005 : 0.015;
    EXPECT_LT(pe, bound) << "case " << c.x << "," << c.y << "," << c.th;
    EXPECT_LT(ae, 2.0 * M_PI / 180) << "case " << c.x << "," << c.y << "," << c.th;
    EXPECT_NEAR(d[0].range, std::hypot(c.x, c.y), 0.02);
    // The covariance is a proper one.
    EXPECT_GT(d[0].covariance.determinant(), 0);
    if (c.x <= 5.5) worst_pos = std::max(worst_pos, pe);
    worst_ang = std::max(worst_ang, ae);
  }
  RecordProperty("worst_position_error_mm", std::to_string(worst_pos * 1000));
  RecordProperty("worst_heading_error_deg", std::to_string(worst_ang * 180 / M_PI));
}

TEST(FeaturesRobotDetector, NoDetectionOutOfRangeOrWithACubeHidden) {
  const Eigen::Isometry3d mount = cameraMount();
  const RobotDetector det(slaveConfig(), mount);
  const StereoCamera cam;
  sy::Scene s;
  s.walls.push_back(
      {Eigen::Vector2d(12, -10), Eigen::Vector2d(12, 10), 2.8, cv::Scalar(205, 215, 220)});
  s.robots.push_back({8.0, 0.0, 0.0});  // beyond 6.5 m
  cv::Mat l, r;
  sy::render(s, cam, mount, &l, &r);
  std::string why;
  EXPECT_TRUE(det.detect(l, r, cam, &why).empty());
  EXPECT_NE(why.find("range"), std::string::npos) << why;
  // A pillar hides the head cube: no detection (Alg. 5.1 waits for the next frame).
  sy::Scene h;
  h.walls = s.walls;
  h.robots.push_back({4.0, 0.0, 0.0});
  h.boxes.push_back({Eigen::Vector3d(3.0, -0.06, 1.1), Eigen::Vector3d(0.1, 0.2, 0.4), 0,
                     cv::Scalar(90, 90, 90), false});
  sy::render(h, cam, mount, &l, &r);
  why.clear();
  EXPECT_TRUE(det.detect(l, r, cam, &why).empty());
  EXPECT_FALSE(why.empty());
  // Two slaves in one view: both found.
  sy::Scene two;
  two.walls = s.walls;
  two.robots.push_back({3.5, -1.0, -3 * M_PI / 4});
  two.robots.push_back({5.5, 1.0, 0.0});
  sy::render(two, cam, mount, &l, &r);
  EXPECT_EQ(det.detect(l, r, cam, &why).size(), 2u) << why;
}
