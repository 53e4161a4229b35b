// EKF-SLAM speed (appendix A: A.14 prediction, A.15-A.23 update with 500 landmarks) and
// accuracy on the simulated computer-centre loop (thesis 7.4).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>

#include "bench_main.h"
#include "coop_mapping/slam/ekf_slam.h"
#include "coop_mapping/slam/loop_simulation.h"

namespace s = coop_mapping::slam;

namespace {

// A filter with n landmarks around the robot, all correlated (built by real augmentations).
s::EkfSlam filterWith(size_t n, std::vector<s::Observation>* obs) {
  s::EkfConfig cfg;
  cfg.max_misses = 0;
  s::EkfSlam ekf(cfg);
  ekf.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-4, 1e-4, 1e-5).asDiagonal());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d so(0.2, 0.06, 1.1);
  for (size_t i = 0; i < n; ++i) {
    s::Observation o;
    o.z = Eigen::Vector3d(2.0 + 3.0 * std::abs(u(rng)), 0.5 * u(rng), 0.3 * u(rng));
    o.landmark_class = s::kClassDoor;
    o.sensor_offset = so;
    ekf.addLandmark(o);
    obs->push_back(o);
    ekf.predict(0.01, 0.002, 0.05);
  }
  return ekf;
}

}  // namespace

// The keys carry the unit before "_n500", so bench_main's unit-suffix rule does not apply:
// the mean wall time per iteration is added as a figure (the last, longest run wins).
static void ekf_update_ms_n500(benchmark::State& state) {
  std::vector<s::Observation> obs;
  s::EkfSlam ekf = filterWith(500, &obs);
  size_t k = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const size_t i = (k++ * 37) % obs.size();
    benchmark::DoNotOptimize(ekf.update(i, obs[i]));
  }
  const std::chrono::duration<double, std::milli> dt = std::chrono::steady_clock::now() - t0;
  if (state.iterations() > 0)
    coop_bench::addFigure("ekf_update_ms_n500", dt.count() / state.iterations());
}
BENCHMARK(ekf_update_ms_n500)->Unit(benchmark::kMillisecond);

static void ekf_predict_us_n500(benchmark::State& state) {
  std::vector<s::Observation> obs;
  s::EkfSlam ekf = filterWith(500, &obs);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    ekf.predict(0.01, 0.001, 0.05);
    benchmark::ClobberMemory();
  }
  const std::chrono::duration<double, std::micro> dt = std::chrono::steady_clock::now() - t0;
  if (state.iterations() > 0)
    coop_bench::addFigure("ekf_predict_us_n500", dt.count() / state.iterations());
}
BENCHMARK(ekf_predict_us_n500)->Unit(benchmark::kMicrosecond);

// Association of one observation against 500 landmarks (nearest neighbour, Mahalanobis gate).
static void ekf_associate_n500_us(benchmark::State& state) {
  std::vector<s::Observation> obs;
  s::EkfSlam ekf = filterWith(500, &obs);
  for (auto _ : state) {
    double best = 1e300;
    for (size_t k = 0; k < ekf.numLandmarks(); ++k)
      best = std::min(best, ekf.mahalanobis2(k, obs[7]));
    benchmark::DoNotOptimize(best);
  }
}
BENCHMARK(ekf_associate_n500_us)->Unit(benchmark::kMicrosecond);

// One loop of master1 in computer_center_60x20 (the world's doors, door corners and
// extinguishers + wall point features, occlusion by the floor plan; as slam_loop.test)
// without ids (data association decides); the accuracy figures are added once.
static void _ekf_loop_run(benchmark::State& state) {
  const std::string dir = std::string(COOP_SOURCE_DIR) + "/config/worlds/";
  std::vector<s::MapLandmark> lms;
  Eigen::Vector3d start;
  std::string err;
  s::LoopSimConfig sc;
  sc.seed = 3;
  sc.sigma_v = 0.0015;
  const bool world = s::loadWorldLandmarks(dir + "computer_center_60x20.world.yaml", "master1",
                                           &lms, &start, &err);
  if (world) {
    sc.origin = Eigen::Vector2d(3, 3);
    sc.length = 54;
    sc.width = 14;
    sc.add_point_features = true;
    sc.has_start = true;
    sc.start = start;
  }
  s::LoopSimulation sim(sc, lms);
  if (world) sim.setFloorPlan(dir + "computer_center_60x20.yaml", &err);
  const auto steps = sim.run();
  for (auto _ : state) {
    s::EkfConfig cfg;
    cfg.sigma_v = sc.sigma_v;
    cfg.sigma_bearing = cfg.sigma_elevation = sc.sigma_bearing;
    cfg.sigma_range = sc.sigma_range;
    s::EkfSlam ekf(cfg);
    ekf.reset(sim.startPose());
    for (size_t k = 1; k < steps.size(); ++k) {
      ekf.predict(steps[k].ds, steps[k].dtheta, steps[k].dt);
      if (steps[k].has_frame) ekf.processObservations(steps[k].observations);
    }
    const s::MapErrors e = s::compareMaps(ekf.landmarks(), sim.landmarks(), false);
    coop_bench::addFigure("ekf_landmark_rmse_m", e.landmark_rmse);
    coop_bench::addFigure("ekf_final_pose_error_m",
                          (ekf.pose().head<2>() - steps.back().true_pose.head<2>()).norm());
    coop_bench::addFigure("ekf_loop_landmarks", static_cast<double>(ekf.numLandmarks()));
    coop_bench::addFigure("ekf_loop_sim_seconds", steps.back().t);
  }
}
BENCHMARK(_ekf_loop_run)->Iterations(1)->Unit(benchmark::kMillisecond);
