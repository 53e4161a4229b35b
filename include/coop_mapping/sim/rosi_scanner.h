// RoSi II (thesis 6.5.1): a SICK LMS200 rotating about its optical axis, ray cast in the 3D
// extruded world. ROS-free.
//
// Geometry (the same convention as coop_mapping/rosi/range_image.h): frame "rosi" has x =
// rotation axis (forward), y left, z up. The scanner scans in the x-y plane of its own frame
// rosi_scanner = rosi rotated by beta about x; point i of a line has the scan angle
// alpha_i = angle_min + i * angle_increment (alpha from the rotation axis, 100 deg cone =
// alpha in [-50, 50] deg) and the beam direction in the rosi frame
//     d = (cos(alpha), sin(alpha) cos(beta_i), sin(alpha) sin(beta_i)),
// where the rotation during the line is beta_i = beta_start + i / (n - 1) * RG * t_s
// (RG = rotation speed, t_s = line duration, 20 ms; thesis 6.5.1). Lines come at 20 Hz; half
// a turn (pi) at RG = pi / 6 rad/s takes 6 s = 120 lines of 401 points (48,120 points).
#pragma once

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "coop_mapping/sim/lms200.h"
#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim {

struct RosiConfig {
  double cone = 100.0 * M_PI / 180.0;       ///< scanning cone (180 deg optional)
  double resolution = 0.25 * M_PI / 180.0;  ///< 0.25 deg -> 401 points per line
  double line_rate = 20.0;                  ///< lines per second
  double line_duration = 0.02;              ///< t_s: time to record one line (s)
  double rotation_speed = M_PI / 6.0;       ///< RG (rad/s): half a turn in 6 s
  double scan_angle = M_PI;                 ///< rotation per range image (half a turn)
  double max_range = 80.0;
  double sigma = 0.01;  ///< RoSi depth error (+-2 cm bound, 6.5.1)
  double systematic_max = 0.015;
  double range_resolution = 0.01;

  int pointsPerLine() const;
  int linesPerScan() const;
  double scanDuration() const { return linesPerScan() / line_rate; }
};

/// One simulated line scan.
struct RosiLineScan {
  uint32_t line_index = 0;
  double rotation_angle = 0.0;     ///< beta at the start of the line
  double time_offset = 0.0;        ///< start of the line after the start of the scan (s)
  std::vector<float> ranges;       ///< +inf = no return
  std::vector<float> intensities;  ///< remission of the hit material (beacons 0.98)
};

class RosiScanner {
 public:
  RosiScanner(const RosiConfig& cfg, uint32_t seed);

  /// @brief Unit beam direction in the rosi frame (see the file comment).
  static Eigen::Vector3d direction(double alpha, double beta);
  /// @brief Scan angle of point i.
  double alpha(int i) const { return -0.5 * cfg_.cone + i * cfg_.resolution; }
  /// @brief Rotation angle of point i of a line starting at beta_start (in-line rotation).
  double betaAt(double beta_start, int i) const;

  /// @brief One line at rotation angle beta_start from the rosi pose world_T_rosi.
  void scanLine(const World& world, const Eigen::Isometry3d& world_T_rosi, double beta_start,
                const std::vector<Primitive>* extra, RosiLineScan* out);
  /// @brief A full range image (linesPerScan() lines from beta0).
  void fullScan(const World& world, const Eigen::Isometry3d& world_T_rosi, double beta0,
                const std::vector<Primitive>* extra, std::vector<RosiLineScan>* lines);

  const RosiConfig& config() const { return cfg_; }

 private:
  RosiConfig cfg_;
  Lms200Noise noise_;
  std::vector<const Primitive*> prims_;
};

}  // namespace sim
}  // namespace coop_mapping
