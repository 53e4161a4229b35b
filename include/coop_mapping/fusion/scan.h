// Plain data types of the map fusion (thesis 6.5.4): one slave range image with its scanning
// pose, coloured points, triangle meshes. No PCL/ROS here so that many files may include it.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace coop_mapping {
namespace fusion {

/// One measured point: position (metres), colour (0..255) and laser remission (0..1 or raw).
struct ColoredPoint {
  float x = 0.f, y = 0.f, z = 0.f;
  uint8_t r = 200, g = 200, b = 200;
  float intensity = 0.f;
  bool finite() const;
};

/// Indexed triangle mesh (vertices + vertex indices per triangle).
struct TriangleMesh {
  std::vector<ColoredPoint> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
};

/// One slave scan: range image cloud in the sensor frame + the sensor pose in the map frame.
struct Scan {
  /// Source robot (the slave that scanned).
  std::string source;
  /// Owner of the task (the master that recorded it). The task's identity is (master, task_id):
  /// a task scanned again after a takeover / reassignment (another slave, relayed by another
  /// master) is fused once, and two masters' tasks with the same id are both fused. Empty
  /// (unknown owner): the identity is (source, task_id).
  std::string master;
  uint32_t task_id = 0;
  /// Scanning pose of the sensor frame in the map frame (the T of 6.5.4).
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  /// Points in the sensor frame; may hold non-finite points (organized clouds keep them).
  std::vector<ColoredPoint> points;
  /// Organized layout (height rows of width points) or width = points.size(), height = 1.
  uint32_t width = 0, height = 1;
  /// Optional mesh: triangles indexing `points`. Empty and organized -> triangulated here.
  std::vector<std::array<uint32_t, 3>> triangles;
};

/// @brief The 4x4 homogeneous transformation T = [R t; 0 1] of thesis 6.5.4 from a pose.
Eigen::Matrix4d homogeneousTransform(const Eigen::Isometry3d& pose);

/// @brief Transforms sensor-frame points into the map frame by T (6.5.4): p_map = R p + t.
/// Non-finite points are dropped unless keep_invalid.
std::vector<ColoredPoint> transformPoints(const std::vector<ColoredPoint>& points,
                                          const Eigen::Matrix4d& T, bool keep_invalid = false);

/// Variable range threshold of the scan-order triangulation (thesis 6.5.3, Fig. 6.28; the
/// same defaults as rosi::TriangulationConfig): an edge joins two points only when their
/// ranges differ by at most jump_base + jump_factor * (the smaller range).
struct OrganizedMeshOptions {
  double jump_base = 0.05;    ///< m
  double jump_factor = 0.10;  ///< per metre of range
};

/// @brief Scan-order triangulation of an organized range image in its sensor frame (thesis
/// 6.5.3, Fig. 6.28): each quad of neighbouring points of rows r, r+1 and columns c, c+1 gives
/// the triangles (P_r,c, P_r+1,c, P_r,c+1) and (P_r,c+1, P_r+1,c, P_r+1,c+1) when their points
/// are finite and every edge passes the variable range threshold. The thesis exchanges the
/// vertex order on one side of the scan line's middle point so that all normals face the
/// scanner; without the scan angles at hand the same is done per triangle (the order is
/// exchanged when the normal points away from the sensor at the origin).
std::vector<std::array<uint32_t, 3>> triangulateOrganized(const std::vector<ColoredPoint>& points,
                                                          uint32_t width, uint32_t height,
                                                          const OrganizedMeshOptions& options = {});

/// @brief The organized range image back from a dense cloud (the valid points in row-major
/// order) and the validity mask of its width x height cells (bit k % 8 of byte k / 8 set: cell
/// k holds the next dense point; ScanResult.image_mask). Cells without a point are NaN. False
/// + *error when the mask's size or number of set bits does not match.
bool organizeScan(const std::vector<ColoredPoint>& dense, uint32_t width, uint32_t height,
                  const std::vector<uint8_t>& mask, std::vector<ColoredPoint>* organized,
                  std::string* error);

/// @brief Meshes an unorganized single-viewpoint scan (sensor frame, sensor at the origin):
/// voxel-downsampled (leaf `voxel`, 0 = none), normals towards the sensor, PCL's greedy
/// projection triangulation with edges up to max_edge. Vertices are the downsampled points.
TriangleMesh triangulateUnorganized(const std::vector<ColoredPoint>& points, double voxel = 0.04,
                                    double max_edge = 0.3);

/// @brief True when the pose holds only finite numbers and a proper rotation.
bool validPose(const Eigen::Isometry3d& pose);

}  // namespace fusion
}  // namespace coop_mapping
