// The independent evaluator (coop_eval, model_eval) on synthetic rooms built here.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>

#include "coop_mapping/eval/model_eval.h"
#include "coop_mapping/eval/scan_sim.h"

using namespace coop_mapping;
namespace fs = std::filesystem;

namespace {

constexpr double kRes = 0.05;

// An all-solid plan of w x h metres at 5 cm; free() carves free rectangles.
struct PlanBuilder {
  sim::FloorPlan plan;
  PlanBuilder(double w, double h) {
    plan.resolution = kRes;
    plan.origin = Eigen::Vector2d::Zero();
    plan.width = static_cast<int>(std::lround(w / kRes));
    plan.height = static_cast<int>(std::lround(h / kRes));
    plan.solid = cv::Mat::ones(plan.height, plan.width, CV_8U);
    plan.known = cv::Mat::ones(plan.height, plan.width, CV_8U);
  }
  // Free cells whose centres lie in [x0, x1] x [y0, y1].
  PlanBuilder& free(double x0, double y0, double x1, double y1) {
    for (int r = 0; r < plan.height; ++r)
      for (int c = 0; c < plan.width; ++c) {
        const double x = (c + 0.5) * kRes, y = (r + 0.5) * kRes;
        if (x > x0 && x < x1 && y > y0 && y < y1) plan.solid.at<uint8_t>(r, c) = 0;
      }
    return *this;
  }
};

sim::Pose2 pose(double x, double y, double t = 0.0) {
  sim::Pose2 p;
  p.x = x;
  p.y = y;
  p.theta = t;
  return p;
}

// The 4 x 4 m square room [1, 5]^2 in a 6 x 6 m plan, wall height 2.5 m, start in the middle.
eval::ModelEvaluator squareRoom() {
  PlanBuilder b(6, 6);
  b.free(1, 1, 5, 5);
  return eval::ModelEvaluator(b.plan, 2.5, {pose(3, 3)});
}

// Points on wall k of the square room (0: x = 1, 1: x = 5, 2: y = 1, 3: y = 5), `inward`
// metres into the room, every 2 cm along and in height from z0 to z1.
void wallPoints(int k, double inward, double z0, double z1, double margin,
                std::vector<Eigen::Vector3f>* out) {
  for (double s = 1.0 + margin; s <= 5.0 - margin + 1e-9; s += 0.02) {
    for (double z = z0; z <= z1 + 1e-9; z += 0.02) {
      Eigen::Vector3d p;
      if (k == 0) p = {1.0 + inward, s, z};
      if (k == 1) p = {5.0 - inward, s, z};
      if (k == 2) p = {s, 1.0 + inward, z};
      if (k == 3) p = {s, 5.0 - inward, z};
      out->push_back(p.cast<float>());
    }
  }
}

fusion::OccupancyGrid2D mapGrid(double res, double x0, double y0, int w, int h, int8_t fill) {
  fusion::OccupancyGrid2D g;
  g.resolution = res;
  g.origin_x = x0;
  g.origin_y = y0;
  g.width = static_cast<uint32_t>(w);
  g.height = static_cast<uint32_t>(h);
  g.data.assign(static_cast<size_t>(w) * h, fill);
  return g;
}

// Sets the cells whose centre (map frame) satisfies pred to v.
template <typename Pred>
void setCells(fusion::OccupancyGrid2D* g, int8_t v, Pred pred) {
  for (uint32_t r = 0; r < g->height; ++r)
    for (uint32_t c = 0; c < g->width; ++c)
      if (pred(g->origin_x + (c + 0.5) * g->resolution, g->origin_y + (r + 0.5) * g->resolution))
        g->data[size_t(r) * g->width + c] = v;
}

}  // namespace

TEST(Eval, SquareRoomReachableAreaAndWalls) {
  const auto ev = squareRoom();
  ASSERT_TRUE(ev.valid()) << ev.error();
  // 16 m^2 minus the four corners the 0.4 m disc cannot reach; the first centre position
  // on the 5 cm grid is 0.425 m from the walls.
  const double expected = 16.0 - 4 * (0.425 * 0.425 - M_PI * 0.16 / 4);
  EXPECT_NEAR(ev.reachableAreaM2(), expected, 0.04);
  // Every wall face of the room is sampled (the corners belong to the wall zone).
  EXPECT_NEAR(ev.wallFaceLengthM(), 16.0, 1e-9);
  EXPECT_EQ(ev.wallSamples2d().size(), 160u);
  ASSERT_EQ(ev.sampleHeights().size(), 20u);  // 0.1 .. 2.0 m
  EXPECT_NEAR(ev.sampleHeights().back(), 2.0, 1e-9);
}

