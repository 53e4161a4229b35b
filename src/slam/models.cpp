#include "coop_mapping/slam/models.h"

#include <algorithm>
#include <cmath>

namespace coop_mapping {
namespace slam {

bool isLandmarkClass(uint8_t cls) {
  return cls == kClassDoor || cls == kClassExtinguisher || cls == kClassDoorCorner ||
         cls == kClassPoint;
}

double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0) a += 2.0 * M_PI;
  return a - M_PI;
}

Eigen::Vector3d motionModel(const Eigen::Vector3d& pose, double ds, double dtheta,
                            Eigen::Matrix3d* F) {
  // eq. A.5 with v dT = ds, omega dT = dtheta and epsilon = dtheta (mid-point heading).
  const double a = pose(2) + 0.5 * dtheta;
  const double c = std::cos(a), s = std::sin(a);
  if (F) {
    *F << 1, 0, -ds * s,  //
        0, 1, ds * c,     //
        0, 0, 1;
  }
  return Eigen::Vector3d(pose(0) + ds * c, pose(1) + ds * s, wrapAngle(pose(2) + dtheta));
}

Eigen::Matrix3d processNoise(const Eigen::Vector3d& pose, double ds, double dtheta, double dt,
                             double sigma_v, double wheel_distance) {
  // eq. A.6-A.8: Q = G U G^T with G = d f_v / d(v, omega) and U = cov(v, omega).
  if (!(dt > 0)) return Eigen::Matrix3d::Zero();
  const double a = pose(2) + 0.5 * dtheta;
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix<double, 3, 2> G;
  G << dt * c, -0.5 * dt * ds * s,  //
      dt * s, 0.5 * dt * ds * c,    //
      0, dt;
  Eigen::Matrix2d U = Eigen::Matrix2d::Zero();
  U(0, 0) = 0.5 * sigma_v * sigma_v;
  U(1, 1) = 2.0 * sigma_v * sigma_v / (wheel_distance * wheel_distance);
  return G * U * G.transpose();
}

Eigen::Vector2d odometryIncrement(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const double dtheta = wrapAngle(to(2) - from(2));
  const double dx = to(0) - from(0), dy = to(1) - from(1);
  const double a = from(2) + 0.5 * dtheta;
  // Signed distance along the mid-point heading (exact for the arc model of eq. A.5).
  const double ds = dx * std::cos(a) + dy * std::sin(a);
  return Eigen::Vector2d(ds, dtheta);
}

double motionDuration(double ds, double dtheta, double dt, double v, double omega) {
  if (!(dt > 0)) return 0.0;
  constexpr double kStill = 1e-9;
  if (std::abs(ds) < kStill && std::abs(dtheta) < kStill) return 0.0;
  // Time the reported speeds need for the increment (the larger of the two estimates: one of
  // them may be ~0, e.g. ds when turning in place).
  double t_speed = 0.0;
  if (std::abs(v) > 1e-6) t_speed = std::max(t_speed, std::abs(ds) / std::abs(v));
  if (std::abs(omega) > 1e-6) t_speed = std::max(t_speed, std::abs(dtheta) / std::abs(omega));
  return t_speed > 0.0 ? std::min(dt, t_speed) : dt;
}

Eigen::Vector3d sensorOrigin(const Eigen::Vector3d& pose, const Eigen::Vector3d& so) {
  const double c = std::cos(pose(2)), s = std::sin(pose(2));
  return Eigen::Vector3d(pose(0) + so(0) * c - so(1) * s, pose(1) + so(0) * s + so(1) * c, so(2));
}

Eigen::Vector3d observe(const Eigen::Vector3d& pose, const Eigen::Vector3d& f,
                        const Eigen::Vector3d& so, Eigen::Matrix3d* Hv, Eigen::Matrix3d* Hf) {
  const Eigen::Vector3d d = f - sensorOrigin(pose, so);
  const double rho2 = d(0) * d(0) + d(1) * d(1);
  const double rho = std::sqrt(rho2);
  const double r2 = rho2 + d(2) * d(2);
  const double r = std::sqrt(r2);
  Eigen::Vector3d z(r, wrapAngle(std::atan2(d(1), d(0)) - pose(2)), std::atan2(d(2), rho));
  if (Hv || Hf) {
    Eigen::Matrix3d J;  // dh/dd
    J.row(0) = d.transpose() / r;
    J.row(1) << -d(1) / rho2, d(0) / rho2, 0;
    J.row(2) << -d(0) * d(2) / (rho * r2), -d(1) * d(2) / (rho * r2), rho / r2;
    if (Hf) *Hf = J;
    if (Hv) {
      const double c = std::cos(pose(2)), s = std::sin(pose(2));
      const Eigen::Vector3d dc_dth(-so(0) * s - so(1) * c, so(0) * c - so(1) * s, 0);
      Hv->col(0) = -J.col(0);
      Hv->col(1) = -J.col(1);
      Hv->col(2) = -J * dc_dth;
      (*Hv)(1, 2) -= 1.0;
    }
  }
  return z;
}

Eigen::Vector3d inverseObserve(const Eigen::Vector3d& pose, const Eigen::Vector3d& z,
                               const Eigen::Vector3d& so, Eigen::Matrix3d* Gv,
                               Eigen::Matrix3d* Gz) {
  // eq. A.25 with the sensor origin c instead of (x_v, y_v, z_v).
  const double a = pose(2) + z(1);
  const double ca = std::cos(a), sa = std::sin(a);
  const double ce = std::cos(z(2)), se = std::sin(z(2));
  const Eigen::Vector3d c = sensorOrigin(pose, so);
  const Eigen::Vector3d u(ca * ce, sa * ce, se);
  if (Gv) {
    const double ct = std::cos(pose(2)), st = std::sin(pose(2));
    *Gv << 1, 0, -so(0) * st - so(1) * ct - z(0) * sa * ce,  //
        0, 1, so(0) * ct - so(1) * st + z(0) * ca * ce,      //
        0, 0, 0;
  }
  if (Gz) {
    *Gz << ca * ce, -z(0) * sa * ce, -z(0) * ca * se,  //
        sa * ce, z(0) * ca * ce, -z(0) * sa * se,      //
        se, 0, z(0) * ce;
  }
  return c + z(0) * u;
}

Eigen::Vector3d pointToMeasurement(const Eigen::Vector3d& p, const Eigen::Vector3d& so,
                                   const Eigen::Matrix3d& point_cov, Eigen::Matrix3d* meas_cov) {
  // The pose is the identity: the base frame plays the map frame.
  Eigen::Matrix3d Hf;
  const Eigen::Vector3d z = observe(Eigen::Vector3d::Zero(), p, so, nullptr, &Hf);
  if (meas_cov) *meas_cov = Hf * point_cov * Hf.transpose();
  return z;
}

}  // namespace slam
}  // namespace coop_mapping
