// Frontier cells and frontier regions (thesis 4.2.1, Fig. 4.2) on hand-built grids.
#include <gtest/gtest.h>

#include <algorithm>

#include "coop_mapping/exploration/frontier.h"
#include "coop_mapping/exploration/planner.h"
#include "exploration_test_util.h"

using namespace coop_mapping::exploration;
using testing_util::asciiGrid;

TEST(ExplorationFrontier, FrontierCellsAreOpenCellsNextToUnknown) {
  const auto g = asciiGrid({
      "##########",
      "#....????#",
      "#....????#",
      "#....#####",
      "##########",
  });
  const auto mask = frontierCells(g);
  std::vector<Cell> cells;
  for (int i = 0; i < static_cast<int>(mask.size()); ++i)
    if (mask[i]) cells.push_back(g.cellOf(i));
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0], (Cell{4, 1}));
  EXPECT_EQ(cells[1], (Cell{4, 2}));
}

TEST(ExplorationFrontier, DiagonalUnknownIsNotAFrontier) {
  const auto g = asciiGrid({
      "###",
      "#.#",
      "##?",
  });
  const auto mask = frontierCells(g);
  EXPECT_EQ(std::count(mask.begin(), mask.end(), 1), 0);
}

TEST(ExplorationFrontier, RegionGrowingSplitsSeparateFrontiersAndDropsSmallOnes) {
  // Three frontiers: left (4 cells), right (2 cells), a one-cell speck at the bottom.
  const auto g = asciiGrid({
      "?###########?",
      "?...........?",
      "?...........?",
      "?...........#",
      "?...........#",
      "#...........#",
      "######?######",
  });
  FrontierParams fp;
  fp.robot_width = 2.0;  // 2 cells of 1 m
  auto regions = findFrontierRegions(g, fp);
  ASSERT_EQ(regions.size(), 2u);
  // sorted by first cell (row-major): the left column starts at (1,1), the right at (11,1)
  EXPECT_EQ(regions[0].cells.size(), 4u);
  EXPECT_EQ(regions[1].cells.size(), 2u);
  EXPECT_NEAR(regions[0].centroid.x, 1.5, 1e-9);
  EXPECT_NEAR(regions[0].centroid.y, 3.0, 1e-9);  // rows 1..4 -> centres 1.5..4.5
  EXPECT_NEAR(regions[1].centroid.x, 11.5, 1e-9);
  EXPECT_NEAR(regions[1].centroid.y, 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(regions[0].extent, 4.0);
  fp.robot_width = 1.0;
  EXPECT_EQ(findFrontierRegions(g, fp).size(), 3u);  // the speck at (6,5) counts now
  fp.min_cells = 5;
  EXPECT_TRUE(findFrontierRegions(g, fp).empty());
}

TEST(ExplorationFrontier, CentroidOffTheFrontierIsSnappedToTheNearestRegionCell) {
  // L-shaped frontier along the top row and the right column of an open 5 x 5 block:
  // its centroid (4.39, 4.39) lies inside the open block, in cell (4,4).
  const auto g = asciiGrid({
      "#######",
      "#.....?",
      "#.....?",
      "#.....?",
      "#.....?",
      "#.....?",
      "#??????",
  });
  FrontierParams fp;
  fp.robot_width = 1.0;
  const auto regions = findFrontierRegions(g, fp);
  ASSERT_EQ(regions.size(), 1u);
  const auto& r = regions[0];
  EXPECT_EQ(r.cells.size(), 9u);
  const Cell centroid_cell = g.worldToCell(r.centroid);
  EXPECT_EQ(centroid_cell, (Cell{4, 4}));  // not a frontier cell
  EXPECT_TRUE(std::find(r.cells.begin(), r.cells.end(), r.target) != r.cells.end());
  EXPECT_TRUE(r.target == (Cell{4, 5}) || r.target == (Cell{5, 4}))
      << r.target.x << "," << r.target.y;
}

TEST(ExplorationFrontier, SnapTargetsMovesToReachableCellsOrMarksUnreachable) {
  // Frontier column at x=1 rows 1..5, but rows 1..3 are cut off from the robot by a wall.
  const auto g = asciiGrid({
      "#######",
      "?.#####",
      "?.#...#",
      "?.#...#",
      "?.....#",
      "?.....#",
      "#######",
  });
  FrontierParams fp;
  fp.robot_width = 1.0;
  auto regions = findFrontierRegions(g, fp);
  ASSERT_EQ(regions.size(), 1u);
  DistanceTransform dt;
  TraversabilityParams tp;
  tp.robot_radius = 0.0;
  std::vector<uint8_t> blocked = traversabilityMask(g, tp);
  // block the passage at rows 1..3 artificially: only rows 4..5 reachable
  blocked[g.index(1, 3)] = 1;
  dt.compute(g.width(), g.height(), blocked, {Cell{4, 4}});
  snapTargets(g, dt, &regions);
  EXPECT_TRUE(regions[0].reachable);
  EXPECT_EQ(regions[0].target, (Cell{1, 4}));  // centroid row 3 blocked -> nearest reachable
  dt.compute(g.width(), g.height(), std::vector<uint8_t>(g.size(), 1), {Cell{4, 4}});
  snapTargets(g, dt, &regions);
  EXPECT_FALSE(regions[0].reachable);
}

// frontierWithin() is the regional form of frontierCells() that master_explorer uses for its
// early-arrival check: on random grids it must agree with the whole-grid mask for every cell
// and window radius (border windows included).
TEST(ExplorationFrontier, FrontierWithinAgreesWithTheWholeGridMask) {
  const GridParams p = testing_util::gridParams(23, 17, 0.2);
  testing_util::Lcg rnd{12345u};
  int checks = 0, positives = 0;
  for (int trial = 0; trial < 5; ++trial) {
    OccupancyGrid g(p);
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        const uint32_t r = rnd.percent();
        // mostly unknown with sparse open patches: frontier windows are both present and absent
        g.setLogOdds(x, y, r < 70 ? 0.0f : (r < 92 ? -0.41f : 0.85f));
      }
    const auto mask = frontierCells(g);
    for (int radius : {0, 1, 3}) {
      for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
          bool expect = false;
          for (int dy = -radius; dy <= radius; ++dy)
            for (int dx = -radius; dx <= radius; ++dx)
              if (g.inBounds(x + dx, y + dy) && mask[g.index(x + dx, y + dy)]) expect = true;
          ASSERT_EQ(frontierWithin(g, Cell{x, y}, radius), expect)
              << x << " " << y << " r " << radius;
          ++checks;
          positives += expect ? 1 : 0;
        }
    }
  }
  EXPECT_EQ(checks, 5 * 3 * 23 * 17);
  EXPECT_GT(positives, checks / 10);  // both answers occur
  EXPECT_LT(positives, checks - checks / 10);
}