TEST(Eval, SampleHeightsCappedByLowWalls) {
  PlanBuilder b(6, 6);
  b.free(1, 1, 5, 5);
  const eval::ModelEvaluator ev(b.plan, 1.5, {pose(3, 3)});
  ASSERT_TRUE(ev.valid());
  EXPECT_EQ(ev.sampleHeights().size(), 15u);
  EXPECT_NEAR(ev.sampleHeights().back(), 1.5, 1e-9);
}

TEST(Eval, LShapedRoomIsReachableEverywhere) {
  // L: a 6 x 2 m arm along x and a 2 x 6 m arm along y sharing the corner square.
  PlanBuilder b(10, 10);
  b.free(1, 1, 7, 3).free(1, 1, 3, 7);
  const eval::ModelEvaluator ev(b.plan, 2.5, {pose(6, 2)});
  ASSERT_TRUE(ev.valid()) << ev.error();
  const cv::Mat& r = ev.reachable();
  EXPECT_EQ(r.at<uint8_t>(static_cast<int>(6.5 / kRes), static_cast<int>(2.0 / kRes)),
            1);  // far end
  EXPECT_EQ(r.at<uint8_t>(static_cast<int>(2.0 / kRes), static_cast<int>(6.5 / kRes)), 1);
  const double free_area = 12.0 + 12.0 - 4.0;
  EXPECT_GT(ev.reachableAreaM2(), free_area - 0.3);  // five convex corners lost
  EXPECT_LT(ev.reachableAreaM2(), free_area);
  EXPECT_NEAR(ev.wallFaceLengthM(), 6 + 2 + 4 + 4 + 2 + 6, 1e-9);
}

TEST(Eval, RoomBehindTooNarrowDoorIsNotReachable) {
  // Room A [1, 5] x [1, 5], wall 5 .. 5.2, room B [5.2, 9.2] x [1, 5]; door at y 2.8 .. 2.8 + w.
  for (const double door : {0.6, 0.9}) {
    PlanBuilder b(10.2, 6);
    b.free(1, 1, 5, 5).free(5.2, 1, 9.2, 5).free(4.9, 2.8, 5.3, 2.8 + door);
    const eval::ModelEvaluator ev(b.plan, 2.5, {pose(3, 3)});
    ASSERT_TRUE(ev.valid()) << ev.error();
    const uint8_t in_b =
        ev.reachable().at<uint8_t>(static_cast<int>(3.0 / kRes), static_cast<int>(7.2 / kRes));
    if (door < 0.8) {
      EXPECT_EQ(in_b, 0) << "door " << door;
      EXPECT_LT(ev.reachableAreaM2(), 16.2);
      // Room B's far walls are not sampled: room A's 16 m less the door plus the reveals.
      EXPECT_LT(ev.wallFaceLengthM(), 17.0);
    } else {
      EXPECT_EQ(in_b, 1) << "door " << door;  // 0.9 m: the 0.8 m body fits
      EXPECT_GT(ev.reachableAreaM2(), 31.0);
    }
  }
}

TEST(Eval, NoStartWithRoomIsAnError) {
  PlanBuilder b(6, 6);
  b.free(1, 1, 5, 5);
  EXPECT_FALSE(eval::ModelEvaluator(b.plan, 2.5, {pose(0.5, 0.5)}).valid());  // in the wall
  EXPECT_FALSE(eval::ModelEvaluator(b.plan, 2.5, {}).valid());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(eval::ModelEvaluator(b.plan, 2.5, {pose(nan, 3)}).valid());
  EXPECT_FALSE(eval::ModelEvaluator(b.plan, 0.0, {pose(3, 3)}).valid());
  EXPECT_FALSE(eval::ModelEvaluator(sim::FloorPlan{}, 2.5, {pose(3, 3)}).valid());
}

