// RoSi range images (thesis 6.5.1): geometry of the rotating LMS200 with the compensation of
// the rotation during a line, and the organized range image (rows = lines, columns = points).
//
// Frames. The thesis' scanner frame (Fig. 6.24b) has z = rotation axis, x in the horizontal
// scan at rotation 0, y up. This package's RoSi frame "rosi" (config/urdf/odete2_slave.urdf)
// has x = rotation axis (forward), y left, z up; the LMS200 is the child link "rosi_scanner"
// of the continuous joint "rosi_rotation_joint" (axis x) and scans, like any LaserScan, in the
// x-y plane of its own frame with the scan angle alpha measured from its x axis. A point of
// line scan angle alpha, range r, at rotation angle beta is therefore
//     p = r * (cos(alpha), sin(alpha) cos(beta), sin(alpha) sin(beta))          (rosi frame)
// which is the thesis' formula with (x_t, y_t, z_t) = (y, z, x) and alpha_t = pi/2 - alpha
// (the thesis measures alpha from the horizontal, we from the rotation axis; 100 degree
// cone = alpha in [-50, 50] degrees about the axis).
//
// Rotation during a line (6.5.1, third formula). The thesis writes
//     beta_i = beta - (400 - i) RG / (400 t_s)
// with beta the rotation angle *after* the line, RG the rotation speed (rad/s), t_s = 20 ms.
// As printed the term has units rad/s^2; the rotation during the remaining (400 - i)/400 of
// the line is (400 - i)/400 * RG * t_s, which is what we implement (the printed division by
// t_s is read as a typo). RosiLine carries the angle at the *start* of the line, so with
// n = points per line (401, i = 0..400) and beta_end = beta_start + RG t_s:
//     beta_i = beta_end - (n - 1 - i)/(n - 1) * RG * t_s = beta_start + i/(n - 1) * RG * t_s.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace coop_mapping {
namespace rosi {

/// One raw RoSi line (a ROS-free mirror of coop_mapping/RosiLine).
struct LineData {
  uint32_t scan_id = 0;
  uint32_t line_index = 0;
  double stamp = 0.0;           ///< start of the line (s)
  double rotation_angle = 0.0;  ///< beta at the start of the line (rad)
  double rotation_speed = 0.0;  ///< RG (rad/s)
  double line_duration = 0.0;   ///< t_s (s)
  float angle_min = 0.0f;       ///< alpha of point 0 (rad, from the rotation axis)
  float angle_increment = 0.0f;
  float range_max = 0.0f;
  std::vector<float> ranges;
  std::vector<float> intensities;  ///< remission; empty = none
};

/// Parameters of the geometry step.
struct GeometryConfig {
  int points_per_line = 401;             ///< expected line length (100 deg at 0.25 deg)
  double min_range = 0.05;               ///< closer returns are dropped (m)
  double max_range = 0.0;                ///< 0: use each line's range_max
  double max_range_margin = 1e-3;        ///< r >= max_range - margin counts as "no return"
  double max_abs_rotation_speed = 20.0;  ///< rad/s; larger is a malformed line
  double max_line_duration = 1.0;        ///< s; larger (or <= 0) is a malformed line
};

/// Organized range image: rows = lines (sorted by line index), cols = points of a line.
struct RangeImage {
  int rows = 0;
  int cols = 0;
  std::vector<Eigen::Vector3f> points;      ///< rosi frame, rows*cols, row-major
  std::vector<float> ranges;                ///< measured range, 0 where invalid
  std::vector<float> intensities;           ///< remission, 0 where none
  std::vector<uint8_t> valid;               ///< 1 = a real return
  std::vector<std::array<uint8_t, 3>> rgb;  ///< texture (r, g, b); grey where not coloured
  std::vector<uint8_t> coloured;            ///< 1 = colour from the camera (visible, in view)
  std::vector<float> pixel_u, pixel_v;      ///< camera pixel of the point, -1 when not in view
  std::vector<int32_t> label;               ///< feature region id (Alg. 6.3 "Fuse"), -1 = none
  std::vector<double> row_beta;             ///< rotation angle at each line start (rad)
  std::vector<uint32_t> row_line_index;     ///< RosiLine.line_index of each row
  std::vector<float> col_alpha;             ///< scan angle of each column (rad)
  double rotation_per_row = 0.0;            ///< mean beta step between rows (rad)
  double stamp = 0.0;                       ///< start of the first line (s)
  uint32_t scan_id = 0;

  size_t size() const { return points.size(); }
  size_t index(int row, int col) const { return static_cast<size_t>(row) * cols + col; }
  /// @brief Number of valid (returned) points.
  size_t validCount() const;
};

/// Counts of what the assembly kept and dropped.
struct AssemblyStats {
  int lines = 0;
  size_t valid_points = 0;
  size_t no_return = 0;  ///< NaN, inf, <= min_range or >= max range
};

/// @brief Rotation angle of point i of a line, with the in-line rotation term (6.5.1).
double rotationAngleAt(const LineData& line, int i);

/// @brief 3D point of scan angle alpha, range r, rotation angle beta in the rosi frame (6.5.1).
Eigen::Vector3d rosiPoint(double alpha, double beta, double range);

/// @brief Unit beam direction of scan angle alpha at rotation angle beta (rosi frame).
Eigen::Vector3d rosiDirection(double alpha, double beta);

/// @brief Checks one line (length, angles, rotation fields, ranges); false + reason on error.
bool validateLine(const LineData& line, const GeometryConfig& config, std::string* error);

/// @brief Assembles validated lines into the organized range image (6.5.1). Lines are sorted
/// by line_index; all must share scan_id, angle_min and angle_increment. No-return and
/// max-range points are marked invalid (dropped from the cloud). False + reason on error.
bool assembleRangeImage(const std::vector<LineData>& lines, const GeometryConfig& config,
                        RangeImage* image, AssemblyStats* stats, std::string* error);

}  // namespace rosi
}  // namespace coop_mapping
