// Map fusion figures (thesis 6.5.4 / 7.3; issues 10, 19): OctoMap's insertPointCloud with
// discretize = true against the fast discretised insertion on the same two 48,000-point
// RoSi-like scans at 5 cm, with the same number of threads (2, as map_fusion runs, and 1), 5
// iterations each; their occupied- and free-voxel agreement; one scan registration (GICP) of a
// 48k scan against the global map.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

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

// OctoMap's own insertPointCloud(..., discretize = true) with its ray casting spread over
// `threads` threads, as the library does when it is built with OpenMP (Debian's liboctomap is
// not, so its insertPointCloud casts on one thread): end points discretised and de-duplicated
// (computeDiscreteUpdate), rays cast with computeRayKeys into per-thread KeySets (OpenMP's
// critical sections around one shared set would only be slower), occupied keys removed from
// the free ones, then the same non-lazy updateNode calls (free first, then occupied).
void rawInsertThreaded(octomap::OcTree& tree, const octomap::Pointcloud& scan,
                       const octomap::point3d& origin, int threads) {
  octomap::KeySet endpoints;
  std::vector<octomap::point3d> ends;
  for (size_t i = 0; i < scan.size(); ++i) {
    const octomap::OcTreeKey k = tree.coordToKey(scan[i]);
    if (endpoints.insert(k).second) ends.push_back(tree.keyToCoord(k));
  }
  std::vector<octomap::KeySet> free_sets(threads), occ_sets(threads);
  auto work = [&](int t) {
    octomap::KeyRay ray;
    for (size_t i = t; i < ends.size(); i += threads) {
      if (tree.computeRayKeys(origin, ends[i], ray)) free_sets[t].insert(ray.begin(), ray.end());
      octomap::OcTreeKey key;
      if (tree.coordToKeyChecked(ends[i], key)) occ_sets[t].insert(key);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  for (int t = 1; t < threads; ++t) {
    free_sets[0].insert(free_sets[t].begin(), free_sets[t].end());
    occ_sets[0].insert(occ_sets[t].begin(), occ_sets[t].end());
  }
  for (const auto& k : occ_sets[0]) free_sets[0].erase(k);
  for (const auto& k : free_sets[0]) tree.updateNode(k, false, false);
  for (const auto& k : occ_sets[0]) tree.updateNode(k, true, false);
}

// Raw OctoMap against ours on the same two scans, both from an empty tree, `threads` threads
// each; suffix "" for the threads map_fusion runs with (config/map_fusion.yaml
// octomap_threads: 2), "_1t" for one thread (the library's insertPointCloud call itself).
void insertionFigures(benchmark::State& state, int threads, const std::string& suffix) {
  const auto in = mapFrameScans();
  size_t n = 0;
  for (const auto& s : in) n += s.first.size();
  double raw_s = 0, fast_s = 0, occ_agree = 1, free_agree = 1;
  for (auto _ : state) {
    octomap::OcTree raw(0.05), fast(0.05);
    auto t0 = Clock::now();
    for (const auto& s : in) {
      if (threads == 1)
        raw.insertPointCloud(s.first, s.second, -1.0, false, true);
      else
        rawInsertThreaded(raw, s.first, s.second, threads);
    }
    raw_s += secondsSince(t0);
    FastInsertOptions o;
    o.threads = threads;
    t0 = Clock::now();
    for (const auto& s : in) insertScanFast(fast, s.first, s.second, o);
    fast_s += secondsSince(t0);
    state.PauseTiming();
    occ_agree = std::min(occ_agree, occupiedAgreement(raw, fast));
    free_agree = std::min(free_agree, freeAgreement(raw, fast));
    state.ResumeTiming();
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["octomap_raw" + suffix + "_pts_per_s"] = n * it / raw_s;
  state.counters["octomap_fusion" + suffix + "_pts_per_s"] = n * it / fast_s;
  state.counters["octomap_fusion" + suffix + "_speedup"] = raw_s / fast_s;
  state.counters["octomap_agreement" + suffix + "_occupied"] = occ_agree;
  state.counters["octomap_agreement" + suffix + "_free"] = free_agree;
  if (suffix.empty()) {
    state.counters["octomap_agreement"] = std::min(occ_agree, free_agree);
    state.counters["octomap_threads"] = threads;
    state.counters["octomap_bench_points"] = static_cast<double>(n);
  }
}

static void octomap_insertion_figures(benchmark::State& state) { insertionFigures(state, 2, ""); }
BENCHMARK(octomap_insertion_figures)->Iterations(5)->Unit(benchmark::kMillisecond);

static void octomap_insertion_figures_1t(benchmark::State& state) {
  insertionFigures(state, 1, "_1t");
}
BENCHMARK(octomap_insertion_figures_1t)->Iterations(5)->Unit(benchmark::kMillisecond);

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
      Eigen::AngleAxisd(fixed.linear() * scans()[1].pose.linear().transpose()).angle() * 180 / M_PI;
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
