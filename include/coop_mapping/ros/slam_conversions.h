// Pure conversions between coop_mapping messages and the ROS-free EKF-SLAM types (no
// NodeHandle; tested without a master).
#pragma once

#include <geometry_msgs/PoseWithCovariance.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/LandmarkObservation.h"
#include "coop_mapping/slam/ekf_slam.h"

namespace coop_mapping {
namespace slam_ros {

/// @brief One observation message -> filter observation for a sensor mounted at
/// sensor_offset (base frame). The measurement is taken from point_base (range / bearing /
/// elevation from the sensor origin, R propagated from `covariance`; default R when the
/// covariance is all zero); when point_base is all zero, from the message's range / bearing /
/// elevation (taken as relative to the sensor origin). False with *reason on bad input (NaN,
/// negative range, unknown class).
bool toObservation(const LandmarkObservation& msg, const Eigen::Vector3d& sensor_offset,
                   slam::Observation* out, std::string* reason);

/// @brief Filter observation -> message (point_base from the sensor mount, its covariance
/// propagated from R, range/bearing/elevation as given); the inverse of toObservation.
LandmarkObservation toObservationMsg(const slam::Observation& obs);

/// @brief Filter map -> FeatureMap message.
FeatureMap toFeatureMap(const std::vector<slam::MapLandmark>& map, const std::string& frame,
                        const ros::Time& stamp);

/// @brief FeatureMap message -> filter map; non-finite or non-landmark entries are skipped
/// and counted in *skipped.
std::vector<slam::MapLandmark> fromFeatureMap(const FeatureMap& msg, size_t* skipped = nullptr);

/// @brief 3-sigma covariance ellipsoids (SPHERE markers scaled and rotated by the eigen
/// decomposition of each landmark covariance) plus text ids, preceded by a DELETEALL.
visualization_msgs::MarkerArray toMarkers(const std::vector<slam::MapLandmark>& map,
                                          const std::string& frame, const ros::Time& stamp,
                                          double n_sigma = 3.0);

/// @brief Planar pose (x, y, yaw) and its 3x3 covariance (rows/columns x, y, yaw of the 6x6
/// ROS covariance) -> PoseWithCovariance (z = 0, roll = pitch = 0).
geometry_msgs::PoseWithCovariance toPoseWithCovariance(const Eigen::Vector3d& pose,
                                                       const Eigen::Matrix3d& cov);

/// @brief PoseWithCovariance -> planar pose (x, y, yaw) and 3x3 covariance; the inverse of
/// toPoseWithCovariance. False with *reason on a non-finite pose or covariance, a quaternion
/// far from unit length, or a negative variance (e.g. a bad `initialpose`).
bool fromPoseWithCovariance(const geometry_msgs::PoseWithCovariance& msg, Eigen::Vector3d* pose,
                            Eigen::Matrix3d* cov, std::string* reason = nullptr);

}  // namespace slam_ros
}  // namespace coop_mapping
