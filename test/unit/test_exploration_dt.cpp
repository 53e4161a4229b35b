// Distance transform (thesis 4.2.2, eq. 4.1/4.2) and steepest-descent paths.
#include <gtest/gtest.h>

#include <cmath>
#include <queue>

#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/path_centring.h"
#include "exploration_test_util.h"

using namespace coop_mapping::exploration;
using testing_util::asciiGrid;
using testing_util::uniformGrid;

namespace {
const double kS2 = std::sqrt(2.0);

// Reference: textbook Dijkstra with the same step rules (no diagonal past a blocked lateral).
// Step cost = length x the entered cell's weight when `weight` is given.
std::vector<double> referenceDijkstra(int w, int h, const std::vector<uint8_t>& blocked, Cell seed,
                                      const std::vector<float>* weight = nullptr) {
  std::vector<double> d(static_cast<size_t>(w) * h, INFINITY);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  d[seed.y * w + seed.x] = 0;
  q.push({0, seed.y * w + seed.x});
  auto free = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h && !blocked[y * w + x];
  };
  while (!q.empty()) {
    auto [dist, i] = q.top();
    q.pop();
    if (dist > d[i]) continue;
    const int x = i % w, y = i / w;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        if (!free(x + dx, y + dy)) continue;
        if (dx && dy && (!free(x + dx, y) || !free(x, y + dy))) continue;
        const int j = (y + dy) * w + x + dx;
        const double nd = dist + ((dx && dy) ? kS2 : 1.0) * (weight ? (*weight)[j] : 1.0);
        if (nd < d[j] - 1e-9) {
          d[j] = nd;
          q.push({nd, j});
        }
      }
  }
  return d;
}
}  // namespace

TEST(ExplorationDistanceTransform, OpenGridGivesOctileDistances) {
  const auto g = uniformGrid(6, 6, 0.2, -1.0f);
  DistanceTransform dt;
  TraversabilityParams tp;
  tp.robot_radius = 0.0;
  dt.compute(g, tp, {Cell{0, 0}});
  EXPECT_FLOAT_EQ(dt.value(Cell{0, 0}), 0.0f);   // eq. 4.1: robot cell 0
  EXPECT_FLOAT_EQ(dt.value(Cell{1, 0}), 1.0f);   // lateral 1
  EXPECT_NEAR(dt.value(Cell{1, 1}), kS2, 1e-5);  // diagonal sqrt 2
  EXPECT_NEAR(dt.value(Cell{3, 1}), 2.0 + kS2, 1e-5);
  EXPECT_NEAR(dt.value(Cell{5, 5}), 5 * kS2, 1e-4);
  EXPECT_NEAR(dt.cost(Cell{3, 0}, g.resolution()), 0.6, 1e-6);  // eq. 4.2 in metres
  EXPECT_FALSE(dt.reachable(Cell{6, 0}));
}

TEST(ExplorationDistanceTransform, WaveStopsAtObstaclesAndGoesAround) {
  const auto g = asciiGrid({
      ".......",
      "...#...",
      "...#...",
      "...#...",
      "...#...",
      "...#...",
      "...#...",
  });
  DistanceTransform dt;
  TraversabilityParams tp;
  tp.robot_radius = 0.0;
  dt.compute(g, tp, {Cell{0, 6}});
  EXPECT_FALSE(dt.reachable(Cell{3, 3}));  // the wall itself
  const auto ref = referenceDijkstra(g.width(), g.height(), traversabilityMask(g, tp), Cell{0, 6});
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x) {
      const double r = ref[y * g.width() + x];
      if (std::isinf(r))
        EXPECT_FALSE(dt.reachable(Cell{x, y}));
      else
        EXPECT_NEAR(dt.value(Cell{x, y}), r, 1e-4) << x << "," << y;
    }
  // Hand value: (0,6) -> (2,0) is 2 diagonal + 4 lateral steps; (2,1) -> (3,0) would cut the
  // wall's corner, so the last step is lateral: 2 sqrt2 + 5.
  EXPECT_NEAR(dt.value(Cell{3, 0}), 2 * kS2 + 5.0, 1e-4);
}

