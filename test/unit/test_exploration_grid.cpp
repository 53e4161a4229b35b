// Occupancy grid (thesis 4.2.1): classification by the prior, scan insertion against a
// ray-cast ground truth, nav_msgs encoding, edge map reconstruction (5.2.1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "coop_mapping/exploration/occupancy_grid.h"
#include "exploration_test_util.h"

using namespace coop_mapping::exploration;
using testing_util::SegmentWorld;

namespace {
GridParams roomParams() {
  GridParams p;
  p.width = 200;
  p.height = 160;
  p.resolution = 0.05;
  p.origin_x = -2.0;
  p.origin_y = -2.0;
  return p;
}
}  // namespace

TEST(ExplorationGrid, ClassesFollowThePriorThreshold) {
  GridParams p;
  p.width = 3;
  p.height = 1;
  p.prior = 0.3;
  OccupancyGrid g(p);
  g.setLogOdds(0, 0, -0.5f);
  g.setLogOdds(2, 0, 0.5f);
  EXPECT_EQ(g.classify(0, 0), CellClass::OPEN);
  EXPECT_EQ(g.classify(1, 0), CellClass::UNKNOWN);
  EXPECT_EQ(g.classify(2, 0), CellClass::OCCUPIED);
  EXPECT_LT(g.probability(0, 0), 0.3);
  EXPECT_NEAR(g.probability(1, 0), 0.3, 1e-12);
  EXPECT_GT(g.probability(2, 0), 0.3);
  const auto enc = g.toInt8();
  EXPECT_EQ(enc[1], -1);
  EXPECT_LT(enc[0], 30);
  EXPECT_GT(enc[2], 30);
  OccupancyGrid back(p);
  ASSERT_TRUE(back.fromInt8(enc));
  for (int x = 0; x < 3; ++x) EXPECT_EQ(back.classify(x, 0), g.classify(x, 0)) << x;
  EXPECT_FALSE(back.fromInt8(std::vector<int8_t>(2, 0)));
}

TEST(ExplorationGrid, WorldCellConversionIsConsistent) {
  OccupancyGrid g(roomParams());
  const Cell c = g.worldToCell(Point2D{0.0, 0.0});
  EXPECT_EQ(c.x, 40);
  EXPECT_EQ(c.y, 40);
  const Point2D w = g.cellToWorld(c);
  EXPECT_NEAR(w.x, 0.025, 1e-12);
  EXPECT_NEAR(w.y, 0.025, 1e-12);
  EXPECT_FALSE(g.inBounds(g.worldToCell(Point2D{-2.1, 0.0})));
}

TEST(ExplorationGrid, SingleRayMarksCrossedCellsFreeAndEndOccupied) {
  OccupancyGrid g(roomParams());
  g.insertRay(Point2D{0.01, 0.01}, Point2D{1.01, 0.01}, true);
  const Cell a = g.worldToCell(Point2D{0.01, 0.01});
  for (int x = a.x; x < a.x + 20; ++x) EXPECT_EQ(g.classify(x, a.y), CellClass::OPEN) << x;
  EXPECT_EQ(g.classify(a.x + 20, a.y), CellClass::OCCUPIED);
  EXPECT_EQ(g.classify(a.x + 21, a.y), CellClass::UNKNOWN);
  EXPECT_EQ(g.classify(a.x, a.y + 1), CellClass::UNKNOWN);
}

// A convex 6 x 4 m room seen from inside with two LMS200-like scans (361 beams over 180 deg each,
// back to back): compare with the analytic ray cast.
TEST(ExplorationGrid, ScanInsertionMatchesRayCastGroundTruth) {
  SegmentWorld world;
  world.box(0.0, 0.0, 6.0, 4.0);
  world.min_x = 0;
  world.min_y = 0;
  world.max_x = 6;
  world.max_y = 4;
  OccupancyGrid g(roomParams());
  const Pose2D pose{2.0, 1.7, 0.3};
  for (double turn : {0.0, M_PI}) {
    const Pose2D p{pose.x, pose.y, pose.theta + turn};
    const LaserScan2D scan = world.scan(p, 361, M_PI, 8.0);
    EXPECT_EQ(g.insertScan(p, scan), 361);
    // every beam end is an occupied cell, every cell well before it is open
    int bad_end = 0, bad_free = 0, checked = 0;
    for (int i = 0; i < 361; ++i) {
      const double a = p.theta + scan.angle_min + i * scan.angle_increment;
      const double r = scan.ranges[i];
      ASSERT_TRUE(std::isfinite(r));
      const Cell e = g.worldToCell(Point2D{p.x + r * std::cos(a), p.y + r * std::sin(a)});
      bad_end += g.classify(e.x, e.y) != CellClass::OCCUPIED;
      for (double t = 0.0; t < r - 0.15; t += 0.025) {
        const Cell c = g.worldToCell(Point2D{p.x + t * std::cos(a), p.y + t * std::sin(a)});
        ++checked;
        bad_free += g.classify(c.x, c.y) != CellClass::OPEN;
      }
    }
    EXPECT_LE(bad_end, 2);  // a beam end in a corner may be crossed by more beams than hit it
    EXPECT_LT(bad_free, checked / 200) << "cells on beams not open";
  }
  // Interior (1 cell margin) is open, the outside untouched.
  const auto free = world.freeMask(g, Point2D{pose.x, pose.y}, 0.08);
  EXPECT_GT(g.exploredFraction(free), 0.995);
  int outside_touched = 0;
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x) {
      const Point2D c = g.cellToWorld(Cell{x, y});
      const bool outside = c.x < -0.1 || c.y < -0.1 || c.x > 6.1 || c.y > 4.1;
      if (outside && g.classify(x, y) != CellClass::UNKNOWN) ++outside_touched;
    }
  EXPECT_EQ(outside_touched, 0);
}

