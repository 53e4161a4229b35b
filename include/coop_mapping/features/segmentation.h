// Stages 1 and 2 of the feature extraction algorithm (thesis 6.4.2, Fig. 6.15a):
// pre-processing (HSV, grey, Canny edges, gradient), colour segmentation O1(x, y) against
// the reference HSV of every class, region growing (6.2, Alg. 6.1, iterative), reflection
// elimination with the gradient image, and post-processing (6.2.2 step 3).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "coop_mapping/features/types.h"

namespace coop_mapping {
namespace features {

/// Stage-1 images of one camera.
struct Preprocessed {
  cv::Mat bgr;         ///< input (CV_8UC3)
  cv::Mat hsv;         ///< CV_8UC3, OpenCV scale (h in [0,180))
  cv::Mat gray;        ///< CV_8U
  cv::Mat channel[3];  ///< B, G, R planes (edges of a colour region are sharpest in one)
  cv::Mat smooth;      ///< scratch: the 3x3-smoothed copy the HSV image is computed from
  /// O1 when preprocessSparse computed it with the HSV image (segmentRegions then uses it);
  /// empty after preprocess().
  cv::Mat o1;
  /// preprocessSparse's record of the 16 x 16 tiles it wrote into hsv / o1 (the rest is 0),
  /// so that the next frame clears only those instead of both whole images; empty (or of
  /// another size) when unknown. preprocess() resets it; whoever writes hsv / o1 otherwise
  /// must clear it.
  std::vector<uint8_t> sparse_tiles;
  cv::Size sparse_size;
  /// @brief The plane (0-2) or grey (3) image.
  const cv::Mat& plane(int k) const { return k < 3 ? channel[k] : gray; }
};

/// @brief Stage 1: HSV and grey images of a BGR image (Fig. 6.16c/6.17c).
Preprocessed preprocess(const cv::Mat& bgr);
/// @brief The same into *out, reusing its buffers (no allocation when the size is unchanged:
/// on this platform every fresh 1 MB image costs ~1 ms of page faults).
void preprocess(const cv::Mat& bgr, Preprocessed* out);

/// @brief Stage 1 and O1 restricted to where a class colour can be (the extractor's fast
/// path): grey and planes in full; the smoothed copy, HSV and O1 only in the 16 x 16 tiles
/// (and their neighbours) where a pixel of a 2 x 4 (x, y) sampling of the raw image is
/// within widened tolerances of a class; HSV and O1 are 0 elsewhere. Within those tiles the
/// images equal preprocess()'s and colourSegmentation()'s (a class patch the sampling
/// misses, narrower than 2 px or lower than 4, is lost: too small to be a feature).
void preprocessSparse(const cv::Mat& bgr, const std::vector<ClassPrior>& classes,
                      Preprocessed* out);

/// @brief Canny edge image (Fig. 6.16b) of `roi` of the grey image (CV_8U, 255 = edge).
cv::Mat cannyEdges(const cv::Mat& gray, const cv::Rect& roi, double low, double high);

/// @brief Gradient image (6.4.2 stage 1) of `roi`: Sobel magnitude in grey levels per pixel
/// (CV_32F); for a colour image the largest of its planes' magnitudes.
cv::Mat gradientMagnitude(const cv::Mat& img, const cv::Rect& roi);

/// @brief Circular hue distance on OpenCV's [0, 180) scale.
double hueDistance(double h1, double h2);

/// @brief True when the HSV pixel matches the reference within its tolerances (O1 test).
bool matchesColour(const cv::Vec3b& hsv, const HsvReference& ref);

/// @brief Colour segmentation O1 (6.4.2): CV_8U label image, value k+1 where the pixel
/// matches classes[k] (first match wins), 0 elsewhere.
cv::Mat colourSegmentation(const cv::Mat& hsv, const std::vector<ClassPrior>& classes);
/// @brief The same into *o1 (buffer reused): one pass with per-class H, S, V lookup tables.
void colourSegmentation(const cv::Mat& hsv, const std::vector<ClassPrior>& classes, cv::Mat* o1);

/// @brief Region growing (6.2.2, Alg. 6.1) on O1: seeds in raster order, 8-connected
/// growth to pixels of the same class whose HSV distance to the current pixel is below
/// epsilon. Computed by a raster-scan union-find labelling (never recursive); the regions
/// equal growRegionsFlood's (the criterion is symmetric), pixels listed in raster order.
/// `labels` (CV_32S, -1 = none) receives the region index of every pixel (its buffer is
/// reused when it has the size).
std::vector<Region> growRegions(const cv::Mat& o1, const cv::Mat& hsv, double epsilon,
                                cv::Mat* labels);

/// @brief Alg. 6.1 literally: the seed's region grown pixel by pixel with an explicit
/// stack (the reference growRegions is tested against).
std::vector<Region> growRegionsFlood(const cv::Mat& o1, const cv::Mat& hsv, double epsilon,
                                     cv::Mat* labels);

/// @brief Reflection elimination (6.4.2): a specular reflection splits a surface or
/// punches holes into it with soft borders. Pixels next to a region with low gradient
/// magnitude and reflection-like colour (class hue at lower saturation, or near white) are
/// added to it; same-class regions joined that way are merged. Returns the new regions and
/// updates `labels`.
std::vector<Region> eliminateReflections(const std::vector<Region>& regions,
                                         const Preprocessed& pre,
                                         const std::vector<ClassPrior>& classes,
                                         const FeatureConfig& cfg, cv::Mat* labels);

/// @brief Post-processing (6.2.2 step 3): regions smaller than min_region_pixels are merged
/// into a same-class region within merge_gap pixels, or rejected.
std::vector<Region> postProcessRegions(const std::vector<Region>& regions,
                                       const FeatureConfig& cfg);

/// @brief Stage 2 in full: O1, region growing, reflection elimination, post-processing.
std::vector<Region> segmentRegions(const Preprocessed& pre, const FeatureConfig& cfg);

/// @brief Recomputes bbox, centroid and pixel count of a region from its points.
void updateRegionStats(Region* r);

}  // namespace features
}  // namespace coop_mapping
