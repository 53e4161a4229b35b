// Map fusion figures (thesis 6.5.4 / 7.3; issue 10): plain OctoMap insertion against the fast
// discretised insertion on the same 48,000-point RoSi-like scans at 5 cm, their occupied-voxel
// agreement, and one scan registration (GICP) of a 48k scan against the global map.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <chrono>
#include <string>

#include "bench_main.h"
#include "coop_mapping/fusion/fast_octomap.h"
#include "coop_mapping/fusion/map_fusion.h"
#include "coop_mapping/fusion/synthetic_room.h"

using namespace coop_mapping::fusion;

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

SyntheticRoom benchRoom() {
  SyntheticRoom room = SyntheticRoom::standard();
  room.size_x = 12.0;
  room.size_y = 8.0;
  room.height = 3.0;
  return room;
}

// 200 lines x 240 points = 48,000 points per scan.
Scan rosiScan(const Eigen::Isometry3d& p, uint32_t task) {
  SyntheticScanOptions o;
  o.lines = 200;
  o.points_per_line = 240;
  o.seed = task + 1;
  Scan s = syntheticScan(benchRoom(), p, o);
  s.source = "slave1";
  s.task_id = task;
  return s;
}

const std::vector<Scan>& scans() {
  static const std::vector<Scan> s = {rosiScan(pose(3.0, 3.0, 1.0, 0.0), 0),
                                      rosiScan(pose(8.0, 4.5, 1.1, 0.8), 1)};
  return s;
}

std::vector<std::pair<octomap::Pointcloud, octomap::point3d>> mapFrameScans() {
  std::vector<std::pair<octomap::Pointcloud, octomap::point3d>> out;
  for (const auto& s : scans()) {
    octomap::Pointcloud pc;
    for (const auto& p : transformPoints(s.points, homogeneousTransform(s.pose)))
      pc.push_back(p.x, p.y, p.z);
    const Eigen::Vector3d o = s.pose.translation();
    out.emplace_back(pc, octomap::point3d(o.x(), o.y(), o.z()));
  }
  return out;
}

}  // namespace

static void octomap_insertion_figures(benchmark::State& state) {
  const auto in = mapFrameScans();
  size_t n = 0;
  for (const auto& s : in) n += s.first.size();
  double raw_s = 0, fast_s = 0, agreement = 0;
  for (auto _ : state) {
    octomap::OcTree raw(0.05), fast(0.05);
    auto t0 = Clock::now();
    for (const auto& s : in) raw.insertPointCloud(s.first, s.second);
    raw_s += secondsSince(t0);
    FastInsertOptions o;
    o.threads = 2;
    t0 = Clock::now();
    for (const auto& s : in) insertScanFast(fast, s.first, s.second, o);
    fast_s += secondsSince(t0);
    agreement = occupiedAgreement(raw, fast);
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["octomap_raw_pts_per_s"] = n * it / raw_s;
  state.counters["octomap_fusion_pts_per_s"] = n * it / fast_s;
  state.counters["octomap_agreement"] = agreement;
  state.counters["octomap_fusion_speedup"] = raw_s / fast_s;
  state.counters["octomap_bench_points"] = static_cast<double>(n);
}
BENCHMARK(octomap_insertion_figures)->Iterations(1)->Unit(benchmark::kMillisecond);

static void fusion_icp_figures(benchmark::State& state) {
  FusionOptions fo;
  fo.registration = false;
  MapFusion map(fo);
  map.addScan(scans()[0]);
  const auto target = map.globalPoints();
  // Second scan with a 10 cm / 3 deg error of its scanning pose.
  Eigen::Isometry3d wrong = scans()[1].pose;
  wrong.translation() += Eigen::Vector3d(0.06, -0.07, 0.0387);
  wrong.linear() = Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d(0.2, -0.3, 1).normalized())
                       .toRotationMatrix() *
                   wrong.linear();
  std::vector<Eigen::Vector3f> source;
  for (const auto& p : transformPoints(scans()[1].points, homogeneousTransform(wrong)))
    source.emplace_back(p.x, p.y, p.z);
  ScanRegistration reg;
  double total = 0;
  RegistrationResult r;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    r = reg.align(source, target, wrong.translation());
    total += secondsSince(t0);
  }
  if (!r.accepted) state.SkipWithError(("registration rejected: " + r.message).c_str());
  const Eigen::Isometry3d fixed = r.correction * wrong;
  state.counters["fusion_icp_ms_48k"] = 1e3 * total / state.iterations();
  state.counters["fusion_icp_source_points"] = static_cast<double>(source.size());
  state.counters["fusion_icp_residual_m"] =
      (fixed.translation() - scans()[1].pose.translation()).norm();
  state.counters["fusion_icp_residual_deg"] =
      Eigen::AngleAxisd(fixed.linear() * scans()[1].pose.linear().transpose()).angle() * 180 /
      M_PI;
}
BENCHMARK(fusion_icp_figures)->Iterations(3)->Unit(benchmark::kMillisecond);

// Whole fusion of one 48k scan into a map holding another one (registration, OctoMap, cloud,
// mesh).
static void fusion_add_scan_48k_ms(benchmark::State& state) {
  for (auto _ : state) {
    state.PauseTiming();
    MapFusion map;
    map.addScan(scans()[0]);
    state.ResumeTiming();
    benchmark::DoNotOptimize(map.addScan(scans()[1]));
  }
}
BENCHMARK(fusion_add_scan_48k_ms)->Iterations(2)->Unit(benchmark::kMillisecond);