TEST(ExplorationDistanceTransform, InflationByRobotRadiusBlocksCellsNearObstacles) {
  auto g = uniformGrid(21, 21, 0.1, -1.0f);
  g.setLogOdds(10, 10, 1.0f);
  TraversabilityParams tp;
  tp.robot_radius = 0.25;  // 2.5 cells from an Occupied cell centre (no tolerance)
  tp.clearance_tolerance = 0.0;
  const auto blocked = traversabilityMask(g, tp);
  EXPECT_TRUE(blocked[g.index(10, 10)]);
  EXPECT_TRUE(blocked[g.index(12, 10)]);
  EXPECT_TRUE(blocked[g.index(11, 11)]);
  EXPECT_FALSE(blocked[g.index(13, 10)]);
  EXPECT_FALSE(blocked[g.index(12, 12)]);  // sqrt(8) > 2: outside the disc
  DistanceTransform dt;
  dt.compute(g, tp, {Cell{0, 10}});
  EXPECT_FALSE(dt.reachable(Cell{9, 10}));
  // straight line blocked: going around costs more than 20
  EXPECT_GT(dt.value(Cell{20, 10}), 20.5f);
  // unknown cells are not traversable by default, but may be
  auto u = uniformGrid(5, 1, 0.1, -1.0f);
  u.setLogOdds(2, 0, 0.0f);
  tp.robot_radius = 0.0;
  dt.compute(u, tp, {Cell{0, 0}});
  EXPECT_FALSE(dt.reachable(Cell{4, 0}));
  tp.unknown_traversable = true;
  dt.compute(u, tp, {Cell{0, 0}});
  EXPECT_FLOAT_EQ(dt.value(Cell{4, 0}), 4.0f);
}

TEST(ExplorationDistanceTransform, RobotInsideInflationCanStillLeave) {
  auto g = uniformGrid(20, 5, 0.1, -1.0f);
  for (int x = 0; x < 20; ++x) g.setLogOdds(x, 0, 1.0f);  // wall at row 0
  TraversabilityParams tp;
  tp.robot_radius = 0.3;  // rows 1..3 inflated
  DistanceTransform dt;
  dt.compute(g, tp, {Cell{2, 1}});  // robot pressed against the wall
  EXPECT_TRUE(dt.reachable(Cell{2, 4}));
  EXPECT_TRUE(dt.reachable(Cell{18, 4}));
  EXPECT_FALSE(dt.reachable(Cell{2, 0}));  // the wall stays blocked
}

