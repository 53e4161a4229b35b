// Stereo feature extraction speed and quality (thesis 7.2, Table 7.1 / 7.2).
//   stereo_features_ms_per_pair    region growing pipeline, 640x480 pair, one core (CPU time)
//   meanshift_features_ms_per_pair the mean-shift variant on the same pair
//   hough_features_ms_per_pair     region growing with the Hough border lines (7.2 comparison)
//   stereo_detection_precision / _recall  on the evaluation set (200 simulated pairs)
//   stereo_door_corner_error_5m_m          median 3D error of the upper door corners 4.5-5.5 m
//                                          away against the leaf's corner; _seen_ against the
//                                          corner the images show (evaluation.h)
// Times are process CPU time per pair (OpenCV limited to one thread), so a loaded machine
// does not inflate them.
#include <benchmark/benchmark.h>

#include <ctime>
#include <opencv2/core/utility.hpp>

#include "bench_main.h"
#include "coop_mapping/features/evaluation.h"
#include "coop_mapping/sim/renderer.h"
#include "coop_mapping/sim/world.h"

namespace f = coop_mapping::features;
namespace sim = coop_mapping::sim;

namespace {

double cpuMs() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

/// The corridor seen by master1 at its start pose: five doors, an extinguisher in view.
struct Pair {
  cv::Mat left, right;
  f::StereoCamera cam;
  Pair() {
    std::string err;
    auto w = sim::World::load("corridor_30x10", &err);
    const sim::CameraIntrinsics K = sim::CameraIntrinsics::centred(640, 480, 500.0);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    T.translation() = Eigen::Vector3d(3.2, 5.06, 1.1);
    sim::StereoRig rig(*w, K, 0.12);
    sim::RenderOptions opt;
    sim::RenderOutput L, R;
    rig.renderPair(T, opt, nullptr, &L, &R);
    left = L.image;
    right = R.image;
  }
};

const Pair& pair() {
  static const Pair p;
  return p;
}

void run(benchmark::State& state, f::Segmentation segmentation, const char* key,
         f::FrameLines frame_lines = f::FrameLines::kCoverage) {
  cv::setNumThreads(1);
  f::FeatureConfig cfg = f::FeatureConfig::defaults();
  cfg.segmentation = segmentation;
  cfg.frame_lines = frame_lines;
  const f::StereoFeatureExtractor ex(cfg);
  const Pair& p = pair();
  double ms = 0;
  size_t found = 0;
  for (auto _ : state) {
    const double t0 = cpuMs();
    const f::ExtractionResult r = ex.process(p.left, p.right, p.cam);
    ms += cpuMs() - t0;
    found = r.features.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters[key] = ms / static_cast<double>(state.iterations());
  state.counters["_features_found"] = static_cast<double>(found);
}

void features_region_growing_pair(benchmark::State& state) {
  run(state, f::Segmentation::kRegionGrowing, "stereo_features_ms_per_pair");
}
void features_mean_shift_pair(benchmark::State& state) {
  run(state, f::Segmentation::kMeanShift, "meanshift_features_ms_per_pair");
}
void features_hough_pair(benchmark::State& state) {
  run(state, f::Segmentation::kRegionGrowing, "hough_features_ms_per_pair", f::FrameLines::kHough);
}

void features_evaluation_set(benchmark::State& state) {
  cv::setNumThreads(1);
  for (auto _ : state) {
    f::EvaluationConfig cfg;
    cfg.pairs = 200;
    f::EvaluationResult r;
    std::string err;
    if (!f::evaluate(f::StereoFeatureExtractor(), cfg, &r, &err)) {
      state.SkipWithError(err.c_str());
      return;
    }
    coop_bench::addFigure("stereo_detection_precision", r.all.precision());
    coop_bench::addFigure("stereo_detection_recall", r.all.recall());
    coop_bench::addFigure("stereo_door_corner_error_5m_m", f::median(r.corner_errors_5m));
    // Against the corner the images show (the recessed leaf's edge hidden by the opening's
    // edge on the wall face: up to the 4 cm recess in front of the leaf's corner).
    coop_bench::addFigure("stereo_door_corner_seen_error_5m_m",
                          f::median(r.visible_corner_errors_5m));
    coop_bench::addFigure("stereo_door_corners_5m", static_cast<double>(r.corner_errors_5m.size()));
  }
}

}  // namespace

BENCHMARK(features_region_growing_pair)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(features_hough_pair)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(features_mean_shift_pair)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(features_evaluation_set)->Unit(benchmark::kMillisecond)->Iterations(1);
