// Exploration library speed (thesis 4.2): distance transform (eq. 4.1) and frontier detection
// on 1000 x 1000 grids, scan insertion of LMS200-like scans (361 beams, 5 cm cells, ~8 m).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <random>

#include "bench_main.h"
#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/frontier.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/view_planner.h"

using namespace coop_mapping::exploration;

namespace {
// 1000 x 1000 cells at 5 cm: open space with 400 random wall segments (seeded).
OccupancyGrid obstacleGrid() {
  GridParams p;
  p.width = 1000;
  p.height = 1000;
  p.resolution = 0.05;
  p.origin_x = 0;
  p.origin_y = 0;
  OccupancyGrid g(p);
  for (int y = 0; y < 1000; ++y)
    for (int x = 0; x < 1000; ++x) g.setLogOdds(x, y, -1.0f);
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> pos(0, 999), len(20, 120), dir(0, 1);
  for (int k = 0; k < 400; ++k) {
    const int x0 = pos(rng), y0 = pos(rng), l = len(rng), d = dir(rng);
    for (int i = 0; i < l; ++i) {
      const int x = d ? x0 + i : x0, y = d ? y0 : y0 + i;
      if (x < 1000 && y < 1000) g.setLogOdds(x, y, 2.0f);
    }
  }
  return g;
}

// Half-explored grid: left half open with walls, right half unknown with open pockets.
OccupancyGrid frontierGrid() {
  OccupancyGrid g = obstacleGrid();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pos(0, 999);
  for (int y = 0; y < 1000; ++y)
    for (int x = 500; x < 1000; ++x) g.setLogOdds(x, y, 0.0f);
  for (int k = 0; k < 200; ++k) {
    const int cx = 500 + pos(rng) / 2, cy = pos(rng);
    for (int y = cy - 10; y < cy + 10; ++y)
      for (int x = cx - 10; x < cx + 10; ++x)
        if (x >= 0 && y >= 0 && x < 1000 && y < 1000) g.setLogOdds(x, y, -1.0f);
  }
  return g;
}
// A 130 x 130 m grid at `res` holding a mapped 120 x 60 m office floor (the rest Unknown): a
// 3 m corridor every 12 m joined by one 3 m corridor across them, 6 x 4.5 m rooms on both sides
// with 1.6 m doors (the slaves' 0.65 m inflation passes), one cell walls.
OccupancyGrid officeGrid(double res) {
  GridParams p;
  p.width = p.height = static_cast<int>(std::lround(130.0 / res));
  p.resolution = res;
  p.origin_x = p.origin_y = 0.0;
  OccupancyGrid g(p);
  auto fill = [&](double x0, double y0, double x1, double y1, float l) {
    for (int y = static_cast<int>(std::lround(y0 / res));
         y < static_cast<int>(std::lround(y1 / res)); ++y)
      for (int x = static_cast<int>(std::lround(x0 / res));
           x < static_cast<int>(std::lround(x1 / res)); ++x)
        if (g.inBounds(x, y)) g.setLogOdds(x, y, l);
  };
  fill(5, 35, 125, 95, 1.0f);  // walls everywhere, then the open parts
  for (double cy = 35; cy + 12 <= 95 + 1e-9; cy += 12) {
    fill(5 + res, cy + 4.5, 125 - res, cy + 7.5, -1.0f);  // corridor
    for (double x = 5 + res; x + 6 <= 125; x += 6) {
      fill(x, cy + res, x + 6 - res, cy + 4.5 - res, -1.0f);       // room below
      fill(x, cy + 7.5 + res, x + 6 - res, cy + 12 - res, -1.0f);  // room above
      fill(x + 2.2, cy + 4.5 - res, x + 3.8, cy + 4.5, -1.0f);     // doors
      fill(x + 2.2, cy + 7.5, x + 3.8, cy + 7.5 + res, -1.0f);
    }
  }
  fill(62, 35 + res, 65, 95 - res, -1.0f);
  return g;
}

void viewPlan(benchmark::State& state, double res, bool replan) {
  const OccupancyGrid g = officeGrid(res);
  ViewPlannerParams vpp;
  vpp.max_scans = 100000;    // the whole floor in one plan
  vpp.min_clearance = 0.65;  // config/master_explorer.yaml (the slaves' inflation)
  ViewPlanner vp(vpp);
  const std::vector<Point2D> seeds{{10, 41}, {12, 41}};
  std::vector<ExistingScan> existing;
  ViewPlanResult r = vp.plan(g, seeds, existing);
  if (replan)  // the steady state: the same grid with the first plan's scans planned already
    for (const auto& s : r.scans) existing.push_back({s.pose, false});
  for (auto _ : state) {
    r = vp.plan(g, seeds, existing);
    benchmark::DoNotOptimize(r.scans.data());
  }
  const std::string tag = std::string(replan ? "view_planner_replan" : "view_planner") + "_130m_" +
                          std::to_string(static_cast<int>(std::lround(res * 100))) + "cm";
  coop_bench::addFigure(tag + "_scans",
                        static_cast<double>(replan ? existing.size() : r.scans.size()));
  coop_bench::addFigure(tag + "_coverage",
                        r.wall_cells ? static_cast<double>(r.covered_after) / r.wall_cells : 0.0);
}
}  // namespace

