// RoSi II simulation (thesis 6.5.1): point count, hand-computed points, in-line rotation.
#include <gtest/gtest.h>

#include <cmath>

#include "coop_mapping/sim/rosi_scanner.h"
#include "coop_test/sim_plans.h"

using namespace coop_mapping::sim;

namespace {
using coop_test::box20;
RosiConfig exact() {
  RosiConfig c;
  c.sigma = 0;
  c.systematic_max = 0;
  c.range_resolution = 0;
  return c;
}
}  // namespace

TEST(SimRosi, PointCountOfAFullRangeImage) {
  const RosiConfig c;
  EXPECT_EQ(c.pointsPerLine(), 401);
  EXPECT_EQ(c.linesPerScan(), 120);  // half a turn at pi/6 rad/s, 20 lines/s
  EXPECT_NEAR(c.scanDuration(), 6.0, 1e-12);
  const World w = World::fromGrid(box20(), 3.0);
  RosiScanner s(c, 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(5, 5, 0.8);
  std::vector<RosiLineScan> lines;
  s.fullScan(w, T, 0.0, nullptr, &lines);
  size_t points = 0, finite = 0;
  for (const auto& l : lines) {
    points += l.ranges.size();
    for (float r : l.ranges) finite += std::isfinite(r);
  }
  EXPECT_EQ(points, 48120u);
  EXPECT_EQ(finite, points);  // a closed room: every beam returns
  EXPECT_NEAR(lines.back().rotation_angle, 119 * (M_PI / 6) / 20, 1e-12);
  EXPECT_NEAR(lines[10].time_offset, 0.5, 1e-12);
}

TEST(SimRosi, HandComputedPoints) {
  const World w = World::fromGrid(box20(), 3.0);
  RosiScanner s(exact(), 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(5, 5, 0.8);
  RosiLineScan line;
  // Point 200 (alpha = 0) looks along the rotation axis: the wall at x = 19.8.
  s.scanLine(w, T, 0.0, nullptr, &line);
  EXPECT_NEAR(s.alpha(200), 0.0, 1e-12);
  EXPECT_NEAR(line.ranges[200], 14.8, 1e-5);
  // Point 400 (alpha = +50 deg) at the end of the line: beta = RG t_s = pi/6 * 0.02 rad.
  // Direction (cos a, sin a cos b, sin a sin b): the wall y = 9.8 at 4.8 / (sin a cos b).
  const double a = 50 * M_PI / 180, b = M_PI / 6 * 0.02;
  EXPECT_NEAR(s.betaAt(0.0, 400), b, 1e-15);
  EXPECT_NEAR(line.ranges[400], 4.8 / (std::sin(a) * std::cos(b)), 1e-5);
  // At beta = pi/2 the same point looks up 50 deg: the ceiling (z = 3) at 2.2 / sin a.
  s.scanLine(w, T, M_PI / 2 - b, nullptr, &line);
  EXPECT_NEAR(line.ranges[400], 2.2 / std::sin(a), 1e-5);
  EXPECT_NEAR(line.intensities[400], remission(Material::CEILING), 1e-6);
  // Point 0 (alpha = -50 deg) at beta = pi/2: the floor at 0.8 / sin a.
  s.scanLine(w, T, M_PI / 2, nullptr, &line);
  EXPECT_NEAR(line.ranges[0], 0.8 / std::sin(a), 1e-5);
}

TEST(SimRosi, BeaconsHaveHighRemission) {
  const World w = World::fromGrid(box20(), 3.0);
  RosiScanner s(exact(), 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(5, 5, 0.8);
  std::vector<Primitive> beacon(1);
  beacon[0].kind = Primitive::CYLINDER;
  beacon[0].centre = Eigen::Vector2d(8, 5);
  beacon[0].radius = 0.03;
  beacon[0].z0 = 0.65;
  beacon[0].z1 = 0.85;
  beacon[0].material = Material::BEACON;
  RosiLineScan line;
  s.scanLine(w, T, 0.0, &beacon, &line);
  EXPECT_NEAR(line.ranges[200], 3.0 - 0.03, 1e-5);
  EXPECT_GT(line.intensities[200], 0.9f);
  EXPECT_LT(line.intensities[100], 0.8f);
}
