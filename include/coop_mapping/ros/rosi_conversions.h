// Pure conversions between ROS messages and the ROS-free rosi library (no NodeHandle).
#pragma once

#include <coop_mapping/LandmarkObservation.h>
#include <coop_mapping/RosiLine.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/Marker.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "coop_mapping/rosi/geometric_features.h"
#include "coop_mapping/rosi/range_image.h"
#include "coop_mapping/rosi/texture.h"
#include "coop_mapping/rosi/triangulation.h"

namespace coop_mapping {

/// @brief RosiLine -> LineData (no validation; see rosi::validateLine).
rosi::LineData fromMsg(const coop_mapping::RosiLine& msg);

/// @brief The valid points of a range image as a dense PointCloud2 with fields x, y, z,
/// intensity (remission) and rgb (packed float, PCL convention), rows in scan order.
sensor_msgs::PointCloud2 toPointCloud2(const rosi::RangeImage& image, const std::string& frame,
                                       const ros::Time& stamp);

/// @brief Validity mask of the range image's cells, bit k % 8 of byte k / 8 for cell k
/// (ScanResult.image_mask: with toPointCloud2's dense cloud it keeps the image layout).
std::vector<uint8_t> validityMask(const rosi::RangeImage& image);

/// @brief Camera model from camera_info (K, plumb_bob D) and the mount camera <- rosi.
bool cameraModelFromInfo(const sensor_msgs::CameraInfo& info,
                         const Eigen::Isometry3d& camera_from_rosi, rosi::CameraModel* camera,
                         std::string* error);

/// @brief TRIANGLE_LIST marker (per-vertex colours) of the mesh in `frame`.
visualization_msgs::Marker toMeshMarker(const rosi::RangeImage& image, const rosi::Mesh& mesh,
                                        const std::string& frame, const ros::Time& stamp);

/// @brief Landmark observation of a geometric feature: point in the rosi frame, point_base
/// in the base frame, range/bearing/elevation from the base origin (eq. A.10-A.11),
/// covariance from the range noise and the feature's extent.
coop_mapping::LandmarkObservation toObservation(const rosi::GeometricFeature& feature,
                                                const Eigen::Isometry3d& base_from_rosi,
                                                double range_sigma);

}  // namespace coop_mapping