TEST(ExplorationGrid, BadBeamsAreSkippedAndMissesClearUpToRangeMax) {
  OccupancyGrid g(roomParams());
  LaserScan2D s;
  s.angle_min = 0.0;
  s.angle_increment = 0.5 * M_PI;
  s.range_min = 0.1;
  s.range_max = 2.0;
  s.ranges = {std::numeric_limits<float>::quiet_NaN(), 0.05f,
              std::numeric_limits<float>::infinity(), 1.0f};
  EXPECT_EQ(g.insertScan(Pose2D{0.01, 0.01, 0.0}, s), 2);
  // beam 2 (angle pi, a miss): free up to 2 m, no occupied cell
  const Cell far = g.worldToCell(Point2D{0.01 - 1.99, 0.01});
  EXPECT_EQ(g.classify(far.x, far.y), CellClass::OPEN);
  // beam 3 (angle 3pi/2): hit at 1 m
  const Cell hit = g.worldToCell(Point2D{0.01, 0.01 - 1.0});
  EXPECT_EQ(g.classify(hit.x, hit.y), CellClass::OCCUPIED);
  // beam 0 (NaN) and 1 (below range_min) did nothing along +x / +y
  const Cell px = g.worldToCell(Point2D{0.5, 0.01});
  const Cell py = g.worldToCell(Point2D{0.01, 0.5});
  EXPECT_EQ(g.classify(px.x, px.y), CellClass::UNKNOWN);
  EXPECT_EQ(g.classify(py.x, py.y), CellClass::UNKNOWN);
  EXPECT_EQ(g.insertScan(Pose2D{std::nan(""), 0.0, 0.0}, s), 0);
}

TEST(ExplorationGrid, EdgeMapReconstructsTheSendersScan) {
  SegmentWorld world;
  world.box(0.0, 0.0, 6.0, 4.0);
  const Pose2D pose{3.0, 2.0, 0.0};
  const LaserScan2D scan = world.scan(pose, 361, M_PI, 8.0);
  OccupancyGrid direct(roomParams()), via_edges(roomParams());
  direct.insertScan(pose, scan);
  EdgeMapData em;
  appendScanToEdgeMap(pose, scan, 0.05, &em);
  EXPECT_GT(em.obstacles.size(), 100u);
  EXPECT_LE(em.obstacles.size(), 361u);
  via_edges.insertEdgeMap(Point2D{pose.x, pose.y}, em.obstacles, em.free_ends);
  size_t agree = 0, known = 0;
  for (int y = 0; y < direct.height(); ++y)
    for (int x = 0; x < direct.width(); ++x) {
      if (direct.classify(x, y) == CellClass::UNKNOWN) continue;
      ++known;
      agree += direct.classify(x, y) == via_edges.classify(x, y);
    }
  EXPECT_GT(static_cast<double>(agree) / known, 0.97);
}

TEST(ExplorationGrid, FuseAddsEvidenceOnlyForSameLayout) {
  OccupancyGrid a(roomParams()), b(roomParams());
  b.setLogOdds(5, 5, -1.0f);
  ASSERT_TRUE(a.fuse(b));
  EXPECT_EQ(a.classify(5, 5), CellClass::OPEN);
  GridParams other = roomParams();
  other.width = 10;
  EXPECT_FALSE(a.fuse(OccupancyGrid(other)));
}

