// Evaluation set of the stereo feature extractor (thesis 7.2, Table 7.2): stereo pairs
// rendered by the simulated Bumblebee (coop_sim's ROS-free StereoRig) over the built-in
// worlds, by day and by night, with occluders, features partly or wholly out of view and
// the worlds' distractors (red bins, blue panels), scored against the renderer's ground
// truth: per-class precision and recall, 3D centre and door-corner errors. Deterministic for
// a seed; nothing is stored unless an output directory is given.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coop_mapping/features/extractor.h"

namespace coop_mapping {
namespace sim {
struct Landmark;
}  // namespace sim
}  // namespace coop_mapping

namespace coop_mapping {
namespace features {

struct EvaluationConfig {
  int pairs = 200;
  uint32_t seed = 1;
  std::vector<std::string> worlds;  ///< empty: all built-in worlds
  double night_fraction = 0.3;
  double occluder_fraction = 0.2;
  double out_of_view_fraction = 0.1;
  // Ground-truth features that count for recall (issue targets): 2-8 m, >= 3/4 visible.
  double min_range = 2.0, max_range = 8.0, min_visible = 0.75;
  std::string output_dir;  ///< when set: left/right PNG and a truth YAML per pair
};

struct ClassScore {
  int true_positives = 0, false_positives = 0, false_negatives = 0;
  std::vector<double> centre_errors;  ///< m, true positives
  double precision() const {
    return true_positives + false_positives > 0
               ? double(true_positives) / (true_positives + false_positives)
               : 1.0;
  }
  double recall() const {
    return true_positives + false_negatives > 0
               ? double(true_positives) / (true_positives + false_negatives)
               : 1.0;
  }
};

/// An eligible ground-truth feature the extractor missed, with what became of it.
struct Miss {
  int pair = -1;
  std::string world, cls;
  double range = 0;       ///< m, face centre
  double view_angle = 0;  ///< rad between the face normal and the line of sight
  double visible = 0;     ///< min visible fraction of both images
  bool night = false;
  std::string reason;            ///< rejection reason, "no_correspondence", or "no_region"
  double width = 0, height = 0;  ///< measured size when rejected for it
};

struct EvaluationResult {
  int pairs = 0;
  std::map<std::string, ClassScore> classes;  ///< "door", "extinguisher"
  ClassScore all;
  /// Door corners (Corner::point, the DOOR_CORNER landmark) against the leaf's upper
  /// corners (sim::Landmark::corners()), m; all and 4.5-5.5 m away.
  std::vector<double> corner_errors;
  std::vector<double> corner_errors_5m;
  /// The corner the images show (Corner::seen, before the recess model) against
  /// apparentDoorCorner: where the opening's edge on the wall face hides the recessed leaf's
  /// edge, that edge at the leaf's top, up to the recess (4 cm) in front of the leaf's corner.
  std::vector<double> visible_corner_errors, visible_corner_errors_5m;
  double ms_per_pair = 0;    ///< extractor time (wall clock)
  std::vector<Miss> misses;  ///< false negatives, for diagnosis
};

/// @brief Generates the set and scores `extractor` on it; false + error when no world loads.
bool evaluate(const StereoFeatureExtractor& extractor, const EvaluationConfig& cfg,
              EvaluationResult* out, std::string* error);

/// @brief The upper door corner k (2 top-right, 3 top-left as in sim::Landmark::corners) as
/// a camera at `eye` sees it (world frame): the leaf's corner, or, where the edge of the
/// opening on the wall face hides the leaf's edge (the eye beyond that edge along the wall),
/// the apparent corner of that opening edge and the leaf's top edge: the point of the
/// opening edge whose image lies on the image of the leaf's top edge.
Eigen::Vector3d apparentDoorCorner(const sim::Landmark& door, int k, const Eigen::Vector3d& eye);

/// @brief Median of a list (NaN when empty).
double median(std::vector<double> v);

/// @brief Left optical frame of the Bumblebee at (x, y) on the floor looking along yaw
/// (z forward, x right, y down; 1.1 m high as in odete2_master.urdf).
Eigen::Isometry3d bumblebeeOpticalAt(double x, double y, double yaw);

/// @brief Intersection over union of two image rectangles (0 when both are empty).
double rectIou(const cv::Rect& a, const cv::Rect& b);

}  // namespace features
}  // namespace coop_mapping