// A peer's laser saw this robot: its body outline (a ring of Occupied cells at 0.3-0.4 m) is in
// the shared grid. With robot_radius 0.65 the ring's inflation (to ~1.05 m) encloses the
// start, which releaseAround (0.65 m, inflation only) does not open: the robot is boxed in by
// its own body. releaseFootprint (0.5 m) clears the body and its inflation; a real obstacle
// farther away still blocks, and so does another robot's body.
TEST(ExplorationDistanceTransform, OwnBodyInTheGridIsNoObstacleButOthersAre) {
  auto g = uniformGrid(60, 40, 0.1, -1.0f);
  const Cell me{20, 20}, other{45, 20};
  for (const Cell& c : {me, other})
    for (int dy = -4; dy <= 4; ++dy)
      for (int dx = -4; dx <= 4; ++dx) {
        const double r = std::hypot(dx, dy) * 0.1;
        if (r >= 0.3 && r <= 0.4) g.setLogOdds(c.x + dx, c.y + dy, 2.0f);
      }
  TraversabilityParams tp;
  tp.robot_radius = 0.65;
  DistanceTransform boxed;
  boxed.compute(g, tp, {me});
  EXPECT_FALSE(boxed.reachable(Cell{5, 5}));  // without the footprint release: an island

  std::vector<uint8_t> blocked = traversabilityMask(g, tp);
  releaseFootprint(g, me, 0.5, tp, &blocked);
  releaseAround(g, me, tp.robot_radius, &blocked);
  DistanceTransform dt;
  dt.compute(g.width(), g.height(), blocked, {me});
  EXPECT_TRUE(dt.reachable(Cell{5, 5}));
  EXPECT_TRUE(dt.reachable(Cell{55, 35}));
  // The other robot's body and the cells within robot_radius of it stay blocked.
  EXPECT_FALSE(dt.reachable(other));
  EXPECT_FALSE(dt.reachable(Cell{other.x + 9, other.y}));  // 0.9 m: ring 0.4 + 0.5 < 0.65+0.4
  EXPECT_TRUE(dt.reachable(Cell{other.x + 12, other.y}));
  // The same through TraversabilityParams::footprint_radius on the seeds.
  tp.footprint_radius = 0.5;
  DistanceTransform seeded;
  seeded.compute(g, tp, {me});
  EXPECT_TRUE(seeded.reachable(Cell{5, 5}));
  EXPECT_FALSE(seeded.reachable(Cell{other.x + 9, other.y}));
  // Bad input changes nothing: a start outside the grid, a wrong mask size.
  std::vector<uint8_t> before = traversabilityMask(g, tp), m = before;
  releaseFootprint(g, Cell{-5, 3}, 0.5, tp, &m);
  EXPECT_EQ(m, before);
  std::vector<uint8_t> small(10, 1);
  releaseFootprint(g, me, 0.5, tp, &small);
  EXPECT_EQ(small, std::vector<uint8_t>(10, 1));
}

TEST(ExplorationDistanceTransform, MultipleSeedsGiveTheNearestSeedCost) {
  const auto g = uniformGrid(11, 1, 1.0, -1.0f);
  DistanceTransform dt;
  TraversabilityParams tp;
  tp.robot_radius = 0.0;
  dt.compute(g, tp, {Cell{0, 0}, Cell{10, 0}});
  EXPECT_FLOAT_EQ(dt.value(Cell{3, 0}), 3.0f);
  EXPECT_FLOAT_EQ(dt.value(Cell{8, 0}), 2.0f);
}

TEST(ExplorationDistanceTransform, SteepestDescentPathIsOptimalAndConnected) {
  const auto g = asciiGrid({
      "..........",
      "..######..",
      "..#....#..",
      "..#.##.#..",
      "..........",
  });
  DistanceTransform dt;
  TraversabilityParams tp;
  tp.robot_radius = 0.0;
  dt.compute(g, tp, {Cell{0, 4}});
  const Cell goal{4, 2};
  const auto path = dt.pathTo(goal);
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), (Cell{0, 4}));
  EXPECT_EQ(path.back(), goal);
  for (size_t i = 1; i < path.size(); ++i) {
    EXPECT_LE(std::abs(path[i].x - path[i - 1].x), 1);
    EXPECT_LE(std::abs(path[i].y - path[i - 1].y), 1);
    EXPECT_EQ(g.classify(path[i].x, path[i].y), CellClass::OPEN);
  }
  EXPECT_NEAR(pathLength(path), dt.value(goal), 1e-4);
  EXPECT_TRUE(dt.pathTo(Cell{3, 1}).empty());  // inside the wall
}