TEST(Eval, CompletenessIsTheFractionOfWallsSampled) {
  const auto ev = squareRoom();
  ASSERT_TRUE(ev.valid());
  for (int k = 0; k <= 4; ++k) {
    std::vector<Eigen::Vector3f> pts;
    for (int wall = 0; wall < k; ++wall) wallPoints(wall, 0.0, 0.0, 2.5, 0.0, &pts);
    const auto s = ev.evaluateCloud(pts);
    EXPECT_EQ(s.wall_samples, 160u * 20u);
    // A wall's samples next to a corner are within 10 cm of the perpendicular wall's points:
    // at most one sample per uncovered wall end and height.
    EXPECT_NEAR(s.wall_completeness, k / 4.0, 2.0 / 40.0 + 1e-9) << k << " walls";
    EXPECT_GE(s.wall_completeness, k / 4.0 - 1e-9);
    if (k > 0) {
      EXPECT_NEAR(s.error_mean_m, 0.0, 1e-6);
      EXPECT_NEAR(s.error_p95_m, 0.0, 1e-6);
      // Floor and ceiling points (z <= 5 cm, z >= 2.45 m) are not in the error.
      EXPECT_LT(s.error_points, s.points);
      // 201 points along each wall, heights 0 .. 2.5 every 2 cm: 126 of which in the wall band.
      EXPECT_NEAR(s.wall_points_per_m2, k * 201.0 * (126 - 6) / (16.0 * 2.5), k * 201.0 * 3 / 40.0);
    }
  }
}

TEST(Eval, OffsetCloudErrorEqualsTheOffset) {
  const auto ev = squareRoom();
  for (const double off : {0.03, -0.03, 0.08}) {
    std::vector<Eigen::Vector3f> pts;
    for (int wall = 0; wall < 4; ++wall) wallPoints(wall, off, 0.3, 2.2, 0.2, &pts);
    const auto s = ev.evaluateCloud(pts);
    EXPECT_NEAR(s.error_mean_m, std::abs(off), 1e-4) << off;
    EXPECT_NEAR(s.error_p95_m, std::abs(off), 1e-4) << off;
    EXPECT_EQ(s.error_points, pts.size());
  }
  // A point above the ceiling over the room: its distance to the ceiling; one inside the
  // wall above the wall top: the diagonal to the free volume's edge.
  EXPECT_NEAR(ev.surfaceDistance({3, 3, 2.8}), 0.3, 1e-9);
  EXPECT_NEAR(ev.surfaceDistance({0.7, 3, 2.9}), std::hypot(0.3, 0.4), 1e-6);
  EXPECT_NEAR(ev.surfaceDistance({3, 3, 1.2}), 1.2, 1e-9);  // the floor is nearest
}

TEST(Eval, NanPointsAreSkippedAndCounted) {
  const auto ev = squareRoom();
  std::vector<Eigen::Vector3f> pts;
  wallPoints(0, 0.0, 0.3, 2.2, 0.2, &pts);
  const auto clean = ev.evaluateCloud(pts);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pts.insert(pts.begin() + 10, Eigen::Vector3f(nan, 1.f, 1.f));
  pts.emplace_back(1.f, nan, 1.f);
  pts.emplace_back(1.f, 1.f, std::numeric_limits<float>::infinity());
  const auto s = ev.evaluateCloud(pts);
  EXPECT_EQ(s.nonfinite_points, 3u);
  EXPECT_EQ(s.points, clean.points);
  EXPECT_DOUBLE_EQ(s.wall_completeness, clean.wall_completeness);
  EXPECT_DOUBLE_EQ(s.error_mean_m, clean.error_mean_m);
}

TEST(Eval, EmptyCloudGivesZeros) {
  const auto ev = squareRoom();
  const auto s = ev.evaluateCloud({});
  EXPECT_EQ(s.points, 0u);
  EXPECT_EQ(s.wall_samples_covered, 0u);
  EXPECT_EQ(s.wall_completeness, 0.0);
  EXPECT_EQ(s.error_mean_m, 0.0);
  EXPECT_GT(s.wall_samples, 0u);
}

TEST(Eval, RobotPointsAndClutterCountAsError) {
  // Nothing is excluded for lying near a robot: a point 1 m from every true surface counts 1 m.
  const auto ev = squareRoom();
  std::vector<Eigen::Vector3f> pts;
  wallPoints(0, 0.0, 0.3, 2.2, 0.2, &pts);
  const size_t n = pts.size();
  pts.emplace_back(3.f, 3.f, 1.0f);  // 1 m above the floor, 2 m from the walls
  const auto s = ev.evaluateCloud(pts);
  EXPECT_NEAR(s.error_mean_m, 1.0 / (n + 1), 1e-6);
  EXPECT_NEAR(s.error_max_m, 1.0, 1e-6);
}

