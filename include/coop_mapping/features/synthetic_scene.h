// A small synthetic stereo renderer for the features domain: walls, floor, doors (leaf,
// frame, knob, optional specular highlight), upright cylinders (extinguishers, bins), boxes
// (occluders, panels, robot bodies) and the slaves' cube targets, seen by a rectified
// pinhole pair. Painter's algorithm in layers (floor, walls, wall-mounted items, free
// objects far to near) with back-face culling; box-filter anti-aliasing by supersampling
// (16x horizontally, 2x vertically by default: vertical edges, which carry the disparity,
// are placed to 1/16 px). Used by the gtests, the benchmark, the evaluation set and the
// rostest publisher; scenes are plain structs, every random choice comes from a seed.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coop_mapping/features/types.h"

namespace coop_mapping {
namespace features {
namespace synth {

/// A vertical wall segment from p0 to p1 (world xy), floor to `height`. Its front side is
/// the left of p0 -> p1 (seen from above).
struct Wall {
  Eigen::Vector2d p0, p1;
  double height = 2.8;
  cv::Scalar bgr{205, 215, 220};
};

/// A door in a wall: `centre` on the floor (world xy), facing `normal_yaw` (direction the
/// front side faces).
struct Door {
  Eigen::Vector2d centre;
  double normal_yaw = 0;
  double width = 1.0, height = 2.0;
  double frame = 0.08;               ///< frame width around the leaf (sides and top)
  cv::Scalar leaf_bgr{180, 90, 30};  ///< blue
  cv::Scalar frame_bgr{60, 60, 70};  ///< dark grey
  bool knob = true;
  bool highlight = false;  ///< specular reflection on the leaf
};

/// An upright cylinder: extinguisher (red, 0.15 x 0.40 m) or bin (hose and label not drawn).
struct Cylinder {
  Eigen::Vector2d centre;
  double radius = 0.075, height = 0.40, z0 = 0.9;
  cv::Scalar bgr{30, 30, 200};
  FeatureClass cls = FeatureClass::EXTINGUISHER;  ///< UNKNOWN for distractors
};

/// A box (yaw about z). Panels are thin boxes on a wall.
struct Box {
  Eigen::Vector3d centre, size;
  double yaw = 0;
  cv::Scalar bgr{120, 120, 120};
  bool emissive = false;  ///< flat colour (no shading), e.g. the detector cubes
};

/// A slave robot (base pose in the world); expands to its body and three cubes.
struct Robot {
  double x = 0, y = 0, theta = 0;
};

struct Scene {
  std::vector<Wall> walls;
  std::vector<Door> doors;
  std::vector<Cylinder> cylinders;
  std::vector<Box> boxes;
  std::vector<Robot> robots;
  cv::Scalar floor_bgr{110, 120, 130}, ceiling_bgr{235, 235, 235};
  double ceiling_height = 2.8;
  bool night = false;      ///< dimmer, warmer artificial light
  double noise_sigma = 0;  ///< Gaussian pixel noise (grey levels)
  uint64_t seed = 1;
};

struct RenderOptions {
  int supersample_x = 16, supersample_y = 2;
};

/// Ground truth of one landmark in one rendered pair.
struct Truth {
  FeatureClass cls = FeatureClass::UNKNOWN;    ///< UNKNOWN: a distractor
  int index = 0;                               ///< index in Scene::doors or Scene::cylinders
  Eigen::Vector3d centre_cam;                  ///< centre in the left optical frame
  Eigen::Vector3d corner_ul, corner_ur;        ///< door: upper leaf corners (left optical)
  double range = 0;                            ///< distance camera -> centre
  double visible_left = 0, visible_right = 0;  ///< visible fraction in each image
  cv::Rect bbox_left;                          ///< visible part in the left image
};

/// @brief Renders the pair seen by the left optical frame at `world_T_left` (the right
/// camera sits at +baseline along the optical x axis).
void render(const Scene& scene, const StereoCamera& cam, const Eigen::Isometry3d& world_T_left,
            cv::Mat* left, cv::Mat* right, const RenderOptions& opt = RenderOptions());

/// @brief Ground truth of every door, extinguisher and distractor cylinder/panel of the
/// scene for that pair (visible fractions from an id buffer, occlusion and image borders
/// included).
std::vector<Truth> groundTruth(const Scene& scene, const StereoCamera& cam,
                               const Eigen::Isometry3d& world_T_left);

/// @brief Left optical frame pose of a camera at (x, y, z) with heading yaw (optical z along
/// the heading, x to the right, y down; no pitch or roll).
Eigen::Isometry3d opticalPose(double x, double y, double z, double yaw);

/// @brief The slave's cubes and body as boxes (URDF geometry of odete2_slave).
std::vector<Box> robotBoxes(const Robot& r);

}  // namespace synth
}  // namespace features
}  // namespace coop_mapping