static void view_planner_ms_130m_20cm(benchmark::State& state) { viewPlan(state, 0.2, false); }
BENCHMARK(view_planner_ms_130m_20cm)->Unit(benchmark::kMillisecond);
static void view_planner_ms_130m_10cm(benchmark::State& state) { viewPlan(state, 0.1, false); }
BENCHMARK(view_planner_ms_130m_10cm)->Unit(benchmark::kMillisecond);
static void view_planner_replan_ms_130m_20cm(benchmark::State& state) {
  viewPlan(state, 0.2, true);
}
BENCHMARK(view_planner_replan_ms_130m_20cm)->Unit(benchmark::kMillisecond);

static void distance_transform_ms_1000x1000(benchmark::State& state) {
  cv::setNumThreads(1);
  const OccupancyGrid g = obstacleGrid();
  TraversabilityParams tp;
  tp.robot_radius = 0.15;
  const std::vector<uint8_t> blocked = traversabilityMask(g, tp);
  DistanceTransform dt;
  size_t reached = 0;
  for (auto _ : state) {
    dt.compute(g.width(), g.height(), blocked, {Cell{500, 500}});
    benchmark::DoNotOptimize(dt.values().data());
  }
  for (int y = 0; y < 1000; ++y)
    for (int x = 0; x < 1000; ++x) reached += dt.reachable(Cell{x, y});
  coop_bench::addFigure("distance_transform_reached_cells_1000x1000", static_cast<double>(reached));
}
BENCHMARK(distance_transform_ms_1000x1000)->Unit(benchmark::kMillisecond);

static void traversability_mask_ms_1000x1000(benchmark::State& state) {
  cv::setNumThreads(1);
  const OccupancyGrid g = obstacleGrid();
  TraversabilityParams tp;
  tp.robot_radius = 0.15;
  for (auto _ : state) benchmark::DoNotOptimize(traversabilityMask(g, tp).data());
}
BENCHMARK(traversability_mask_ms_1000x1000)->Unit(benchmark::kMillisecond);

static void frontier_detection_ms_1000x1000(benchmark::State& state) {
  const OccupancyGrid g = frontierGrid();
  FrontierParams fp;
  size_t regions = 0;
  for (auto _ : state) {
    const auto r = findFrontierRegions(g, fp);
    regions = r.size();
    benchmark::DoNotOptimize(regions);
  }
  coop_bench::addFigure("frontier_regions_1000x1000", static_cast<double>(regions));
}
BENCHMARK(frontier_detection_ms_1000x1000)->Unit(benchmark::kMillisecond);

static void scan_insert_us_per_scan(benchmark::State& state) {
  GridParams p;
  p.width = 400;
  p.height = 400;
  p.resolution = 0.05;
  p.origin_x = -10;
  p.origin_y = -10;
  OccupancyGrid g(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> range(7.0f, 8.0f);
  LaserScan2D scan;
  scan.angle_min = -M_PI / 2;
  scan.angle_increment = M_PI / 360.0;
  scan.range_max = 8.1;
  scan.ranges.resize(361);
  for (auto& r : scan.ranges) r = range(rng);
  double theta = 0.0;
  for (auto _ : state) {
    theta += 0.1;
    benchmark::DoNotOptimize(g.insertScan(Pose2D{0.0, 0.0, theta}, scan));
  }
}
BENCHMARK(scan_insert_us_per_scan)->Unit(benchmark::kMicrosecond);