TEST(Eval, LandmarkSurfacesAreTrueSurfaces) {
  PlanBuilder b(6, 6);
  b.free(1, 1, 5, 5);
  sim::Landmark ext;
  ext.type = sim::LandmarkType::EXTINGUISHER;
  ext.position = {1.2, 3.0};
  ext.radius = 0.075;
  ext.width = 0.15;
  ext.z_min = 0.8;
  ext.height = 0.4;
  sim::Landmark door;
  door.type = sim::LandmarkType::DOOR;
  door.position = {3.0, 1.0};
  door.yaw = M_PI / 2;  // facing +y, into the room
  door.width = 0.9;
  door.height = 2.0;
  door.depth = 0.04;
  const eval::ModelEvaluator ev(b.plan, 2.5, {pose(3, 3)}, {ext, door});
  ASSERT_TRUE(ev.valid());
  EXPECT_NEAR(ev.surfaceDistance({1.2 + 0.075, 3.0, 1.0}), 0.0, 1e-9);  // on the body
  EXPECT_NEAR(ev.surfaceDistance({1.2, 3.0 + 0.175, 1.0}), 0.1, 1e-9);
  EXPECT_NEAR(ev.surfaceDistance({3.0, 0.96, 1.0}), 0.0, 1e-9);   // on the recessed leaf
  EXPECT_NEAR(ev.surfaceDistance({3.0, 0.93, 1.0}), 0.03, 1e-9);  // wall face: 0.07
}

TEST(Eval, CoverageOfHalfTheRoom) {
  const auto ev = squareRoom();
  // A robot grid in the map frame (anchored at (3, 3)) at 10 cm: free for x < 0.
  auto g = mapGrid(0.1, -2.5, -2.5, 50, 50, -1);
  setCells(&g, 0, [](double x, double) { return x < 0; });
  auto c = ev.coverage({g}, {}, pose(3, 3));
  EXPECT_NEAR(c.coverage, 0.5, 1e-9);
  EXPECT_EQ(c.reachable_cells, ev.reachableCells());
  // The same grid with the map frame rotated by 90 deg: map x < 0 is world y < 3.
  const cv::Mat m = ev.exploredMask(g, pose(3, 3, M_PI / 2));
  EXPECT_EQ(m.at<uint8_t>(static_cast<int>(2.0 / kRes), static_cast<int>(3.5 / kRes)), 1);
  EXPECT_EQ(m.at<uint8_t>(static_cast<int>(4.0 / kRes), static_cast<int>(3.5 / kRes)), 0);
  EXPECT_NEAR(cv::countNonZero(m) / double(ev.reachableCells()), 0.5, 1e-9);
}

TEST(Eval, OccupiedAndUnknownCellsAreNotExplored) {
  const auto ev = squareRoom();
  EXPECT_EQ(ev.coverage({mapGrid(0.1, -2.5, -2.5, 50, 50, 100)}, {}, pose(3, 3)).coverage, 0.0);
  EXPECT_EQ(ev.coverage({mapGrid(0.1, -2.5, -2.5, 50, 50, -1)}, {}, pose(3, 3)).coverage, 0.0);
  EXPECT_EQ(ev.coverage({mapGrid(0.1, -2.5, -2.5, 50, 50, 60)}, {}, pose(3, 3)).coverage, 0.0);
  // Uncertain (between map_server's thresholds) is not free either; 20 is.
  EXPECT_EQ(ev.coverage({mapGrid(0.1, -2.5, -2.5, 50, 50, 30)}, {}, pose(3, 3)).coverage, 0.0);
  EXPECT_NEAR(ev.coverage({mapGrid(0.1, -2.5, -2.5, 50, 50, 20)}, {}, pose(3, 3)).coverage, 1.0,
              1e-12);
  EXPECT_NEAR(ev.coverage({mapGrid(0.1, -2.5, -2.5, 50, 50, 0)}, {}, pose(3, 3)).coverage, 1.0,
              1e-12);
  // A grid that covers only part of the room (the rest outside it) covers that part.
  EXPECT_NEAR(ev.coverage({mapGrid(0.1, -2.5, -2.5, 25, 50, 0)}, {}, pose(3, 3)).coverage, 0.5,
              1e-9);
  EXPECT_EQ(ev.coverage({fusion::OccupancyGrid2D{}}, {}, pose(3, 3)).coverage, 0.0);
}

