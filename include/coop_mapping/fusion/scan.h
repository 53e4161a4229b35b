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

/// @brief Triangulates an organized range image: each 2x2 block of finite neighbours gives up
/// to two triangles whose edges are all shorter than max_edge (and than max_edge_ratio times
/// the range, so depth jumps are not bridged).
std::vector<std::array<uint32_t, 3>> triangulateOrganized(const std::vector<ColoredPoint>& points,
                                                          uint32_t width, uint32_t height,
                                                          double max_edge = 0.3,
                                                          double max_edge_ratio = 0.08);

/// @brief Meshes an unorganized single-viewpoint scan (sensor frame, sensor at the origin):
/// voxel-downsampled (leaf `voxel`, 0 = none), normals towards the sensor, PCL's greedy
/// projection triangulation with edges up to max_edge. Vertices are the downsampled points.
TriangleMesh triangulateUnorganized(const std::vector<ColoredPoint>& points, double voxel = 0.04,
                                    double max_edge = 0.3);

/// @brief True when the pose holds only finite numbers and a proper rotation.
bool validPose(const Eigen::Isometry3d& pose);

}  // namespace fusion
}  // namespace coop_mapping
