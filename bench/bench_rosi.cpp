// RoSi range capture speed and accuracy (thesis 6.5; Table 7.5: RoSi door position ~3.4 cm).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <ctime>

#include "bench_main.h"
#include "coop_mapping/rosi/geometric_features.h"
#include "coop_mapping/rosi/laser_detector.h"
#include "coop_mapping/rosi/synthetic_scene.h"
#include "coop_mapping/rosi/triangulation.h"

namespace r = coop_mapping::rosi;

namespace {

const cv::Vec3b kWall(190, 190, 190), kBlue(170, 60, 20), kRed(20, 20, 210);

// A corridor-like room with two doors and an extinguisher: the default 48,120-point scan.
struct Capture {
  std::vector<r::LineData> lines;
  r::CameraModel camera = r::makeRosiCamera(1280, 960, 70.0 * M_PI / 180.0);
  cv::Mat image;
  Capture() {
    r::SyntheticScene s;
    s.addRoom({-6, -2.5, -0.8}, {12, 2.5, 2.2}, kWall);
    s.addDoor({5.0, 2.48, 0.2}, -M_PI / 2, 1.0, 2.0, kBlue);
    s.addDoor({4.0, -2.48, 0.2}, M_PI / 2, 1.0, 2.0, kBlue);
    s.addCylinder({6.0, 2.3, -0.3}, 0.075, 0.4, kRed);
    r::ScanSpec spec;
    spec.noise_sigma = 0.005;
    lines = s.scan(spec);
    image = s.render(camera);
  }
};

const Capture& capture() {
  static const Capture c;
  return c;
}

}  // namespace

// The keys end in "_48k", not in a unit suffix: the mean time per iteration is reported as a
// counter in milliseconds. The code is single-threaded and does no I/O, so the calling
// thread's CPU time is its cost on one core, unaffected by other jobs on a shared machine.
static double threadMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

static void rosi_assemble_48k(benchmark::State& state) {
  const Capture& c = capture();
  r::RangeImage img;
  std::string err;
  double ms = 0.0;
  for (auto _ : state) {
    const double t0 = threadMs();
    r::assembleRangeImage(c.lines, r::GeometryConfig(), &img, nullptr, &err);
    r::applyTexture(c.image, c.camera, r::TextureConfig(), &img, nullptr, &err);
    benchmark::DoNotOptimize(img.points.data());
    ms += threadMs() - t0;
  }
  state.counters["rosi_assemble_ms_48k"] = ms / static_cast<double>(state.iterations());
  state.counters["rosi_points_per_scan"] = static_cast<double>(img.validCount());
}
BENCHMARK(rosi_assemble_48k)->Unit(benchmark::kMillisecond);

static void rosi_triangulate_48k(benchmark::State& state) {
  const Capture& c = capture();
  r::RangeImage img;
  std::string err;
  r::assembleRangeImage(c.lines, r::GeometryConfig(), &img, nullptr, &err);
  size_t tris = 0;
  double ms = 0.0;
  for (auto _ : state) {
    const double t0 = threadMs();
    const r::Mesh m = r::triangulate(img, r::TriangulationConfig());
    tris = m.triangles.size();
    benchmark::DoNotOptimize(m.triangles.data());
    ms += threadMs() - t0;
  }
  state.counters["rosi_triangulate_ms_48k"] = ms / static_cast<double>(state.iterations());
  state.counters["rosi_triangles_per_scan"] = static_cast<double>(tris);
}
BENCHMARK(rosi_triangulate_48k)->Unit(benchmark::kMillisecond);

static void _rosi_features_ms(benchmark::State& state) {
  const Capture& c = capture();
  r::RangeImage img;
  std::string err;
  r::assembleRangeImage(c.lines, r::GeometryConfig(), &img, nullptr, &err);
  r::applyTexture(c.image, c.camera, r::TextureConfig(), &img, nullptr, &err);
  for (auto _ : state) {
    auto f = r::extractGeometricFeatures(c.image, r::defaultFeatureClasses(), r::FeatureConfig(),
                                         &img, nullptr);
    benchmark::DoNotOptimize(f.data());
  }
}
BENCHMARK(_rosi_features_ms)->Unit(benchmark::kMillisecond);

// Door position error: doors at known poses (2-8 m window, frontal to 45 degrees), LMS200
// errors (5 mm statistical, +15 mm systematic: Table B.3); mean distance of the detected leaf
// centre to the truth.
static double doorPositionError(int* found, int* total) {
  const struct {
    double x, y, view;
  } doors[] = {{3.0, -0.5, 0.0},  {4.5, 0.8, 0.3}, {5.5, -1.2, -0.6},
               {3.5, 1.0, 0.785}, {6.5, 0.0, 0.0}, {4.0, -1.0, -0.785}};
  double sum = 0.0;
  *found = 0;
  *total = 0;
  for (const auto& d : doors) {
    r::SyntheticScene s;
    s.addRoom({-6, -5, -0.8}, {10, 5, 2.2}, kWall);
    const Eigen::Vector3d centre(d.x, d.y, 0.2);
    s.addDoor(centre, std::atan2(-d.y, -d.x) + d.view, 1.0, 2.0, kBlue);
    r::ScanSpec spec;
    spec.noise_sigma = 0.005;
    spec.range_bias = 0.015;
    spec.seed = 100 + *total;
    const r::CameraModel cam = r::makeRosiCamera(1280, 960, 70.0 * M_PI / 180.0);
    r::RangeImage img;
    std::string err;
    r::assembleRangeImage(s.scan(spec), r::GeometryConfig(), &img, nullptr, &err);
    const cv::Mat bgr = s.render(cam);
    r::applyTexture(bgr, cam, r::TextureConfig(), &img, nullptr, &err);
    const auto f = r::extractGeometricFeatures(bgr, r::defaultFeatureClasses(), r::FeatureConfig(),
                                               &img, nullptr);
    ++*total;
    if (f.size() == 1 && f[0].name == "door") {
      ++*found;
      sum += (f[0].centre - centre).norm();
    }
  }
  return *found ? sum / *found : 1.0;
}

static void rosi_door_accuracy(benchmark::State& state) {
  for (auto _ : state) {
    int found = 0, total = 0;
    const double err = doorPositionError(&found, &total);
    // Undetected doors count as a 1 m error so a broken detector cannot look accurate.
    const double mean = (err * found + 1.0 * (total - found)) / total;
    coop_bench::addFigure("rosi_door_position_error_m", mean);
    coop_bench::addFigure("rosi_door_detection_rate", static_cast<double>(found) / total);
  }
}
BENCHMARK(rosi_door_accuracy)->Iterations(1)->Unit(benchmark::kMillisecond);