// A perfect 10 cm robot grid of a 5 cm plan whose walls run through the middle of grid
// cells: the cells a wall passes through are Occupied, so the free 5 cm strip in them is not
// free in any 10 cm grid. Counted as explored (coverage 1.0); the free-cells-only figure
// loses the strip. A free cell wrongly marked Occupied (no wall in it) is still unexplored,
// and an all-Occupied grid covers only the strip.
TEST(Eval, OccupiedCellsAWallPassesThroughAreExplored) {
  PlanBuilder b(6, 6);
  b.free(1.05, 1.05, 4.95, 4.95);
  const eval::ModelEvaluator ev(b.plan, 2.5, {pose(3, 3)});
  ASSERT_TRUE(ev.valid()) << ev.error();
  // Map frame at (3, 3): grid origin -2.5 = world 0.5, cells [0.5 + 0.1 k, 0.6 + 0.1 k).
  auto g = mapGrid(0.1, -2.5, -2.5, 50, 50, 100);
  setCells(&g, 0, [](double x, double y) {
    const double wx = x + 3.0, wy = y + 3.0;  // the cell's centre in the world
    return wx - 0.05 > 1.05 - 1e-9 && wx + 0.05 < 4.95 + 1e-9 && wy - 0.05 > 1.05 - 1e-9 &&
           wy + 0.05 < 4.95 + 1e-9;
  });
  const auto c = ev.coverage({g}, {}, pose(3, 3));
  EXPECT_NEAR(c.coverage, 1.0, 1e-12);
  EXPECT_LT(c.coverage_free_only, 0.97);
  EXPECT_GT(c.coverage_free_only, 0.90);
  EXPECT_EQ(c.explored_free_cells,
            static_cast<size_t>(cv::countNonZero(ev.exploredMask(g, pose(3, 3), false))));
  // One free 10 cm cell in the middle of the room marked Occupied: its 4 plan cells are lost.
  auto wrong = g;
  wrong.data[25 * 50 + 25] = 100;
  EXPECT_EQ(ev.coverage({wrong}, {}, pose(3, 3)).explored_cells, c.explored_cells - 4);
  // All Occupied: only the plan cells that share a grid cell with a wall.
  const auto all = ev.coverage({mapGrid(0.1, -2.5, -2.5, 50, 50, 100)}, {}, pose(3, 3));
  EXPECT_NEAR(all.coverage, 1.0 - c.coverage_free_only, 1e-12);
  EXPECT_EQ(all.coverage_free_only, 0.0);
  // Unknown cells where a wall passes are not explored.
  const auto unknown = ev.coverage({mapGrid(0.1, -2.5, -2.5, 50, 50, -1)}, {}, pose(3, 3));
  EXPECT_EQ(unknown.coverage, 0.0);
  // The square test itself: the cell [1.0, 1.1) holds the wall at 1.05, [1.1, 1.2) does not.
  EXPECT_TRUE(ev.cellHoldsSolid(-2.0, 0.0, 0.1, pose(3, 3)));
  EXPECT_FALSE(ev.cellHoldsSolid(-1.9, 0.0, 0.1, pose(3, 3)));
}

TEST(Eval, OverlapOfTwoMasterGrids) {
  const auto ev = squareRoom();
  auto a = mapGrid(0.1, -2.5, -2.5, 50, 50, -1), b = a;
  setCells(&a, 0, [](double x, double) { return x < 0.5; });
  setCells(&b, 0, [](double x, double) { return x > -0.5; });
  const auto c = ev.coverage({}, {a, b}, pose(3, 3));
  EXPECT_NEAR(c.coverage, 1.0, 1e-12);
  ASSERT_EQ(c.per_grid.size(), 2u);
  EXPECT_EQ(c.per_grid[0], c.per_grid[1]);
  // The shared band x in [-0.5, 0.5] is 1 m of full 4 m columns.
  EXPECT_NEAR(c.overlap, 4.0 / ev.reachableAreaM2(), 0.005);
  EXPECT_EQ(ev.coverage({}, {a}, pose(3, 3)).overlap, 0.0);
  EXPECT_EQ(eval::overlapRatio({}), 0.0);
}

