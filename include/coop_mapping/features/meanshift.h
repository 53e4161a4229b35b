// Mean-shift segmentation (thesis 6.3, Comaniciu & Meer): the alternative segmentation of
// the 7.2 comparison. The image is filtered in the joint spatial + L*u*v* feature space
// (OpenCV's pyramid mean-shift filtering is the mode-seeking building block of Alg. 6.2);
// the flat clusters of the filtered image whose colour matches a class reference become the
// regions handed to stages 3 and 4, exactly as the region-growing regions are.
#pragma once

#include <vector>

#include "coop_mapping/features/segmentation.h"
#include "coop_mapping/features/types.h"

namespace coop_mapping {
namespace features {

/// @brief Mean-shift filtered BGR image (spatial radius sp, colour radius sr in L*u*v*).
cv::Mat meanShiftFilter(const cv::Mat& bgr, double spatial_radius, double colour_radius);

/// @brief Stage 2 by mean shift: clusters of the filtered image matched to the classes,
/// split into connected regions, small ones rejected. `filtered` receives the filtered
/// pre-processing images when given.
std::vector<Region> segmentRegionsMeanShift(const Preprocessed& pre, const FeatureConfig& cfg,
                                            Preprocessed* filtered = nullptr);

}  // namespace features
}  // namespace coop_mapping