TEST(ExplorationDistanceTransform, TiesAreBrokenByKeepingTheHeading) {
  // A block between seed (bottom) and goal (top) with two mirror-image ways around it.
  const auto g = asciiGrid({
      ".......",
      ".......",
      "..###..",
      "..###..",
      "..###..",
      ".......",
      ".......",
  });
  DistanceTransform dt;
  TraversabilityParams tp;
  tp.robot_radius = 0.0;
  dt.compute(g, tp, {Cell{3, 6}});
  const Cell goal{3, 0};
  // the two best neighbours of the goal tie exactly (mirror symmetry)
  const float west = dt.value(Cell{2, 1}), east = dt.value(Cell{4, 1});
  ASSERT_NEAR(west, east, 1e-4);
  ASSERT_LT(west, dt.value(Cell{3, 1}));
  const auto via_west = dt.descend(goal, M_PI * 0.75);  // facing north-west
  const auto via_east = dt.descend(goal, M_PI * 0.25);  // facing north-east
  ASSERT_GE(via_west.size(), 2u);
  ASSERT_GE(via_east.size(), 2u);
  EXPECT_EQ(via_west[1], (Cell{2, 1}));
  EXPECT_EQ(via_east[1], (Cell{4, 1}));
  EXPECT_EQ(via_west.back(), (Cell{3, 6}));
  // In open space from (8,4) to (0,0) both the west step and the south-west step lie on
  // shortest paths (4 lateral + 4 diagonal steps in any order). Facing west the robot keeps
  // going west first, facing south-west it starts diagonally; either way one single turn.
  const auto g2 = uniformGrid(9, 9, 1.0, -1.0f);
  dt.compute(g2, tp, {Cell{0, 0}});
  const auto pw = dt.descend(Cell{8, 4}, M_PI);
  const auto psw = dt.descend(Cell{8, 4}, -0.75 * M_PI);
  ASSERT_GE(pw.size(), 2u);
  ASSERT_GE(psw.size(), 2u);
  EXPECT_EQ(pw[1], (Cell{7, 4}));
  EXPECT_EQ(psw[1], (Cell{7, 3}));
  EXPECT_EQ(countTurns(pw), 1);
  EXPECT_EQ(countTurns(psw), 1);
  EXPECT_NEAR(pathLength(pw), 4 + 4 * kS2, 1e-4);
  EXPECT_NEAR(pathLength(psw), 4 + 4 * kS2, 1e-4);
}

TEST(ExplorationDistanceTransform, SimplifyKeepsTurningPoints) {
  const std::vector<Cell> cells{{0, 0}, {1, 0}, {2, 0}, {3, 1}, {4, 2}, {4, 3}};
  const auto s = simplifyPath(cells);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[1], (Cell{2, 0}));
  EXPECT_EQ(s[2], (Cell{4, 2}));
  EXPECT_EQ(countTurns(cells), 2);
}

// inflatedObstacleAt() is the per-cell form of traversabilityMask()'s inflation that
// master_explorer uses for its path-ahead check: at every known cell it must give the mask's
// answer, for radii of 0, 2 and 3 cells.
TEST(ExplorationDistanceTransform, InflatedObstacleAtAgreesWithTheMaskAtKnownCells) {
  const GridParams p = testing_util::gridParams(31, 19, 0.2);
  testing_util::Lcg rnd{777u};
  OccupancyGrid g(p);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const uint32_t r = rnd.percent();
      g.setLogOdds(x, y, r < 4 ? 0.85f : (r < 20 ? 0.0f : -0.41f));  // sparse obstacles
    }
  int known = 0, blocked = 0;
  for (double radius : {0.0, 0.42, 0.6}) {
    TraversabilityParams tp;
    tp.robot_radius = radius;
    const auto mask = traversabilityMask(g, tp);
    const auto offsets = inflationOffsets(g, tp);
    EXPECT_EQ(offsets.size() == 1u, radius < 0.1) << radius;
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        if (g.classify(x, y) == CellClass::UNKNOWN) continue;  // the mask blocks those anyway
        ++known;
        const bool m = mask[g.index(x, y)] != 0;
        blocked += m ? 1 : 0;
        ASSERT_EQ(inflatedObstacleAt(g, offsets, Cell{x, y}), m)
            << x << " " << y << " radius " << radius;
      }
  }
  EXPECT_GT(known, 3 * 31 * 19 / 2);
  EXPECT_GT(blocked, known / 20);
  EXPECT_LT(blocked, known);
}