TEST(Eval, ConnectedFreeCellsAndLandmarkMatching) {
  PlanBuilder b(10.2, 6);
  b.free(1, 1, 5, 5).free(5.2, 1, 9.2, 5);  // two rooms, no door
  const cv::Mat c = eval::connectedFreeCells(b.plan, {pose(3, 3)});
  EXPECT_EQ(cv::countNonZero(c), 80 * 80);
  sim::Landmark door;
  door.type = sim::LandmarkType::DOOR;
  door.position = {3.0, 1.0};
  door.yaw = M_PI / 2;
  sim::Landmark bin;
  bin.type = sim::LandmarkType::BIN;
  eval::MappedLandmark m;
  m.family = eval::MappedLandmark::DOOR;
  m.position = door.centre() + Eigen::Vector3d(0.1, 0, 0);
  auto r = eval::matchLandmarks({door, bin}, {m});
  EXPECT_EQ(r.true_landmarks, 1u);
  EXPECT_EQ(r.matched, 1u);
  EXPECT_NEAR(r.rmse_m, 0.1, 1e-9);
  m.family = eval::MappedLandmark::EXTINGUISHER;
  EXPECT_EQ(eval::matchLandmarks({door}, {m}).matched, 0u);
}

TEST(Eval, RayCastCoverageOfAPath) {
  PlanBuilder b(6, 6);
  b.free(1, 1, 5, 5);
  const sim::World world = sim::World::fromGrid(b.plan, 2.5);
  const cv::Mat m = eval::rayCastCoverage(world, {{3.0, 3.0}}, 1.0);
  // Only free cells within the 1 m range, every cell within 0.3 m of the position.
  EXPECT_GT(cv::countNonZero(m), 0);
  EXPECT_LE(cv::countNonZero(m), M_PI * 1.1 * 1.1 / (kRes * kRes));
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const double d = std::hypot((c + 0.5) * kRes - 3.0, (r + 0.5) * kRes - 3.0);
      if (d < 0.3) {
        EXPECT_EQ(m.at<uint8_t>(r, c), 1) << r << " " << c;
      }
      if (d > 1.1 || b.plan.solid.at<uint8_t>(r, c)) {
        EXPECT_EQ(m.at<uint8_t>(r, c), 0);
      }
    }
  // Two masters on the same path overlap completely: sum / union - 1 = 1.
  EXPECT_NEAR(eval::overlapRatio({m, m}), 1.0, 1e-12);
  EXPECT_EQ(eval::rayCastCoverage(world, {}, 1.0).size(), m.size());
}

// The simulated RoSi (scan_sim.h) in the 4 x 4 m room: a scan from (2, 3) facing +x sees the
// wall x = 5 in front (3 m away) over its whole height band and nothing of the wall behind.
TEST(ScanSim, ScanSeesTheWallInFrontNotTheOneBehind) {
  PlanBuilder b(6, 6);
  b.free(1, 1, 5, 5);
  const sim::World world = sim::World::fromGrid(b.plan, 2.5);
  const eval::ModelEvaluator ev(b.plan, 2.5, {pose(3, 3)});
  ASSERT_TRUE(ev.valid());
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(0.2, 0.0, 0.8);  // odete2_slave.urdf's rosi joint
  const auto pts = eval::simulatedScanCloud(world, {pose(2, 3, 0.0)}, mount);
  ASSERT_GT(pts.size(), 10000u);
  const auto s = ev.evaluateCloud(pts);
  EXPECT_LT(s.error_mean_m, 0.02);  // the RoSi's 1 cm noise
  ASSERT_EQ(s.sample_covered_fraction.size(), ev.wallSamples2d().size());
  double front = 0, behind = 0;
  int n_front = 0, n_behind = 0;
  for (size_t k = 0; k < ev.wallSamples2d().size(); ++k) {
    const auto& q = ev.wallSamples2d()[k];
    if (q.x() > 4.9 && std::fabs(q.y() - 3.0) < 1.5)
      front += s.sample_covered_fraction[k], ++n_front;
    if (q.x() < 1.1) behind += s.sample_covered_fraction[k], ++n_behind;
  }
  ASSERT_GT(n_front, 0);
  ASSERT_GT(n_behind, 0);
  EXPECT_GT(front / n_front, 0.95);
  EXPECT_EQ(behind, 0.0);
  // One scan each way sees more than one scan: completeness grows with the scans.
  const auto two =
      ev.evaluateCloud(eval::simulatedScanCloud(world, {pose(2, 3, 0.0), pose(4, 3, M_PI)}, mount));
  EXPECT_GT(two.wall_completeness, s.wall_completeness + 0.1);
  EXPECT_TRUE(eval::simulatedScanCloud(world, {}, mount).empty());
}

