// The feature extraction algorithm of thesis 6.4.2 (Fig. 6.15a) on one rectified stereo
// pair: stage 1 pre-processing, stage 2 segmentation (region growing, 6.2, or mean shift,
// 6.3, as configured), stage 3 feature detection, stage 4 stereo classification, and the
// point features (door corners, 6.4.3).
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "coop_mapping/features/types.h"

namespace coop_mapping {
namespace features {

/// @brief Checks a stereo pair before processing: non-empty, 8-bit 3-channel, equal sizes,
/// matching the camera; returns false with a one-line reason.
bool validatePair(const cv::Mat& left, const cv::Mat& right, const StereoCamera& cam,
                  std::string* error);

class StereoFeatureExtractor {
 public:
  explicit StereoFeatureExtractor(FeatureConfig cfg = FeatureConfig::defaults());
  const FeatureConfig& config() const { return cfg_; }

  /// @brief Runs stages 1-4 (and the corner detector) on a BGR pair; an invalid pair gives
  /// an empty result and *error (when given) says why.
  ExtractionResult process(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                           const StereoCamera& cam, std::string* error = nullptr) const;

 private:
  FeatureConfig cfg_;
};

/// @brief Draws the result as Fig. 6.19: red frame lines for doors, yellow for
/// extinguishers, a yellow centre point on classified features, blue squares on corners.
void drawResult(cv::Mat* bgr, const ExtractionResult& result);

}  // namespace features
}  // namespace coop_mapping
