// Pure conversions between ROS messages and the ROS-free fusion types (no node handles): a
// ScanResult into a fusion::Scan, nav_msgs/OccupancyGrid <-> fusion::OccupancyGrid2D, the
// global cloud into a PointCloud2, occupied voxels and the mesh into rviz markers, and the
// fusion parameters from a private node handle.
#pragma once

#include <nav_msgs/OccupancyGrid.h>
#include <ros/node_handle.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "coop_mapping/ScanResult.h"
#include "coop_mapping/fusion/grid.h"
#include "coop_mapping/fusion/map_fusion.h"
#include "coop_mapping/fusion/scan.h"

namespace coop_mapping {

/// @brief ScanResult -> Scan: cloud fields x, y, z (float32) required, rgb/rgba and intensity
/// optional; scan_pose must be finite with a unit quaternion (normalised). Returns false with
/// a one-line reason on malformed input. `source` defaults to the slave name.
bool scanFromMsg(const ScanResult& msg, fusion::Scan* scan, std::string* error);

/// @brief nav_msgs/OccupancyGrid -> grid (origin yaw must be ~0). False with a reason otherwise.
bool gridFromMsg(const nav_msgs::OccupancyGrid& msg, fusion::OccupancyGrid2D* grid,
                 std::string* error);
nav_msgs::OccupancyGrid gridToMsg(const fusion::OccupancyGrid2D& grid, const std::string& frame);

/// @brief Points -> PointCloud2 with fields x, y, z, rgb (packed float), intensity.
sensor_msgs::PointCloud2 cloudToMsg(const std::vector<fusion::ColoredPoint>& points,
                                    const std::string& frame);

/// @brief Occupied voxels -> one CUBE_LIST per voxel size, coloured by height (as
/// octomap_server's occupied_cells_vis_array).
visualization_msgs::MarkerArray voxelMarkers(const std::vector<fusion::Voxel>& voxels,
                                             const std::string& frame, const std::string& ns);

/// @brief Mesh -> one TRIANGLE_LIST marker with vertex colours; at most max_triangles
/// (uniform stride) so the message stays small.
visualization_msgs::MarkerArray meshMarkers(const fusion::TriangleMesh& mesh,
                                            const std::string& frame, size_t max_triangles);

/// @brief Fusion options from private params (defaults of config/map_fusion.yaml).
fusion::FusionOptions readFusionOptions(const ros::NodeHandle& pnh);

}  // namespace coop_mapping
