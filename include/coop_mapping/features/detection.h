// Stage 3 of the feature extraction algorithm (thesis 6.4.2, "feature detection"): per
// region the fill ratio and width-to-height ratio, the frame lines (door: left, right and
// top edge, found in the Canny edge image and placed to subpixel precision on the grey
// image), a knob (a small hole inside a door region) and the upright-cylinder fit
// (extinguisher).
#pragma once

#include <vector>

#include "coop_mapping/features/segmentation.h"
#include "coop_mapping/features/types.h"

namespace coop_mapping {
namespace features {

/// @brief Subpixel position of a straight step edge near `coarse` along a row (vertical
/// edge, horizontal = false) or a column (horizontal edge). Area method: with the levels
/// `inside` and `outside` of both sides, the edge sits where the integrated coverage says
/// (exact for box-filtered renders). `inside_dir` is +1 when the inside lies at larger
/// coordinates. Returns NaN when the profile is not a step.
double subpixelEdge(const cv::Mat& gray, int line, double coarse, int inside_dir,
                    bool horizontal_edge);

/// @brief Fits x = a + b*y (vertical) or y = a + b*x (horizontal) to subpixel edge points of
/// one region border between `from` and `to` along the border, searched around the coarse
/// line coarse_a + coarse_b * t; returns false when too few.
bool fitBorderLine(const cv::Mat& gray, bool vertical, double coarse_a, double coarse_b,
                   int inside_dir, int from, int to, double* a, double* b);

/// @brief Stage 3 for every region: one hypothesis per region (frame lines, knob, cylinder
/// score and border clipping filled in).
std::vector<Hypothesis> detectFeatures(const Preprocessed& pre, const std::vector<Region>& regions,
                                       const FeatureConfig& cfg);

}  // namespace features
}  // namespace coop_mapping
