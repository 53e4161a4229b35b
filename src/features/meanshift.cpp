#include "coop_mapping/features/meanshift.h"

#include <opencv2/imgproc.hpp>

namespace coop_mapping {
namespace features {

cv::Mat meanShiftFilter(const cv::Mat& bgr, double spatial_radius, double colour_radius) {
  // Feature space of 6.3.2: pixel position + L*u*v* colour (Euclidean distances there
  // follow perceived colour differences).
  cv::Mat luv, shifted, out;
  cv::cvtColor(bgr, luv, cv::COLOR_BGR2Luv);
  cv::pyrMeanShiftFiltering(
      luv, shifted, spatial_radius, colour_radius, 1,
      cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 5, 1));
  cv::cvtColor(shifted, out, cv::COLOR_Luv2BGR);
  return out;
}

std::vector<Region> segmentRegionsMeanShift(const Preprocessed& pre, const FeatureConfig& cfg,
                                            Preprocessed* filtered_out) {
  const cv::Mat filtered =
      meanShiftFilter(pre.bgr, cfg.meanshift_spatial_radius, cfg.meanshift_colour_radius);
  Preprocessed f = preprocess(filtered);
  // The clusters are flat: colour classes on the filtered image, then connected regions
  // (growing with a small epsilon on a piecewise-constant image = connected components of
  // each cluster).
  const cv::Mat o1 = colourSegmentation(f.hsv, cfg.classes);
  cv::Mat labels;
  std::vector<Region> regions = growRegions(o1, f.hsv, cfg.grow_epsilon, &labels);
  if (filtered_out) *filtered_out = f;
  return postProcessRegions(regions, cfg);
}

}  // namespace features
}  // namespace coop_mapping
