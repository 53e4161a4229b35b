// Laser robot detector (thesis 5.3.2): the three high-remission beacons of a master
// (config/urdf/odete2_master.urdf beacon_left, beacon_right, beacon_head) in a RoSi range
// image give the master's pose relative to the slave, with the triangle geometry of Alg. 5.1.
//
// Steps: points with remission >= intensity_threshold are clustered (Euclidean, cluster_radius);
// each cluster is one beacon; its centre is fitted in the horizontal plane as a circle of the
// known beacon radius (the scanner sees only the near half of a cylinder, so the centroid of
// its points lies ~r*pi/4 short of the axis). With the three centres in the slave's base frame,
// Alg. 5.1: the axle base is the pair whose distance matches the layout's left-right distance,
// the third is the head; left/right follow from the side of the head; the position is the
// middle of the axle base (minus the layout's own offset of that middle, zero for Odete2) and
// the orientation the direction from it to the head. Alg. 5.1's slope m with its +-pi cases
// (lines 9-18) is atan2 of that direction; its "InitializedState" reference is the observer's
// own frame here. A least-squares 2D rigid fit of the three centres onto the layout refines
// the pose (all three beacons contribute, not only the head).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/rosi/range_image.h"

namespace coop_mapping {
namespace rosi {

/// Beacon positions (x, y) in the detected robot's base frame, from its URDF.
struct BeaconLayout {
  Eigen::Vector2d left{0.0, 0.22};
  Eigen::Vector2d right{0.0, -0.22};
  Eigen::Vector2d head{0.32, 0.0};
  double radius = 0.03;  ///< beacon cylinder radius (m)
};

struct BeaconDetectorConfig {
  float intensity_threshold = 0.8f;  ///< remission of a beacon (rosi_sim: very high)
  double cluster_radius = 0.08;      ///< m
  int min_points = 3;                ///< per beacon
  double max_range = 10.0;           ///< m
  double side_tolerance = 0.04;      ///< m, triangle sides vs the layout
};

/// A detected pose (x, y, theta) of the other robot's base in the observer's base frame.
struct DetectedPose {
  double x = 0.0, y = 0.0, theta = 0.0;
  std::vector<Eigen::Vector2d> beacons;  ///< left, right, head centres (observer base frame)
  double rms = 0.0;                      ///< residual of the rigid fit (m)
};

/// @brief Beacon centres (observer base frame) from the high-remission points of a range
/// image; base_from_rosi maps rosi-frame points into the observer's base frame.
std::vector<Eigen::Vector3d> detectBeacons(const RangeImage& image,
                                           const Eigen::Isometry3d& base_from_rosi,
                                           const BeaconLayout& layout,
                                           const BeaconDetectorConfig& config);

/// @brief Circle centre of known radius through 2D surface points seen from the origin
/// (Gauss-Newton from the centroid pushed away from the observer).
Eigen::Vector2d fitCircleCentre(const std::vector<Eigen::Vector2d>& points, double radius);

/// @brief Alg. 5.1: pose of the robot from its three beacon centres (any order).
std::optional<DetectedPose> poseFromBeacons(const std::vector<Eigen::Vector2d>& centres,
                                            const BeaconLayout& layout,
                                            const BeaconDetectorConfig& config, std::string* error);

}  // namespace rosi
}  // namespace coop_mapping
