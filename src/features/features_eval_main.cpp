// features_eval: generates the evaluation set (thesis 7.2) with the simulated stereo pair
// over the built-in worlds and prints per-class precision/recall and 3D errors.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <opencv2/core/utility.hpp>

#include "coop_mapping/features/evaluation.h"

using namespace coop_mapping::features;

int main(int argc, char** argv) {
  CLI::App app{"stereo feature extraction evaluation (thesis 7.2)"};
  EvaluationConfig cfg;
  std::string segmentation = "region_growing";
  bool verbose = false;
  std::string frame_lines = "coverage";
  app.add_option("--pairs", cfg.pairs, "stereo pairs (>= 200 for the issue's figures)");
  app.add_option("--seed", cfg.seed, "seed of poses, lighting, occluders and noise");
  app.add_option("--worlds", cfg.worlds, "world names or files (default: all built-in)");
  app.add_option("--segmentation", segmentation, "region_growing | mean_shift");
  app.add_option("--night-fraction", cfg.night_fraction);
  app.add_option("--output-dir", cfg.output_dir,
                 "also write the pairs (PNG) and their truth (YAML)");
  app.add_option("--frame-lines", frame_lines, "coverage | hough (stage-3 border lines)");
  app.add_flag("--verbose", verbose, "list every missed feature with the reason");
  CLI11_PARSE(app, argc, argv);
  const auto seg = parseSegmentation(segmentation);
  if (!seg) {
    std::cerr << "features_eval: --segmentation must be region_growing or mean_shift\n";
    return 2;
  }
  const auto lines = parseFrameLines(frame_lines);
  if (!lines) {
    std::cerr << "features_eval: --frame-lines must be coverage or hough\n";
    return 2;
  }
  cv::setNumThreads(1);
  FeatureConfig fc = FeatureConfig::defaults();
  fc.segmentation = *seg;
  fc.frame_lines = *lines;
  EvaluationResult r;
  std::string err;
  if (!evaluate(StereoFeatureExtractor(fc), cfg, &r, &err)) {
    std::cerr << "features_eval: " << err << "\n";
    return 1;
  }
  std::printf("pairs: %d  (%s, %s frame lines, %.1f ms per pair)\n", r.pairs, segmentation.c_str(),
              frame_lines.c_str(), r.ms_per_pair);
  std::printf("%-13s %5s %5s %5s %9s %7s %16s\n", "class", "TP", "FP", "FN", "precision", "recall",
              "median 3D err m");
  for (const auto& kv : r.classes)
    std::printf("%-13s %5d %5d %5d %9.3f %7.3f %16.3f\n", kv.first.c_str(),
                kv.second.true_positives, kv.second.false_positives, kv.second.false_negatives,
                kv.second.precision(), kv.second.recall(), median(kv.second.centre_errors));
  std::printf("%-13s %5d %5d %5d %9.3f %7.3f %16.3f\n", "all", r.all.true_positives,
              r.all.false_positives, r.all.false_negatives, r.all.precision(), r.all.recall(),
              median(r.all.centre_errors));
  std::printf("door corners: %zu, median 3D error %.3f m; at 4.5-5.5 m: %zu, median %.3f m\n",
              r.corner_errors.size(), median(r.corner_errors), r.corner_errors_5m.size(),
              median(r.corner_errors_5m));
  std::printf(
      "door corners as seen (apparent corner where the opening hides the leaf's edge): "
      "median %.3f m; at 4.5-5.5 m: median %.3f m\n",
      median(r.visible_corner_errors), median(r.visible_corner_errors_5m));
  if (verbose) {
    std::printf("missed: pair world class range_m view_deg visible night reason [w h]\n");
    for (const Miss& m : r.misses)
      std::printf("  %4d %-16s %-12s %5.2f %5.1f %4.2f %d %s %.2f %.2f\n", m.pair, m.world.c_str(),
                  m.cls.c_str(), m.range, m.view_angle * 180 / M_PI, m.visible, m.night ? 1 : 0,
                  m.reason.c_str(), m.width, m.height);
  }
  return 0;
}
