// Differential-drive vehicle model of appendix A.3.1 (ROS-free).
#pragma once

#include <Eigen/Core>
#include <random>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim {

/// Wheel velocities (m/s at the wheel rim): u_r right, u_l left (eq. A.7).
struct WheelSpeeds {
  double right = 0.0;
  double left = 0.0;
};

/// @brief Robot velocities from wheel speeds, eq. A.4: v = (u_l + u_r) / 2, w = (u_r - u_l) / D.
void wheelsToTwist(const WheelSpeeds& u, double wheel_distance, double* v, double* w);
/// @brief Inverse of eq. A.4: u_r = v + w D / 2, u_l = v - w D / 2.
WheelSpeeds twistToWheels(double v, double w, double wheel_distance);

/// @brief One discrete step of eq. A.5: x += dT v cos(theta + eps/2), y += dT v sin(theta +
/// eps/2), theta += dT w, with eps = dT w the heading change of the step (the thesis leaves
/// eps undefined; this midpoint form is the usual reading).
Pose2 integrateA5(const Pose2& p, double v, double w, double dt);

/// @brief Jacobians of eq. A.5 for the covariance update of eq. A.6: F = d f / d x and
/// G = d f / d (v, w).
void jacobiansA5(const Pose2& p, double v, double w, double dt, Eigen::Matrix3d* F,
                 Eigen::Matrix<double, 3, 2>* G);

/// @brief Covariance U of (v, w) for independent wheel noise sigma_v, eq. A.8:
/// diag(sigma_v^2 / 2, 2 sigma_v^2 / D^2).
Eigen::Matrix2d controlCovarianceA8(double sigma_v, double wheel_distance);

/// Parameters of the simulated drive.
struct DiffDriveConfig {
  double wheel_distance = 0.50;  ///< D, from the URDF
  double max_speed = 1.2;        ///< |v| and each |u| limit (thesis 3.3.1: up to 1.2 m/s)
  double max_angular = 1.5;      ///< |w| limit (rad/s)
  double wheel_sigma = 0.02;     ///< sigma_v of eq. A.8: per-wheel std of the encoder speed (m/s)
};

/// The simulated drive: the true pose follows the (limited) command exactly; odometry
/// integrates encoder wheel speeds = true + N(0, sigma_v^2) per step (eq. A.8), and carries
/// the first-order covariance of eq. A.6.
class DiffDrive {
 public:
  DiffDrive(const DiffDriveConfig& cfg, uint32_t seed);

  /// @brief Limits a commanded twist: wheel speeds within max_speed, |w| <= max_angular.
  void limit(double* v, double* w) const;
  /// @brief Noisy encoder wheel speeds for the true wheel speeds (eq. A.8).
  WheelSpeeds measure(const WheelSpeeds& truth);
  /// @brief Advances the odometry pose and covariance by one step with measured speeds.
  void odometryStep(const WheelSpeeds& measured, double dt);

  const Pose2& odomPose() const { return odom_; }
  const Eigen::Matrix3d& odomCovariance() const { return cov_; }
  double odomV() const { return v_; }
  double odomW() const { return w_; }
  const DiffDriveConfig& config() const { return cfg_; }

 private:
  DiffDriveConfig cfg_;
  std::mt19937 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  Pose2 odom_;
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();
  double v_ = 0.0, w_ = 0.0;
};

}  // namespace sim
}  // namespace coop_mapping
