// Table 7.2 analogue (thesis 7.2.2: "the stability of the feature extraction algorithm based on
// region growing in different experiments"): the project's stereo feature extractor
// (coop_features) on pairs rendered by the simulated Bumblebee (coop_sim's StereoRig) at the
// capture positions of three experiments in one world:
//   A  the robot moves along the corridor (the single master's exploration path of coop_sim)
//      and stops every 5 m to capture one front view;
//   B  the robot is directed to good view points: 4 m in front of every feature, facing it;
//   C  the robot follows the exploration strategy (coop_sim, single master): at every stop a
//      360-degree sweep of 4 captures (master_explorer's stereo_captures).
// Every feature of the world that at least one capture position sees within 8 m by 2D line
// of sight is scored once: "correct" if some capture detected and classified it (bounding box
// IoU >= 0.3 with the renderer's truth, right class); else "occlusion" if it appeared in some
// image (in front, pixels > 0) but never unoccluded enough to be extracted; else
// "out of view" if no capture had it in its field of view. Also counted: false detections.
#pragma once

#include <string>
#include <vector>

namespace coop_mapping {
namespace strategy_sim {

struct StabilityConfig {
  std::string world = "computer_center_60x20";
  std::string segmentation = "region_growing";  ///< region_growing | mean_shift
  double stop_spacing_m = 5.0;                  ///< experiment A
  double view_distance_m = 4.0;                 ///< experiment B
  int sweep_captures = 4;                       ///< experiment C
  double range_m = 8.0;                         ///< features that count (2D line of sight)
  uint32_t seed = 1;
};

struct StabilityRow {
  std::string experiment;  ///< "A" | "B" | "C"
  std::string description;
  int positions = 0;  ///< capture positions (stops)
  int captures = 0;   ///< stereo pairs rendered and processed
  int features = 0;   ///< features to find
  int correct = 0, occlusion = 0, out_of_view = 0;
  int false_detections = 0;
  double ms_per_pair = 0.0;  ///< extractor time (wall clock)
};

/// @brief Runs A, B, C; false with *error (bad world, unknown segmentation).
bool runStability(const StabilityConfig& config, std::vector<StabilityRow>* rows,
                  std::string* error);

}  // namespace strategy_sim
}  // namespace coop_mapping
