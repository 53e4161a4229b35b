// coop_feature_stability: Table 7.2 analogue (feature_stability.h); CSV on stdout.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <opencv2/core/utility.hpp>

#include "coop_mapping/strategy_sim/feature_stability.h"

namespace ss = coop_mapping::strategy_sim;

int main(int argc, char** argv) {
  ss::StabilityConfig c;
  CLI::App app{"coop_feature_stability: Table 7.2 analogue (thesis 7.2.2)"};
  app.add_option("--world", c.world, "built-in world name or world YAML");
  app.add_option("--segmentation", c.segmentation, "region_growing | mean_shift");
  app.add_option("--seed", c.seed, "seed of the exploration and the sensor noise");
  CLI11_PARSE(app, argc, argv);
  cv::setNumThreads(1);
  std::vector<ss::StabilityRow> rows;
  std::string err;
  if (!ss::runStability(c, &rows, &err)) {
    std::cerr << "coop_feature_stability: " << err << std::endl;
    return 1;
  }
  std::printf(
      "experiment,description,positions,captures,features,correct,occlusion,out_of_view,false_"
      "detections,ms_per_pair\n");
  for (const auto& r : rows)
    std::printf("%s,\"%s\",%d,%d,%d,%d,%d,%d,%d,%.1f\n", r.experiment.c_str(),
                r.description.c_str(), r.positions, r.captures, r.features, r.correct, r.occlusion,
                r.out_of_view, r.false_detections, r.ms_per_pair);
  return 0;
}
