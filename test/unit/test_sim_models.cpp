// Vehicle (eq. A.4-A.8) and LMS200 (Table B.3) models, robot shapes from the URDF.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "coop_mapping/sim/diff_drive.h"
#include "coop_mapping/sim/lms200.h"
#include "coop_mapping/sim/robot_shape.h"

using namespace coop_mapping::sim;

TEST(SimDiffDrive, A4RoundTrip) {
  const double D = 0.5;
  const WheelSpeeds u = twistToWheels(0.3, 0.4, D);
  EXPECT_NEAR(u.right, 0.3 + 0.1, 1e-12);
  EXPECT_NEAR(u.left, 0.3 - 0.1, 1e-12);
  double v, w;
  wheelsToTwist(u, D, &v, &w);
  EXPECT_NEAR(v, 0.3, 1e-12);
  EXPECT_NEAR(w, 0.4, 1e-12);
}

// Integrate known constant wheel speeds with eq. A.5 and compare to the closed-form arc.
// The midpoint step moves dT v along the chord direction instead of the chord length
// 2 v / w sin(w dT / 2); the per-step error is v dT (w dT)^2 / 24, so after N steps the
// position error is bounded by N v dT (w dT)^2 / 24 (plus rounding).
TEST(SimDiffDrive, A5MatchesClosedFormArc) {
  const double D = 0.5, dt = 0.02;
  const WheelSpeeds u{0.35, 0.25};  // right, left
  double v, w;
  wheelsToTwist(u, D, &v, &w);
  Pose2 p{1.0, -2.0, 0.3};
  const int N = 1500;  // 30 s: more than a full circle
  for (int i = 0; i < N; ++i) p = integrateA5(p, v, w, dt);
  const double T = N * dt, th0 = 0.3;
  const double xe = 1.0 + v / w * (std::sin(th0 + w * T) - std::sin(th0));
  const double ye = -2.0 - v / w * (std::cos(th0 + w * T) - std::cos(th0));
  const double bound = N * v * dt * (w * dt) * (w * dt) / 24.0 + 1e-9;
  EXPECT_LT(std::hypot(p.x - xe, p.y - ye), bound);
  EXPECT_NEAR(wrapAngle(p.theta - (th0 + w * T)), 0.0, 1e-9);
  // Straight line (w = 0) is exact.
  Pose2 q{0, 0, M_PI / 6};
  for (int i = 0; i < 100; ++i) q = integrateA5(q, 0.2, 0.0, 0.05);
  EXPECT_NEAR(q.x, 1.0 * std::cos(M_PI / 6), 1e-12);
  EXPECT_NEAR(q.y, 1.0 * std::sin(M_PI / 6), 1e-12);
}

TEST(SimDiffDrive, SpeedLimit) {
  DiffDriveConfig c;
  DiffDrive d(c, 1);
  double v = 3.0, w = 0.0;
  d.limit(&v, &w);
  EXPECT_NEAR(v, 1.2, 1e-12);
  v = 1.2;
  w = 1.0;  // right wheel would be 1.45 m/s: both scaled, curvature kept
  d.limit(&v, &w);
  const WheelSpeeds u = twistToWheels(v, w, c.wheel_distance);
  EXPECT_NEAR(std::max(std::abs(u.left), std::abs(u.right)), 1.2, 1e-12);
  EXPECT_NEAR(w / v, 1.0 / 1.2, 1e-12);
}

// Wheel noise (eq. A.8): the (v, w) of measured wheel speeds have variances sigma^2/2 and
// 2 sigma^2/D^2. Mean within 3 standard errors, sigma within 3 standard errors of a sample
// std (sigma / sqrt(2n)), over 10,000 samples.
TEST(SimDiffDrive, A8NoiseStatistics) {
  DiffDriveConfig c;
  c.wheel_sigma = 0.03;
  DiffDrive d(c, 42);
  const int n = 10000;
  std::vector<double> vs(n), ws(n);
  const WheelSpeeds truth = twistToWheels(0.2, 0.1, c.wheel_distance);
  for (int i = 0; i < n; ++i) wheelsToTwist(d.measure(truth), c.wheel_distance, &vs[i], &ws[i]);
  auto stats = [](const std::vector<double>& x, double* mean, double* sd) {
    *mean = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
    double s = 0;
    for (double e : x) s += (e - *mean) * (e - *mean);
    *sd = std::sqrt(s / (x.size() - 1));
  };
  const Eigen::Matrix2d U = controlCovarianceA8(c.wheel_sigma, c.wheel_distance);
  double m, s;
  stats(vs, &m, &s);
  const double sv = std::sqrt(U(0, 0));
  EXPECT_NEAR(m, 0.2, 3 * sv / std::sqrt(n));
  EXPECT_NEAR(s, sv, 3 * sv / std::sqrt(2.0 * n));
  stats(ws, &m, &s);
  const double sw = std::sqrt(U(1, 1));
  EXPECT_NEAR(m, 0.1, 3 * sw / std::sqrt(n));
  EXPECT_NEAR(s, sw, 3 * sw / std::sqrt(2.0 * n));
}