namespace {
// A 10 m wall along y = 2 with a doorway [c - width/2, c + width/2], seen by 360-beam scans
// from both sides at 0.1 m cells: the grid a master builds at a doorway.
OccupancyGrid doorwayGrid(double centre, double width, double res) {
  testing_util::SegmentWorld w;
  w.wall(0.0, 2.0, centre - width / 2.0, 2.0);
  w.wall(centre + width / 2.0, 2.0, 10.0, 2.0);
  GridParams gp;
  gp.width = static_cast<int>(std::lround(10.0 / res));
  gp.height = static_cast<int>(std::lround(4.0 / res));
  gp.resolution = res;
  gp.origin_x = 0.0;
  gp.origin_y = 0.0;
  OccupancyGrid g(gp);
  for (double x = 1.0; x <= 9.0; x += 0.5)
    for (double y : {0.8, 3.2}) {
      const Pose2D p{x, y, 0.0};
      g.insertScan(p, w.scan(p, 1440, 2.0 * M_PI, 8.0));
    }
  return g;
}
}  // namespace

// Beyond the thesis' dilation: Odete2 (0.8 m across) fits through a 0.9 m doorway (5 cm each
// side), whatever the doorway's position relative to the cells; a 0.6 m gap never lets it by (the
// grid shows gaps a little wider than they are: beams through the gap erode the wall ends).
TEST(ExplorationDistanceTransform, DoorwayFiveCentimetresWiderThanTheBodyIsOpenAtEveryCellOffset) {
  TraversabilityParams tp;
  tp.robot_radius = 0.40;
  for (double offset = 0.0; offset < 0.1; offset += 0.0125) {
    const double c = 5.0 + offset;
    const auto open = doorwayGrid(c, 0.90, 0.1);
    DistanceTransform dt;
    dt.compute(open, tp, {open.worldToCell(Point2D{c, 0.8})});
    EXPECT_TRUE(dt.reachable(open.worldToCell(Point2D{c, 3.2})))
        << "0.9 m doorway at offset " << offset;
    const auto narrow = doorwayGrid(c, 0.60, 0.1);
    dt.compute(narrow, tp, {narrow.worldToCell(Point2D{c, 0.8})});
    EXPECT_FALSE(dt.reachable(narrow.worldToCell(Point2D{c, 3.2})))
        << "0.6 m gap at offset " << offset;
  }
}

// The clearance cost keeps a path in the middle of a 3 m corridor; without it the shortest
// path grazes the inner corner of the bend.
TEST(ExplorationDistanceTransform, ClearanceCostKeepsPathsAwayFromWalls) {
  // An L-shaped corridor 3 m wide: along x from (0,0) to (12,3), then up to (12,12).
  testing_util::SegmentWorld w;
  w.wall(0.0, 0.0, 15.0, 0.0);
  w.wall(15.0, 0.0, 15.0, 12.0);
  w.wall(0.0, 3.0, 12.0, 3.0);
  w.wall(12.0, 3.0, 12.0, 12.0);
  auto g = uniformGrid(150, 120, 0.1, -1.0f);
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x)
      if (w.clearance(g.cellToWorld(Cell{x, y})) < 0.05) g.setLogOdds(x, y, 1.0f);
  TraversabilityParams tp;
  tp.robot_radius = 0.40;
  auto minClearance = [&](const TraversabilityParams& p) {
    DistanceTransform dt;
    dt.compute(g, p, {g.worldToCell(Point2D{1.0, 1.5})});
    const auto path = dt.pathTo(g.worldToCell(Point2D{13.5, 11.0}));
    EXPECT_FALSE(path.empty());
    double m = 1e9;
    for (const auto& c : path) {
      const Point2D q = g.cellToWorld(c);
      if (q.x > 2.0 && q.y < 10.0) m = std::min(m, w.clearance(q));  // away from both ends
    }
    return m;
  };
  const double plain = minClearance(tp);
  tp.comfort_clearance = 1.2;
  tp.clearance_cost = 3.0;
  const double centred = minClearance(tp);
  EXPECT_LT(plain, 0.5);
  EXPECT_GT(centred, 1.0);
}

