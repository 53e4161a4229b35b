// A small ray-cast scene in the rosi frame (boxes, vertical cylinders) that produces RoSi
// lines with the geometry of 6.5.1 and the RoSi camera image: the known ground truth for the
// gtests, the benchmarks and the node's rostest (rosi_sim, the simulated driver of the sim
// domain, does the same over whole worlds).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "coop_mapping/rosi/range_image.h"
#include "coop_mapping/rosi/texture.h"

namespace coop_mapping {
namespace rosi {

/// The RoSi II configuration of 6.5.1 (defaults: 100 deg cone at 0.25 deg = 401 points,
/// 20 Hz lines of t_s = 20 ms, half a turn in 6 s = 120 lines, 48,120 points).
struct ScanSpec {
  int points_per_line = 401;
  double cone = 100.0 * M_PI / 180.0;  ///< rad
  double rotation_speed = M_PI / 6.0;  ///< RG (rad/s)
  double scan_time = 6.0;              ///< s
  double line_rate = 20.0;             ///< Hz
  double line_duration = 0.02;         ///< t_s (s)
  double start_angle = 0.0;            ///< beta of the first line (rad)
  double range_max = 80.0;             ///< m; no return reports range_max
  double noise_sigma = 0.0;            ///< range noise (m)
  double range_bias = 0.0;             ///< systematic range error (m), LMS200: +-15 mm
  uint32_t seed = 1;
  uint32_t scan_id = 1;
  int lines() const { return static_cast<int>(std::lround(scan_time * line_rate)); }
};

class SyntheticScene {
 public:
  /// @brief An oriented box (pose of its centre in the rosi frame, full size).
  void addBox(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, const cv::Vec3b& bgr,
              float remission = 0.2f);
  /// @brief A vertical cylinder standing at base (x, y, z of its bottom).
  void addCylinder(const Eigen::Vector3d& base, double radius, double height, const cv::Vec3b& bgr,
                   float remission = 0.2f);
  /// @brief A room seen from inside: walls, floor and ceiling of an axis-aligned box.
  void addRoom(const Eigen::Vector3d& min, const Eigen::Vector3d& max, const cv::Vec3b& bgr,
               float remission = 0.2f);
  /// @brief A door leaf (a 4 cm slab) whose visible face has its centre at face_centre and
  /// faces the direction yaw (rad, about z) with the given width and height.
  void addDoor(const Eigen::Vector3d& face_centre, double yaw, double width, double height,
               const cv::Vec3b& bgr, float remission = 0.2f);
  /// @brief Nearest hit along o + t d (d unit), 1e-6 < t < max_t; object index or -1.
  int raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t, double* t) const;
  /// @brief The lines of one scan (rotation during each line as in 6.5.1).
  std::vector<LineData> scan(const ScanSpec& spec) const;
  /// @brief The camera image (bgr8), background black.
  cv::Mat render(const CameraModel& camera) const;

 private:
  struct Object {
    bool cylinder = false;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // box centre
    Eigen::Vector3d half = Eigen::Vector3d::Zero();
    Eigen::Vector3d base = Eigen::Vector3d::Zero();  // cylinder
    double radius = 0.0, height = 0.0;
    cv::Vec3b bgr;
    float remission = 0.2f;
  };
  std::vector<Object> objects_;
};

/// @brief A pinhole RoSi camera of the given size and horizontal field of view, mounted as in
/// the slave URDF (rosi_camera 2 cm ahead and 15 cm above the rosi origin, optical axes).
CameraModel makeRosiCamera(int width, int height, double hfov,
                           const Eigen::Vector3d& offset = Eigen::Vector3d(0.02, 0.0, 0.15));

}  // namespace rosi
}  // namespace coop_mapping
