// Pure conversions between the features library and ROS messages (no NodeHandle).
#pragma once

#include <coop_mapping/LandmarkObservationArray.h>
#include <coop_mapping/RobotPoseDetection.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/Header.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "coop_mapping/features/robot_detector.h"
#include "coop_mapping/features/types.h"

namespace coop_mapping {
namespace features_ros {

/// @brief Rectified stereo camera from the left/right camera_info (P matrices, size);
/// false with a one-line reason when they do not describe a rectified pair.
bool cameraFromInfo(const sensor_msgs::CameraInfo& left, const sensor_msgs::CameraInfo& right,
                    features::StereoCamera* cam, std::string* error);

/// @brief One observation: point in the camera (header) frame, the same point and its
/// covariance in the base frame, range/bearing/elevation from the camera origin expressed in
/// the base frame (the sensor offset of appendix A).
LandmarkObservation makeObservation(uint8_t cls, const Eigen::Vector3d& p_cam,
                                    const Eigen::Matrix3d& cov_cam,
                                    const Eigen::Isometry3d& base_T_cam);

/// @brief All classified features of a pair, plus their door corners as DOOR_CORNER point
/// features (6.4.3), in one array stamped like the left image.
LandmarkObservationArray toMessage(const features::ExtractionResult& result,
                                   const Eigen::Isometry3d& base_T_cam,
                                   const std_msgs::Header& left_header);

/// @brief A visual robot detection (Alg. 5.1) as a message in the base frame.
RobotPoseDetection toMessage(const features::RobotDetection& d, const std::string& base_frame,
                             const ros::Time& stamp, const std::string& robot);

}  // namespace features_ros
}  // namespace coop_mapping
