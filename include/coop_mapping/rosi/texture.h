// Texture of the range image from the RoSi camera (thesis 6.5.3): every visible point gets
// the colour of the pixel it projects to, using the calibrated intrinsics (camera_info) and
// extrinsics (URDF mount rosi -> rosi_camera_optical). Points hidden from the camera (the
// camera sits 15 cm above the scanner, so it sees behind some edges the scanner does not, and
// vice versa) get no colour: a z-buffer test ("false allocations" of 6.5.3).
//
// The z-buffer. The cloud is sparse in the image (lines 1.5 deg apart at the cone's rim, the
// camera ~0.06 deg per pixel), so a per-pixel buffer would let background points shine through
// the gaps between foreground lines. Each point is splatted into a coarse buffer (cells of
// zbuffer_cell pixels) with a footprint of its own angular spacing (the larger of the column
// step and rotation_per_row * |sin(alpha)|); a point is visible when its depth is within
// depth_tolerance + depth_tolerance_factor * depth of the nearest depth of its cell.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coop_mapping/rosi/range_image.h"

namespace coop_mapping {
namespace rosi {

/// Pinhole camera with plumb_bob distortion and its mount relative to the rosi frame.
struct CameraModel {
  int width = 0;
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::vector<double> D;  ///< plumb_bob k1, k2, p1, p2, k3 (any prefix; empty = none)
  Eigen::Isometry3d camera_from_rosi = Eigen::Isometry3d::Identity();  ///< p_cam = T * p_rosi

  /// @brief Projects a rosi-frame point; false when behind the camera or outside the image.
  bool project(const Eigen::Vector3d& p_rosi, double* u, double* v, double* depth) const;
  /// @brief Pixel -> unit ray in the camera optical frame (distortion ignored).
  Eigen::Vector3d pixelRay(double u, double v) const;
  /// @brief True when the model is usable (size > 0, fx, fy > 0, finite).
  bool valid(std::string* error) const;
};

struct TextureConfig {
  int zbuffer_cell = 8;                  ///< z-buffer cell size in pixels
  double depth_tolerance = 0.05;         ///< m
  double depth_tolerance_factor = 0.03;  ///< per metre of depth
  double splat_scale = 0.6;              ///< footprint radius = scale * angular spacing
};

struct TextureStats {
  size_t in_view = 0;   ///< valid points that project into the image
  size_t coloured = 0;  ///< of those, visible (passed the z-buffer)
  size_t occluded = 0;  ///< in view but hidden behind a nearer surface
};

/// @brief Colours the valid points of the range image from a bgr8 image (6.5.3, z-buffer).
/// Sets rgb, coloured, pixel_u/v. The image size must match the camera model.
bool applyTexture(const cv::Mat& bgr, const CameraModel& camera, const TextureConfig& config,
                  RangeImage* image, TextureStats* stats, std::string* error);

}  // namespace rosi
}  // namespace coop_mapping
