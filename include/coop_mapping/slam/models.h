// Vehicle and sensor models of thesis appendix A.3 (ROS-free, Eigen only).
//
// Robot state x_v = (x, y, theta) on the ground plane (A.2.1); landmarks are 3D points
// f_i = (x, y, z) in the same (map) frame. Observations are range / bearing / elevation
// (eq. A.10) measured from the SENSOR origin, not from the robot's ground point.
//
// Corrected observation model (the thesis' eq. A.11 mixes frames: its range uses z_f while
// its elevation uses z_f - z_v, and it ignores that the camera is not at the robot's rear
// centre). Let the sensor origin sit at s = (s_x, s_y, s_z) in the base frame (taken from the
// URDF mount, e.g. stereo_left_optical: s = (0.20, 0.06, 1.10) on Odete2). In the map frame
// it is at
//     c = ( x + s_x cos(theta) - s_y sin(theta),
//           y + s_x sin(theta) + s_y cos(theta),
//           s_z )                                   (the robot drives on the floor, z = 0)
// With d = f - c, rho = sqrt(d_x^2 + d_y^2) and r = |d|:
//     z_r     = r                                                    (range)
//     z_theta = atan2(d_y, d_x) - theta                              (bearing, base-aligned)
//     z_phi   = atan2(d_z, rho) = asin((z_f - s_z) / r)               (elevation)
// i.e. bearing and elevation are the azimuth / altitude of the landmark in a frame with the
// base_link axes translated to the sensor origin. With s = 0 this is eq. A.11 with the range
// corrected to include (z_f - z_v). Jacobians (used in A.16-A.18):
//     dz_r/df     = d^T / r
//     dz_theta/df = (-d_y, d_x, 0) / rho^2
//     dz_phi/df   = (-d_x d_z, -d_y d_z, rho^2) / (rho r^2)
//     dz/d(x, y)  = -dz/df(:, 0:1)           (c moves with the robot)
//     dz/dtheta   = dz/df * (-dc/dtheta) - (0, 1, 0)^T,
//                   dc/dtheta = (-s_x sin - s_y cos, s_x cos - s_y sin, 0)
// The inverse (feature initialisation, eq. A.25 corrected accordingly) is
//     f = c + z_r (cos(theta + z_theta) cos(z_phi), sin(theta + z_theta) cos(z_phi), sin(z_phi)).
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace coop_mapping {
namespace slam {

/// Landmark classes; the values equal coop_mapping/LandmarkObservation CLASS_*.
enum LandmarkClass : uint8_t {
  kClassUnknown = 0,
  kClassDoor = 1,
  kClassExtinguisher = 2,
  kClassDoorCorner = 3,
  kClassPoint = 4,
  kClassRobot = 5,
};

/// @brief True for the classes that are static map landmarks (door, extinguisher, corner, point).
bool isLandmarkClass(uint8_t cls);

/// @brief Wraps an angle to (-pi, pi].
double wrapAngle(double a);

/// @brief Vehicle motion eq. A.5 for a travelled distance ds = v dT and turn dtheta = omega dT
/// (epsilon = dtheta): x' = x + ds cos(theta + dtheta/2), ...; optional F = d f_v / d x_v.
Eigen::Vector3d motionModel(const Eigen::Vector3d& pose, double ds, double dtheta,
                            Eigen::Matrix3d* F = nullptr);

/// @brief Process noise Q = (df_v/du) U (df_v/du)^T, eq. A.6-A.8, with u = (v, omega) and
/// U = diag(sigma_v^2 / 2, 2 sigma_v^2 / D^2), i.e. independent wheel-speed noise sigma_v on
/// each wheel (A.8's U is exactly the covariance of (v, omega) = ((u_l+u_r)/2, (u_r-u_l)/D);
/// the thesis names the Jacobian after (u_r, u_l) but U belongs to (v, omega)).
Eigen::Matrix3d processNoise(const Eigen::Vector3d& pose, double ds, double dtheta, double dt,
                             double sigma_v, double wheel_distance);

/// @brief Odometry increment (ds, dtheta) between two consecutive odometry poses, with ds
/// signed (negative when driving backwards); inverse of motionModel for pure arcs.
Eigen::Vector2d odometryIncrement(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

/// @brief Duration dt of eq. A.6-A.8 for one odometry increment: the time the wheels turned.
/// The noise of A.8 is on the wheel speeds while they turn, so (a) an increment without
/// motion (ds = dtheta = 0: the encoders did not tick, the robot stood) adds no noise
/// (returns 0), and (b) when the driver reports its speeds (v, omega: nav_msgs/Odometry's
/// twist) and they say the increment took less than the stamps' difference, that shorter
/// time is used (a driver whose integration step lags the clock, e.g. a simulator under load
/// that clamps its step, moves for less time than its stamps suggest; the stamps' difference
/// then inflated Q several times over). Pass v = omega = 0 when the speeds are unknown.
double motionDuration(double ds, double dtheta, double dt, double v = 0.0, double omega = 0.0);

/// @brief Sensor origin c in the map frame for robot pose (x, y, theta) and mount s (base frame).
Eigen::Vector3d sensorOrigin(const Eigen::Vector3d& pose, const Eigen::Vector3d& sensor_offset);

/// @brief Observation model h (corrected eq. A.11, see file comment): (range, bearing,
/// elevation) of landmark f; optional Jacobians Hv = dh/dx_v (3x3), Hf = dh/df (3x3).
Eigen::Vector3d observe(const Eigen::Vector3d& pose, const Eigen::Vector3d& landmark,
                        const Eigen::Vector3d& sensor_offset, Eigen::Matrix3d* Hv = nullptr,
                        Eigen::Matrix3d* Hf = nullptr);

/// @brief Feature initialisation eq. A.24-A.25 (corrected for the sensor mount): landmark
/// from pose and measurement z; optional Jacobians Gv = df/dx_v and Gz = df/dz.
Eigen::Vector3d inverseObserve(const Eigen::Vector3d& pose, const Eigen::Vector3d& z,
                               const Eigen::Vector3d& sensor_offset, Eigen::Matrix3d* Gv = nullptr,
                               Eigen::Matrix3d* Gz = nullptr);

/// @brief Range/bearing/elevation of a point p given in the base frame as seen from the
/// sensor origin s, with its covariance propagated from the point covariance (J C J^T).
Eigen::Vector3d pointToMeasurement(const Eigen::Vector3d& point_base,
                                   const Eigen::Vector3d& sensor_offset,
                                   const Eigen::Matrix3d& point_cov, Eigen::Matrix3d* meas_cov);

}  // namespace slam
}  // namespace coop_mapping
