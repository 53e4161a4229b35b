// ROS-free camera renderer for the simulated Bumblebee stereo pair (Table B.1) and the RoSi
// camera (Fig. 6.24c), with per-image ground truth for evaluating feature extraction.
//
// A 2.5D renderer (no OpenGL): the building is an extruded floor plan seen by a LEVEL
// pinhole camera (the Odete2 cameras do not tilt), so each image column is a vertical plane
// through the camera centre. Walls come from one 2D ray cast per column (World::castRay);
// floor and ceiling depth depends only on the row. Landmarks, other robots and furniture are
// vertical boxes/cylinders, intersected per column in 2D and drawn far-to-near with a depth
// test against the column's wall distance; doors are a frame rectangle on the wall and a
// recessed blue leaf with its knob. Day/night illumination and seeded sensor noise.
//
// Conventions: camera poses are world_T_optical (optical frame: z forward, x right, y down,
// REP-103); only the position and the heading of the optical z axis are used (roll and
// pitch are taken as zero). Pixel (u, v) has its centre at integer coordinates, so a point
// (X, Y, Z) in the optical frame lands at u = fx X / Z + cx, v = fy Y / Z + cy.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim {

/// Pinhole intrinsics of a rectified camera.
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 500.0, fy = 500.0;
  double cx = 319.5, cy = 239.5;
  /// @brief Intrinsics with focal length f and the principal point at the image centre.
  static CameraIntrinsics centred(int width, int height, double f);
};

/// Rendering options.
struct RenderOptions {
  bool night = false;         ///< night: dim light that falls off with distance, more noise
  double brightness = 1.0;    ///< global gain (day 1.0)
  double noise_sigma = 2.0;   ///< sensor noise, grey levels (night: x3)
  uint32_t noise_seed = 1;    ///< seed of this frame's noise (vary it per frame)
  bool ground_truth = false;  ///< also fill the id buffer and RenderOutput::landmarks
  /// Area sampling of the edges of landmarks, robots and wall panels/corners (a pixel cut
  /// by an edge shows the coverage-weighted mix, as a real camera integrates its pixel
  /// area); off: one sample at every pixel centre (whole-pixel edges).
  bool anti_aliasing = true;
  double max_range = 80.0;
};

/// Ground truth of one landmark in one image.
struct LandmarkTruth {
  int landmark_id = -1;
  LandmarkType type = LandmarkType::DOOR;
  int pixels = 0;                         ///< pixels showing this landmark (after occlusion)
  cv::Rect bbox;                          ///< bounding box of those pixels (empty if none)
  double visible_fraction = 0.0;          ///< share of a 7x7 grid on its face that is seen
  bool in_front = false;                  ///< the face centre is in front of the camera
  std::array<cv::Point2d, 4> corners_px;  ///< projected corners (Landmark::corners order)
  std::array<bool, 4> corners_visible{};  ///< corner in the image and not occluded
  Eigen::Vector3d centre_camera = Eigen::Vector3d::Zero();  ///< face centre, optical frame
};

/// Ground truth of another robot in one image.
struct RobotTruth {
  int robot_id = -1;
  int pixels = 0;
  cv::Rect bbox;
};

/// What render() produces.
struct RenderOutput {
  cv::Mat image;  ///< CV_8UC3 BGR
  /// CV_16U per pixel: 0 wall/floor/ceiling, 1 + landmark id, 10000 + robot id (ground_truth)
  cv::Mat ids;
  std::vector<LandmarkTruth> landmarks;  ///< every landmark with pixels > 0 or in view
  std::vector<RobotTruth> robots;
};

/// Renders a World (see the file comment).
class Renderer {
 public:
  explicit Renderer(const World& world) : world_(world) {}

  /// @brief Renders one image from camera pose world_T_optical. `extra` adds primitives
  /// (other robots). Reuses out->image when it already has the right size.
  void render(const Eigen::Isometry3d& world_T_cam, const CameraIntrinsics& K,
              const RenderOptions& opt, const std::vector<Primitive>* extra,
              RenderOutput* out) const;

  /// @brief Ground truth only (no noise): landmark and robot visibility, boxes and
  /// projected corners for a camera pose.
  RenderOutput groundTruth(const Eigen::Isometry3d& world_T_cam, const CameraIntrinsics& K,
                           const std::vector<Primitive>* extra = nullptr) const;

  /// @brief Projects a world point to pixel coordinates; false if behind the camera.
  static bool project(const Eigen::Isometry3d& world_T_cam, const CameraIntrinsics& K,
                      const Eigen::Vector3d& p_world, cv::Point2d* px, double* depth);

  const World& world() const { return world_; }

 private:
  const World& world_;
};

/// Rectified projection matrices of a stereo pair (camera_info P): left
/// [fx 0 cx 0; 0 fy cy 0; 0 0 1 0], right the same with P(0,3) = Tx = -fx * baseline.
struct StereoProjection {
  std::array<double, 12> left{};
  std::array<double, 12> right{};
};
/// @brief camera_info P matrices of a rectified pair with the given baseline (m).
StereoProjection stereoProjection(const CameraIntrinsics& K, double baseline);

/// A rectified stereo rig: the right optical frame is the left one shifted by +baseline
/// along its x axis (Bumblebee: 12 cm, from the URDF).
class StereoRig {
 public:
  StereoRig(const World& world, const CameraIntrinsics& K, double baseline)
      : renderer_(world), K_(K), baseline_(baseline) {}
  /// @brief Renders the left and right images from the LEFT optical frame's world pose.
  void renderPair(const Eigen::Isometry3d& world_T_left, const RenderOptions& opt,
                  const std::vector<Primitive>* extra, RenderOutput* left,
                  RenderOutput* right) const;
  const CameraIntrinsics& intrinsics() const { return K_; }
  double baseline() const { return baseline_; }
  const Renderer& renderer() const { return renderer_; }

 private:
  Renderer renderer_;
  CameraIntrinsics K_;
  double baseline_;
};

}  // namespace sim
}  // namespace coop_mapping