// clearTrail(): Occupied cells within the radius of the driven segment become weakly Open
// (one hit makes them Occupied again); Unknown and Open cells and everything outside the
// capsule stay as they were.
TEST(ExplorationGrid, ClearTrailFreesOnlyOccupiedCellsInTheCapsule) {
  const GridParams p = testing_util::gridParams(40, 20, 0.2);
  OccupancyGrid g(p);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x)
      g.setLogOdds(x, y, (x + y) % 3 == 0 ? 2.0f : ((x + y) % 3 == 1 ? 0.0f : -1.0f));
  const OccupancyGrid before = g;
  const Point2D a{1.0, 2.0}, b{6.0, 2.0};
  const double radius = 0.45;
  const int changed = g.clearTrail(a, b, radius);
  int expect = 0;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const Point2D c = g.cellToWorld(Cell{x, y});
      const double t = std::clamp((c.x - a.x) / (b.x - a.x), 0.0, 1.0);
      const bool inside = std::hypot(c.x - (a.x + t * (b.x - a.x)), c.y - a.y) <= radius;
      const float l0 = before.logOdds(x, y);
      if (inside && l0 > 0.0f) {
        ++expect;
        EXPECT_FLOAT_EQ(g.logOdds(x, y), p.log_odds_miss) << x << " " << y;
      } else {
        EXPECT_FLOAT_EQ(g.logOdds(x, y), l0) << x << " " << y;
      }
    }
  EXPECT_EQ(changed, expect);
  // the capsule (5 m x 0.9 m over 0.04 m^2 cells, a third of them Occupied) holds ~37
  EXPECT_GT(changed, 25);
  EXPECT_LT(changed, 50);
  // one hit makes a cleared cell Occupied again
  const Cell c = g.worldToCell(Point2D{3.0, 2.0});
  g.setLogOdds(c.x, c.y, p.log_odds_miss + p.log_odds_hit);
  EXPECT_EQ(g.classify(c.x, c.y), CellClass::OCCUPIED);
  // a point trail (a == b) is a disc; with keep_radius >= radius (a robot standing still) it
  // changes nothing; bad input changes nothing
  OccupancyGrid h = before;
  EXPECT_EQ(h.clearTrail(a, a, radius, 0.8), 0);
  EXPECT_GT(h.clearTrail(a, a, radius), 0);
  // keep_radius spares the robot's body at b: fewer cells, none near b
  OccupancyGrid k = before;
  const int kept = k.clearTrail(a, b, radius, 0.8);
  EXPECT_LT(kept, changed);
  EXPECT_GT(kept, changed / 2);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x)
      if (distance(k.cellToWorld(Cell{x, y}), b) <= 0.8) {
        EXPECT_FLOAT_EQ(k.logOdds(x, y), before.logOdds(x, y));
      }
  EXPECT_EQ(h.clearTrail(Point2D{NAN, 0.0}, b, radius), 0);
  EXPECT_EQ(h.clearTrail(a, b, -1.0), 0);
}

// Beyond the thesis' fixed grid: growth keeps every cell at its world position, by whole chunks,
// and never beyond the extent bound.
TEST(ExplorationGrid, GrowthKeepsCellsAtTheirWorldPosition) {
  GridParams p;
  p.width = 50;
  p.height = 40;
  p.resolution = 0.2;
  p.origin_x = -5.0;
  p.origin_y = -4.0;
  OccupancyGrid g(p);
  g.insertRay(Point2D{0.0, 0.0}, Point2D{3.0, 1.0}, true);
  const Cell hit = g.worldToCell(Point2D{3.0, 1.0});
  const auto before = g.classify(hit.x, hit.y);
  ASSERT_EQ(before, CellClass::OCCUPIED);
  const size_t open_before = g.count(CellClass::OPEN);
  // Nothing to do inside the grid.
  EXPECT_FALSE(g.growToContain(Point2D{-4.0, -3.0}, Point2D{4.0, 3.0}, 10.0, 100.0).grew);
  // 3 m beyond the left edge -> one 10 m chunk there, nothing elsewhere.
  const auto gr = g.growToContain(Point2D{-8.0, 0.0}, Point2D{1.0, 1.0}, 10.0, 100.0);
  EXPECT_TRUE(gr.grew);
  EXPECT_FALSE(gr.clipped);
  EXPECT_EQ(gr.shift_x, 50);
  EXPECT_EQ(gr.shift_y, 0);
  EXPECT_EQ(g.width(), 100);
  EXPECT_EQ(g.height(), 40);
  EXPECT_NEAR(g.params().origin_x, -15.0, 1e-9);
  const Cell moved = g.worldToCell(Point2D{3.0, 1.0});
  EXPECT_EQ(moved.x, hit.x + 50);
  EXPECT_EQ(g.classify(moved.x, moved.y), CellClass::OCCUPIED);
  EXPECT_EQ(g.count(CellClass::OPEN), open_before);
  // Scans insert into the new part.
  g.insertRay(Point2D{0.0, 0.0}, Point2D{-12.0, 0.0}, true);
  const Cell far = g.worldToCell(Point2D{-12.0, 0.0});
  EXPECT_EQ(g.classify(far.x, far.y), CellClass::OCCUPIED);
}

TEST(ExplorationGrid, GrowthIsBoundedAndSaysSo) {
  GridParams p;
  p.width = 50;
  p.height = 50;
  p.resolution = 0.2;
  p.origin_x = -5.0;
  p.origin_y = -5.0;
  OccupancyGrid g(p);
  // Asks for 100 m on both sides of x and 1 m up; the bound is 30 m per side.
  const auto gr = g.growToContain(Point2D{-100.0, 0.0}, Point2D{100.0, 6.0}, 5.0, 30.0);
  EXPECT_TRUE(gr.grew);
  EXPECT_TRUE(gr.clipped);
  EXPECT_LE(g.width() * g.resolution(), 30.0 + 1e-9);
  EXPECT_EQ(g.height(), 50 + 25);  // one 5 m chunk up
  // Non-finite boxes are ignored.
  EXPECT_FALSE(g.growToContain(Point2D{std::nan(""), 0.0}, Point2D{1.0, 1.0}, 5.0, 30.0).grew);
}
