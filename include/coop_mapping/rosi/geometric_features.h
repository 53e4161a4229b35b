// Geometric features from a coloured range image (thesis 6.5.2, Alg. 6.3 and 6.4).
//
// Alg. 6.3: region growing on the RoSi camera image for the feature colours (Alg. 6.1 of 6.2.2,
// iterative), quick 2D filter (small regions and regions wider than tall are deleted), "Fuse":
// the range points that project into a region (and passed the z-buffer of the texture step)
// are labelled with it, then the classifier runs on each region.
//
// Alg. 6.4 (classifier), with its parts made concrete:
//  - Ratio(R_i) = (w_2D / h_2D) / (w_f / h_f): the region's image aspect relative to the
//    feature model's. Below tau_f the surface is seen from the side: the view angle theta is
//    the angle, in the horizontal plane, between the fitted surface normal (PCA plane over the
//    region's points, outliers removed) and the direction from the surface to the scanner; the
//    points are rotated virtually by theta about the vertical axis through their centroid so
//    the surface faces the scanner.
//  - w_3D = extent across the line of sight (horizontal), h_3D = vertical extent (rosi z is
//    up), D = horizontal distance of the region's centre. "w_3D != w_f" is read as
//    |w_3D - w_f| > width_tolerance (likewise for h), and D must lie in [min_distance,
//    max_distance] (2-8 m, 6.5.2).
//  - The feature's position is the centre of its 3D extents (for a door: the middle of the
//    leaf), rotated back into the rosi frame.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coop_mapping/rosi/range_image.h"

namespace coop_mapping {
namespace rosi {

/// Prior knowledge of one feature class: colour (HSV) and dimensions (Alg. 6.4 lines 1-2).
struct FeatureClassSpec {
  std::string name = "door";
  uint8_t landmark_class = 1;      ///< LandmarkObservation.CLASS_*
  double hue = 220.0;              ///< reference hue (degrees, 0-360)
  double hue_tolerance = 25.0;     ///< degrees
  double min_saturation = 0.35;    ///< 0-1
  double min_value = 0.15;         ///< 0-1
  double width = 1.0;              ///< w_f (m)
  double height = 2.0;             ///< h_f (m)
  double width_tolerance = 0.25;   ///< m
  double height_tolerance = 0.35;  ///< m
  double ratio_threshold = 0.85;   ///< tau_f
};

/// Parameters of region growing and classification.
struct FeatureConfig {
  int min_region_pixels = 150;  ///< smaller regions are insignificant (6.2.2 step 3)
  double grow_hue_step = 10.0;  ///< epsilon of Alg. 6.1: max hue step between neighbours (deg)
  double grow_sat_step = 0.20;  ///< max saturation step (0-1)
  double grow_val_step = 0.20;  ///< max value step (0-1)
  double grow_tolerance_scale = 1.5;  ///< grown pixels may deviate this much more than seeds
  bool reject_border_regions = true;  ///< a feature must appear whole in the image
  double min_distance = 2.0;          ///< m (6.5.2)
  double max_distance = 8.0;          ///< m
  int min_points = 15;                ///< range points needed in a region
  double plane_inlier = 0.06;         ///< m, distance to the fitted plane
};

/// One region of the camera image (Alg. 6.1 output, after the quick filter of Alg. 6.3).
struct ImageRegion {
  int id = 0;
  int class_index = 0;
  cv::Rect bbox;
  int pixels = 0;
};

/// A classified feature (Alg. 6.4 accepted) in the rosi frame.
struct GeometricFeature {
  int region_id = 0;
  int class_index = 0;
  std::string name;
  uint8_t landmark_class = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< facing the scanner
  std::array<Eigen::Vector3d, 4> corners;  ///< top-left, top-right, bottom-right, bottom-left
  double width = 0.0, height = 0.0, distance = 0.0;
  double view_angle = 0.0;  ///< theta of Alg. 6.4 (rad), 0 when seen from the front
  bool side_view = false;
  cv::Rect bbox;
  int points = 0;
};

/// Why a region was accepted or rejected (for logs and tests).
struct RegionDecision {
  int region_id = 0;
  int class_index = 0;
  bool accepted = false;
  std::string reason;
  double width = 0.0, height = 0.0, distance = 0.0, view_angle = 0.0;
};

/// @brief Region growing on the colour image for the feature colours (Alg. 6.1, iterative);
/// labels (CV_32S, -1 = none) gets the region id of every grown pixel.
std::vector<ImageRegion> growRegions(const cv::Mat& bgr,
                                     const std::vector<FeatureClassSpec>& classes,
                                     const FeatureConfig& config, cv::Mat* labels);

/// @brief Extracts the geometric features of a textured range image (Alg. 6.3 with the
/// classifier of Alg. 6.4). The range image must have pixel_u/v and coloured set
/// (applyTexture with the same image); labels of the fused regions are written into it.
std::vector<GeometricFeature> extractGeometricFeatures(const cv::Mat& bgr,
                                                       const std::vector<FeatureClassSpec>& classes,
                                                       const FeatureConfig& config,
                                                       RangeImage* image,
                                                       std::vector<RegionDecision>* decisions);

/// @brief The classifier of Alg. 6.4 on the 3D points of one region; fills *feature when the
/// region matches its class, sets decision->reason either way.
bool classifyRegion(const std::vector<Eigen::Vector3d>& points, const ImageRegion& region,
                    const FeatureClassSpec& spec, const FeatureConfig& config,
                    GeometricFeature* feature, RegionDecision* decision);

/// @brief The default classes of the thesis: blue door 1 x 2 m, red extinguisher 0.15 x 0.40 m.
std::vector<FeatureClassSpec> defaultFeatureClasses();

}  // namespace rosi
}  // namespace coop_mapping
