// Simulated sensor speed (issue 3): stereo pair rendering, LMS200 planar scan, RoSi scan.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>

#include "bench_main.h"
#include "coop_mapping/sim/lms200.h"
#include "coop_mapping/sim/renderer.h"
#include "coop_mapping/sim/rosi_scanner.h"
#include "coop_mapping/sim/world.h"

namespace s = coop_mapping::sim;

namespace {
const s::World& computerCenter() {
  static const std::unique_ptr<s::World> w = [] {
    std::string err;
    auto l = s::World::load("computer_center_60x20", &err);
    if (!l) {
      std::fprintf(stderr, "bench_sim: %s\n", err.c_str());
      std::exit(1);
    }
    return std::make_unique<s::World>(std::move(*l));
  }();
  return *w;
}

Eigen::Isometry3d cameraAt(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d zo(std::cos(yaw), std::sin(yaw), 0), xo(std::sin(yaw), -std::cos(yaw), 0),
      yo(0, 0, -1);
  T.linear().col(0) = xo;
  T.linear().col(1) = yo;
  T.linear().col(2) = zo;
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}
}  // namespace

// A 640x480 Bumblebee pair in the corridor loop, looking down the long corridor.
static void render_stereo_pair_ms(benchmark::State& state) {
  const s::World& w = computerCenter();
  s::StereoRig rig(w, s::CameraIntrinsics::centred(640, 480, 500.0), 0.12);
  s::RenderOptions o;
  s::RenderOutput l, r;
  uint32_t seed = 1;
  for (auto _ : state) {
    o.noise_seed = seed++;
    rig.renderPair(cameraAt(6.0, 4.2, 1.1, 0.0), o, nullptr, &l, &r);
    benchmark::DoNotOptimize(l.image.data);
  }
}
BENCHMARK(render_stereo_pair_ms)->Unit(benchmark::kMillisecond);

// 361 beams (180 deg at 0.5 deg) with noise, in the corridor loop.
static void planar_scan_us(benchmark::State& state) {
  const s::World& w = computerCenter();
  s::Lms200 laser(s::Lms200Config{}, 3);
  std::vector<float> ranges, intens;
  for (auto _ : state) {
    laser.scan(w, s::Pose2{6.0, 4.2, 0.0}, 0.3, nullptr, &ranges, &intens);
    benchmark::DoNotOptimize(ranges.data());
  }
}
BENCHMARK(planar_scan_us)->Unit(benchmark::kMicrosecond);

// A full RoSi range image (120 lines x 401 points = 48,120 points) in the corridor loop.
static void rosi_scan_ms(benchmark::State& state) {
  const s::World& w = computerCenter();
  s::RosiScanner scanner(s::RosiConfig{}, 5);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(6.2, 4.2, 0.8);
  std::vector<s::RosiLineScan> lines;
  for (auto _ : state) {
    scanner.fullScan(w, T, 0.0, nullptr, &lines);
    benchmark::DoNotOptimize(lines.data());
  }
}
BENCHMARK(rosi_scan_ms)->Unit(benchmark::kMillisecond);