// The weighted wave is Dijkstra with step cost = length x weight of the cell entered.
TEST(ExplorationDistanceTransform, WeightedWaveMatchesDijkstra) {
  const int w = 40, h = 30;
  testing_util::Lcg rng{7};
  std::vector<uint8_t> blocked(w * h, 0);
  std::vector<float> weight(w * h, 1.0f);
  for (int i = 0; i < w * h; ++i) {
    blocked[i] = rng.percent() < 15 ? 1 : 0;
    weight[i] = 1.0f + 0.04f * static_cast<float>(rng.percent());
  }
  blocked[0] = 0;
  DistanceTransform dt;
  dt.compute(w, h, blocked, {Cell{0, 0}}, &weight);
  const std::vector<double> d = referenceDijkstra(w, h, blocked, Cell{0, 0}, &weight);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double r = d[y * w + x];
      if (std::isinf(r))
        EXPECT_FALSE(dt.reachable(Cell{x, y}));
      else
        EXPECT_NEAR(dt.value(Cell{x, y}), r, 1e-3 * (1.0 + r)) << x << "," << y;
    }
}

TEST(PathCentring, DoorwayPathMovesToTheOpeningsMiddle) {
  // A 0.1 m grid; a wall along row 20 (y 2.0 .. 2.1) with a 10-cell opening, cells x 20 .. 29
  // (x 2.0 .. 3.0: its middle at x 2.5, between the cell centres 2.45 and 2.55). The cell
  // path up the opening runs through x 2.45 - then through 2.35, a cell further left: the
  // centred path runs through the middle to half a cell, where the body has 5 cm more on the
  // tight side; far from walls (clearance >= comfort) nothing moves.
  OccupancyGrid g = uniformGrid(50, 50, 0.1, -2.0f);
  for (int x = 0; x < 50; ++x)
    if (x < 20 || x > 29) g.setLogOdds(x, 20, 2.0f);
  for (double px : {2.45, 2.35}) {
    std::vector<Point2D> path;
    for (int y = 5; y <= 40; ++y) path.push_back({px, y * 0.1 + 0.05});
    PathCentringParams p;
    p.max_shift = 0.1;
    p.comfort = 0.8;
    const std::vector<Point2D> before = path;
    const int moved = centrePath(g, p, &path);
    EXPECT_GT(moved, 0);
    for (size_t i = 0; i < path.size(); ++i) {
      const double y = path[i].y;
      if (y > 1.9 && y < 2.2) {  // in the opening: within half a cell of its middle
        EXPECT_NEAR(path[i].x, 2.5, 0.051) << "y " << y << " from x " << px;
        EXPECT_LE(path[i].x, 2.5 + 1e-9);  // towards the middle, never past it
        EXPECT_GE(path[i].x, px);
      }
      if (std::fabs(y - 2.05) > 1.0) {
        EXPECT_EQ(path[i].x, before[i].x) << y;  // open space
      }
      EXPECT_LE(std::fabs(path[i].x - before[i].x), 0.1 + 1e-9);
      EXPECT_EQ(path[i].y, before[i].y);  // sideways only (the path runs along y)
    }
    EXPECT_EQ(path.front().x, before.front().x);
    EXPECT_EQ(path.back().x, before.back().x);
  }
  // degenerate inputs: nothing moves, nothing breaks
  std::vector<Point2D> two{{2.45, 1.95}, {2.45, 2.05}};
  EXPECT_EQ(centrePath(g, PathCentringParams{}, &two), 0);
  EXPECT_EQ(centrePath(g, PathCentringParams{}, nullptr), 0);
}
