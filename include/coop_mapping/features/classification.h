// Stage 4 of the feature extraction algorithm (thesis 6.4.2, Fig. 6.15b): stereo
// correspondence of the hypotheses of both images along the epipolar lines (rectified pair:
// the same rows), the pixel-ratio test, the 3D size from the disparity, the classes from
// prior knowledge ("at least three quarters visible in both images"), the visibility vis_j
// of eq. 4.3, and the point features of 6.4.3 (the upper door corners, Sojka detector in the
// region of interest, stereo-matched, 3D with covariance).
#pragma once

#include <utility>
#include <vector>

#include "coop_mapping/features/segmentation.h"
#include "coop_mapping/features/types.h"

namespace coop_mapping {
namespace features {

/// One left/right correspondence candidate.
struct Correspondence {
  int left = -1, right = -1;
  double cost = 0;
};

/// @brief Correspondence step of Fig. 6.15b: each left hypothesis gets the right one of the
/// same class whose centroid lies on the same epipolar line (rows within
/// epipolar_tolerance), at a disparity within [f B / max_range, f B / min_range], with
/// similar height; pairs are taken greedily by cost, each hypothesis at most once.
std::vector<Correspondence> matchHypotheses(const std::vector<Hypothesis>& left,
                                            const std::vector<Hypothesis>& right,
                                            const StereoCamera& cam, const FeatureConfig& cfg);

/// @brief Steps 2-3 of Fig. 6.15b for one correspondence: pixel ratio, disparity from the
/// unclipped borders, physical size, visible fraction and the class test. Returns NONE and
/// fills *out when the pair is a feature of the class, else the reason.
Rejection classifyPair(const Hypothesis& l, const Hypothesis& r, const StereoCamera& cam,
                       const FeatureConfig& cfg, StereoFeature* out);

/// @brief vis_j of eq. 4.3: 1 up to the reference range, then reference / range, times the
/// visible fraction (nearer and more complete = higher).
double visibility(double range, double visible_fraction, double reference_range);

/// @brief Upper door corners (6.4.3): Sojka corners in the ROI around the frame-line
/// intersections of both images, matched on the same row, refined by intersecting the
/// subpixel border lines, triangulated with covariance. Corners without a stereo
/// correspondence are rejected. Corner::point is the leaf's corner (leafCorner() with the
/// class' recess_depth, the door's direction from both corners, else from its borders or
/// its top line), Corner::seen the corner as the images show it.
std::vector<Corner> doorCorners(const StereoFeature& f, const Preprocessed& left,
                                const Preprocessed& right, const StereoCamera& cam,
                                const FeatureConfig& cfg);

/// @brief The DOOR_CORNER landmark, the upper corner of the (recessed) door leaf, from the
/// corner seen at `left` / `right` (pixels, rectified pair). The leaf lies `recess` behind
/// the wall face; the frame is flush with it. A camera laterally beyond the leaf's vertical
/// edge (along the wall) does not see that edge: the edge of the opening on the wall face
/// hides it and is the border its image shows, while the top border is always the leaf's
/// top edge (the cameras are below it). Per camera (each decides for itself: the two are
/// 12 cm apart) the column is therefore either the leaf's edge or the opening's edge, the
/// same edge `recess` closer along the door normal; the two column rays give the edge, each
/// camera's row on the leaf's top line its height. `along` is the door's direction in the
/// left optical frame, from its left to its right corner as the image shows them (camera y
/// vertical: the level Bumblebee); right_corner: the corner on that side. With recess = 0 or
/// a camera in front of the opening it is the plain triangulation.
Eigen::Vector3d leafCorner(const cv::Point2d& left, const cv::Point2d& right, bool right_corner,
                           const Eigen::Vector3d& along, double recess, const StereoCamera& cam);

}  // namespace features
}  // namespace coop_mapping
