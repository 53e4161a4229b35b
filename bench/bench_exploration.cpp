// Exploration library speed (thesis 4.2): distance transform (eq. 4.1) and frontier detection
// on 1000 x 1000 grids, scan insertion of LMS200-like scans (361 beams, 5 cm cells, ~8 m).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <random>

#include "bench_main.h"
#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/frontier.h"
#include "coop_mapping/exploration/occupancy_grid.h"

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
}  // namespace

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
