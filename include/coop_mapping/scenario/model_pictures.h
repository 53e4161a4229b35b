// The model pictures of a scenario run (model_top.png, model_perspective.png; issue 19): the
// fused cloud with the ceiling cut, coloured by height (or by its texture), the camera fitted
// to the model's bounding box so that the whole model fills the picture whatever its size
// (a 10 m room or a 150 m building). ROS-free (OpenCV + Eigen).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

#include "coop_mapping/scenario/report.h"

namespace coop_mapping {
namespace scenario {

struct ModelPictureOptions {
  /// Points above this z are dropped (the ceiling cut of Figs. 7.10 / 7.11).
  double cut_z = 2.5;
  /// Pixels of the picture's long side (the short side follows the model's aspect).
  int long_side_px = 1600;
  /// Colour by height (floor blue .. cut red, OpenCV's turbo map); false: the points' colour.
  bool colour_by_height = true;
  /// Drawn size of one point (m); each point is a square of at least one pixel.
  double point_size_m = 0.04;
  /// Free border around the model, as a fraction of the picture's side.
  double margin = 0.04;
  /// Fraction of points ignored at each end of every axis when fitting the camera (stray
  /// points seen through a door or window do not shrink the building to a corner).
  double outlier_fraction = 0.002;
  /// Perspective camera: field of view of the long side, azimuth of the viewing direction
  /// (from +x, counter-clockwise: 60 deg looks north-north-east, the camera standing
  /// south-south-west of the model) and its elevation (down from the horizontal).
  double fov_deg = 50.0;
  double azimuth_deg = 60.0;
  double elevation_deg = 40.0;
};

/// Axis-aligned box of the points below the cut (robust: outlier_fraction trimmed per axis).
struct ModelBounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  size_t points = 0;  ///< finite points below the cut
  bool valid() const { return points > 0; }
};

/// @brief Bounding box of the finite points with z <= options.cut_z, each axis trimmed by
/// options.outlier_fraction of the points at either end.
ModelBounds modelBounds(const std::vector<ColoredPoint>& points,
                        const ModelPictureOptions& options);

/// @brief Top view (x right, y up) scaled so the model's box fills the long side; z-buffered
/// (the highest point below the cut wins). No points: a small grey picture.
cv::Mat renderModelTop(const std::vector<ColoredPoint>& points, const ModelPictureOptions& options);

/// @brief Perspective view from above at options.azimuth/elevation, the camera distance the
/// least at which every corner of the model's box is inside the picture (with the margin);
/// z-buffered, points drawn with their perspective size. No points: a small grey picture.
cv::Mat renderModelPerspective(const std::vector<ColoredPoint>& points,
                               const ModelPictureOptions& options);

/// @brief Bounding box (pixels) of the picture's pixels that differ from its background
/// (the colour of pixel (0, 0)); empty when there are none.
cv::Rect contentBox(const cv::Mat& picture);

}  // namespace scenario
}  // namespace coop_mapping