TEST(ScanSim, ScanPosesFromCoopSimJsonOrText) {
  const fs::path dir =
      fs::temp_directory_path() / ("test_scan_poses_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "sim.json") << R"({"scans": [[1.0, 2.0, 0.5, 2, 10.0], [3, 4, -1]]})";
  std::ofstream(dir / "poses.txt") << "# x y theta\n1 2 0.5\n\n3,4,-1  # second\n";
  std::ofstream(dir / "bad.txt") << "1 2 0.5\n3 4\n";
  std::ofstream(dir / "nan.txt") << "1 nan 0\n";
  std::ofstream(dir / "noscans.json") << R"({"tasks": 3})";
  std::ofstream(dir / "badjson.json") << R"({"scans": [[1, 2]]})";
  std::vector<sim::Pose2> p;
  std::string err;
  for (const char* f : {"sim.json", "poses.txt"}) {
    ASSERT_TRUE(eval::loadScanPoses((dir / f).string(), &p, &err)) << f << ": " << err;
    ASSERT_EQ(p.size(), 2u) << f;
    EXPECT_DOUBLE_EQ(p[0].theta, 0.5);
    EXPECT_DOUBLE_EQ(p[1].y, 4.0);
  }
  EXPECT_FALSE(eval::loadScanPoses((dir / "bad.txt").string(), &p, &err));
  EXPECT_NE(err.find("bad.txt:2"), std::string::npos) << err;
  for (const char* f : {"nan.txt", "noscans.json", "badjson.json", "missing.txt"}) {
    err.clear();
    EXPECT_FALSE(eval::loadScanPoses((dir / f).string(), &p, &err)) << f;
    EXPECT_FALSE(err.empty()) << f;
  }
  fs::remove_all(dir);
}

#ifdef MODEL_EVAL_BIN
namespace {
// A square-room world on disk: floor plan PGM + YAML and a world YAML with master1's start.
fs::path writeWorld(const fs::path& dir) {
  fs::create_directories(dir);
  PlanBuilder b(6, 6);
  b.free(1, 1, 5, 5);
  cv::Mat img(b.plan.height, b.plan.width, CV_8U);
  for (int r = 0; r < b.plan.height; ++r)
    for (int c = 0; c < b.plan.width; ++c)
      img.at<uint8_t>(b.plan.height - 1 - r, c) = b.plan.solid.at<uint8_t>(r, c) ? 0 : 254;
  cv::imwrite((dir / "room.pgm").string(), img);
  std::ofstream(dir / "room.yaml") << "image: room.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n"
                                      "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  std::ofstream(dir / "room.world.yaml") << "name: room\nmap: room.yaml\nwall_height: 2.5\n"
                                            "starts:\n  master1: [3.0, 3.0, 0.0]\n";
  return dir / "room.world.yaml";
}

void writePcd(const fs::path& p, const std::vector<Eigen::Vector3f>& pts) {
  std::ofstream f(p);
  f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH "
    << pts.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << pts.size()
    << "\nDATA ascii\n";
  for (const auto& p3 : pts) f << p3.x() << " " << p3.y() << " " << p3.z() << "\n";
}

int run(const std::string& args) {
  const int rc =
      std::system((std::string(MODEL_EVAL_BIN) + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(ModelEvalCli, FiguresAndErrors) {
  const fs::path dir =
      fs::temp_directory_path() / ("test_model_eval_" + std::to_string(::getpid()));
  const fs::path world = writeWorld(dir);
  // The cloud in the map frame (anchored at master1's start (3, 3)): walls 0 and 1.
  std::vector<Eigen::Vector3f> pts;
  wallPoints(0, 0.0, 0.0, 2.5, 0.0, &pts);
  wallPoints(1, 0.0, 0.0, 2.5, 0.0, &pts);
  for (auto& p : pts) p -= Eigen::Vector3f(3, 3, 0);
  writePcd(dir / "cloud.pcd", pts);
  writePcd(dir / "empty.pcd", {});
  // A robot grid (map frame) free for x < 0.
  auto g = mapGrid(0.1, -2.5, -2.5, 50, 50, -1);
  setCells(&g, 0, [](double x, double) { return x < 0; });
  std::string err;
  ASSERT_TRUE(
      fusion::saveMapServer(g, (dir / "grid.pgm").string(), (dir / "grid.yaml").string(), &err))
      << err;

  const std::string w = "--world " + world.string();
  ASSERT_EQ(run(w + " --cloud " + (dir / "cloud.pcd").string() + " --grid " +
                (dir / "grid.yaml").string() + " --master-grid " + (dir / "grid.yaml").string() +
                " --json " + (dir / "out.json").string()),
            0);
  std::ifstream jf(dir / "out.json");
  const std::string js((std::istreambuf_iterator<char>(jf)), std::istreambuf_iterator<char>());
  const auto j = nlohmann::json::parse(js);
  EXPECT_NEAR(j["reachable_coverage"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(j["wall_completeness"].get<double>(), 0.5, 0.05);
  EXPECT_NEAR(j["model_error_mean_m"].get<double>(), 0.0, 1e-5);
  EXPECT_EQ(j["overlap"].get<double>(), 0.0);
  // A map pose off by 0.5 m shifts the model: the error shows it.
  ASSERT_EQ(run(w + " --cloud " + (dir / "cloud.pcd").string() + " --map-pose 3.5,3,0 --json " +
                (dir / "off.json").string()),
            0);
  std::ifstream of(dir / "off.json");
  const auto jo = nlohmann::json::parse(
      std::string((std::istreambuf_iterator<char>(of)), std::istreambuf_iterator<char>()));
  EXPECT_GT(jo["model_error_mean_m"].get<double>(), 0.3);

  EXPECT_NE(run(w + " --cloud " + (dir / "empty.pcd").string()), 0);
  EXPECT_NE(run(w + " --cloud " + (dir / "missing.pcd").string()), 0);
  EXPECT_NE(run("--world " + (dir / "missing.world.yaml").string() + " --cloud " +
                (dir / "cloud.pcd").string()),
            0);
  EXPECT_NE(run(w + " --grid " + (dir / "missing.yaml").string()), 0);
  EXPECT_NE(run(w + " --cloud " + (dir / "cloud.pcd").string() + " --map-pose 1,2"), 0);
  EXPECT_NE(run(w + " --cloud " + (dir / "cloud.pcd").string() + " --map-pose 1,nan,0"), 0);
  EXPECT_NE(run(w), 0);  // nothing to evaluate
  // Simulated scans at slave poses (world frame): two opposite scans cover part of the walls;
  // a missing or malformed pose file is an error.
  std::ofstream(dir / "poses.txt") << "2 3 0\n4 3 3.14159\n";
  std::ofstream(dir / "bad.txt") << "2 3\n";
  ASSERT_EQ(run(w + " --scan-poses " + (dir / "poses.txt").string() + " --json " +
                (dir / "scans.json").string() + " --png " + (dir / "scans.png").string()),
            0);
  std::ifstream sf(dir / "scans.json");
  const auto js2 = nlohmann::json::parse(
      std::string((std::istreambuf_iterator<char>(sf)), std::istreambuf_iterator<char>()));
  EXPECT_EQ(js2["scans"].get<int>(), 2);
  EXPECT_GT(js2["wall_completeness"].get<double>(), 0.2);
  EXPECT_LT(js2["model_error_mean_m"].get<double>(), 0.03);
  EXPECT_TRUE(fs::exists(dir / "scans.png"));
  EXPECT_NE(run(w + " --scan-poses " + (dir / "bad.txt").string()), 0);
  EXPECT_NE(run(w + " --scan-poses " + (dir / "missing.txt").string()), 0);
  EXPECT_NE(run(w + " --scan-poses " + (dir / "poses.txt").string() + " --urdf " +
                (dir / "missing.urdf").string()),
            0);
  fs::remove_all(dir);
}
#endif