namespace {

/// 0.1 m cells: a room, a 0.3 m slot in its right wall, unknown space behind it.
OccupancyGrid slotRoom() {
  return asciiGrid(
      {
          "####################",
          "#..........#????????",
          "#..........#????????",
          "#..........#????????",
          "#..........#????????",
          "#.............??????",
          "#.............??????",
          "#.............??????",
          "#..........#????????",
          "#..........#????????",
          "#..........#????????",
          "####################",
      },
      0.1);
}

}  // namespace

// The "done" line: a robot with frontier only behind a gap it cannot pass is done, and says
// that frontier is unreachable and where (issue 18: not "no region left").
TEST(ExplorationFrontier, DoneSaysWhichFrontierIsUnreachable) {
  const OccupancyGrid g = slotRoom();
  PlannerParams pp;
  pp.traversability.robot_radius = 0.30;  // blocked within 0.25 m of a wall cell: the slot is shut
  pp.frontier.robot_width = 0.2;
  ExplorationPlanner planner(pp, std::make_unique<FrontierStrategy>(StrategyParams{}));
  StrategyInput in;
  in.self = "master1";
  in.pose = Pose2D{0.45, 0.55, 0.0};
  const PlanResult r = planner.plan(g, in);
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.region, -1);
  const FrontierLeft fl = frontierLeft(r, planner);
  EXPECT_EQ(fl.unreachable_regions, 1);
  EXPECT_NEAR(fl.unreachable_m, 0.5, 1e-9);  // 5 open cells of the slot border unknown space
  ASSERT_EQ(fl.largest.size(), 1u);
  EXPECT_NEAR(fl.largest[0].target_world.x, 1.35, 0.06);
  const std::string line = fl.describe();
  EXPECT_NE(line.find("1 frontier regions (0.5 m) unreachable"), std::string::npos) << line;
  EXPECT_NE(line.find("largest: 0.5 m at (1.4,"), std::string::npos) << line;
}

// A no-go place (ExplorationPlanner::addNoGo: where the master was blocked by a wall it could
// not pass) shuts the slot for the wave until the failures are forgiven.
TEST(ExplorationFrontier, NoGoPlaceShutsAGapUntilForgiven) {
  const OccupancyGrid g = slotRoom();
  PlannerParams pp;
  pp.traversability.robot_radius = 0.15;  // the 0.3 m slot is open for the wave
  pp.frontier.robot_width = 0.2;
  ExplorationPlanner planner(pp, std::make_unique<FrontierStrategy>(StrategyParams{}));
  StrategyInput in;
  in.self = "master1";
  in.pose = Pose2D{0.45, 0.55, 0.0};
  const PlanResult open = planner.plan(g, in);
  ASSERT_FALSE(open.done);
  ASSERT_GE(open.region, 0);
  EXPECT_GT(open.target.x, 1.2);  // behind the slot
  planner.addNoGo(Point2D{1.15, open.target.y}, 0.15);
  const PlanResult shut = planner.plan(g, in);
  EXPECT_TRUE(shut.done);
  EXPECT_EQ(frontierLeft(shut, planner).unreachable_regions, 1);
  planner.forgiveFailures();
  EXPECT_TRUE(planner.noGo().empty());
  EXPECT_FALSE(planner.plan(g, in).done);
}
