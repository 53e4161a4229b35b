#include "coop_mapping/sim/diff_drive.h"

#include <algorithm>
#include <cmath>

namespace coop_mapping {
namespace sim {

void wheelsToTwist(const WheelSpeeds& u, double D, double* v, double* w) {
  *v = 0.5 * (u.left + u.right);  // eq. A.4
  *w = (u.right - u.left) / D;
}

WheelSpeeds twistToWheels(double v, double w, double D) {
  return WheelSpeeds{v + 0.5 * w * D, v - 0.5 * w * D};
}

Pose2 integrateA5(const Pose2& p, double v, double w, double dt) {
  const double eps = dt * w;
  Pose2 q;
  q.x = p.x + dt * v * std::cos(p.theta + 0.5 * eps);  // eq. A.5
  q.y = p.y + dt * v * std::sin(p.theta + 0.5 * eps);
  q.theta = wrapAngle(p.theta + dt * w);
  return q;
}

void jacobiansA5(const Pose2& p, double v, double w, double dt, Eigen::Matrix3d* F,
                 Eigen::Matrix<double, 3, 2>* G) {
  const double a = p.theta + 0.5 * dt * w;
  const double c = std::cos(a), s = std::sin(a);
  if (F) {
    *F << 1, 0, -dt * v * s,  //
        0, 1, dt * v * c,     //
        0, 0, 1;
  }
  if (G) {
    *G << dt * c, -0.5 * dt * dt * v * s,  //
        dt * s, 0.5 * dt * dt * v * c,     //
        0, dt;
  }
}

Eigen::Matrix2d controlCovarianceA8(double sigma_v, double D) {
  Eigen::Matrix2d U = Eigen::Matrix2d::Zero();
  U(0, 0) = 0.5 * sigma_v * sigma_v;  // eq. A.8
  U(1, 1) = 2.0 * sigma_v * sigma_v / (D * D);
  return U;
}

DiffDrive::DiffDrive(const DiffDriveConfig& cfg, uint32_t seed) : cfg_(cfg), rng_(seed) {}

void DiffDrive::limit(double* v, double* w) const {
  *w = std::clamp(*w, -cfg_.max_angular, cfg_.max_angular);
  WheelSpeeds u = twistToWheels(*v, *w, cfg_.wheel_distance);
  const double m = std::max(std::abs(u.left), std::abs(u.right));
  if (m > cfg_.max_speed) {
    // Scale both wheels: the path curvature is kept, the speed drops.
    const double k = cfg_.max_speed / m;
    u.left *= k;
    u.right *= k;
  }
  wheelsToTwist(u, cfg_.wheel_distance, v, w);
}

WheelSpeeds DiffDrive::measure(const WheelSpeeds& t) {
  return WheelSpeeds{t.right + cfg_.wheel_sigma * gauss_(rng_),
                     t.left + cfg_.wheel_sigma * gauss_(rng_)};
}

void DiffDrive::odometryStep(const WheelSpeeds& m, double dt) {
  double v, w;
  wheelsToTwist(m, cfg_.wheel_distance, &v, &w);
  Eigen::Matrix3d F;
  Eigen::Matrix<double, 3, 2> G;
  jacobiansA5(odom_, v, w, dt, &F, &G);
  // eq. A.6 with U of eq. A.8 (G maps (v, w) to the pose; U is the (v, w) covariance).
  cov_ = F * cov_ * F.transpose() +
         G * controlCovarianceA8(cfg_.wheel_sigma, cfg_.wheel_distance) * G.transpose();
  odom_ = integrateA5(odom_, v, w, dt);
  v_ = v;
  w_ = w;
}

}  // namespace sim
}  // namespace coop_mapping