TEST(SimDiffDrive, OdometryCovarianceGrows) {
  DiffDriveConfig c;
  DiffDrive d(c, 3);
  for (int i = 0; i < 100; ++i) d.odometryStep(d.measure(twistToWheels(0.2, 0.0, 0.5)), 0.02);
  EXPECT_NEAR(d.odomPose().x, 0.4, 0.05);
  const Eigen::Matrix3d P = d.odomCovariance();
  EXPECT_GT(P(0, 0), 0.0);
  EXPECT_GT(P(2, 2), 0.0);
  // Heading variance after N steps of (dT)^2 * 2 sigma^2 / D^2 each.
  EXPECT_NEAR(P(2, 2), 100 * 0.02 * 0.02 * 2 * 0.02 * 0.02 / 0.25, 1e-12);
}

// LMS200 range noise: mean = ideal + systematic offset (|offset| <= 15 mm), sigma = 5 mm.
TEST(SimLms200, NoiseStatistics) {
  Lms200Config c;
  c.range_resolution = 0.0;  // the 10 mm output rounding would hide the 5 mm sigma
  Lms200Noise noise(c, 7);
  EXPECT_LE(std::abs(noise.systematicOffset()), 0.015);
  const int n = 10000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double r = noise.apply(5.0);
    sum += r;
    sum2 += r * r;
  }
  const double mean = sum / n, sd = std::sqrt((sum2 - n * mean * mean) / (n - 1));
  EXPECT_NEAR(mean, 5.0 + noise.systematicOffset(), 3 * 0.005 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.005, 3 * 0.005 / std::sqrt(2.0 * n));
  // Offsets of many scanners are uniform in +-15 mm: mean 0, sd 15 / sqrt(3) mm.
  double osum = 0;
  for (uint32_t s = 0; s < 2000; ++s) osum += Lms200Noise(c, s).systematicOffset();
  EXPECT_NEAR(osum / 2000, 0.0, 3 * 0.015 / std::sqrt(3.0) / std::sqrt(2000.0));
  EXPECT_TRUE(std::isinf(noise.apply(100.0)));
  // Output resolution 10 mm.
  Lms200Config q;
  Lms200Noise qn(q, 1);
  const double r = qn.apply(3.0);
  EXPECT_NEAR(std::round(r * 100) / 100, r, 1e-6);
  EXPECT_EQ(q.beams(), 361);
}

TEST(SimRobotShape, FromUrdf) {
  std::string err;
  const auto m = RobotShape::fromUrdfFile(
      std::string(COOP_SOURCE_DIR) + "/config/urdf/odete2_master.urdf", &err);
  ASSERT_TRUE(m) << err;
  int beacons = 0;
  for (const auto& p : m->parts) beacons += p.material == Material::BEACON;
  EXPECT_EQ(beacons, 3);
  EXPECT_NEAR(m->collision_radius, 0.40, 1e-9);
  const auto s = RobotShape::fromUrdfFile(
      std::string(COOP_SOURCE_DIR) + "/config/urdf/odete2_slave.urdf", &err);
  ASSERT_TRUE(s) << err;
  int axle = 0, head = 0;
  for (const auto& p : s->parts) {
    axle += p.material == Material::CUBE_AXLE;
    if (p.material == Material::CUBE_HEAD) {
      ++head;
      EXPECT_NEAR(p.centre.x(), 0.32, 1e-9);
      EXPECT_NEAR(p.z0, 1.04, 1e-9);
      EXPECT_EQ(p.colour.r, 255);
    }
  }
  EXPECT_EQ(axle, 2);
  EXPECT_EQ(head, 1);
  // Placed at a pose: the head cube is 0.32 m ahead.
  const auto placed = s->placed(Pose2{1, 2, M_PI / 2}, 4);
  for (const auto& p : placed) {
    EXPECT_EQ(p.robot_id, 4);
    if (p.material == Material::CUBE_HEAD) {
      EXPECT_NEAR(p.centre.x(), 1.0, 1e-9);
      EXPECT_NEAR(p.centre.y(), 2.32, 1e-9);
    }
  }
  EXPECT_FALSE(RobotShape::fromUrdfFile("/nonexistent.urdf", &err));
  EXPECT_NE(err.find("/nonexistent.urdf"), std::string::npos);
}
