// Laser robot detector (thesis 5.3.2 with the triangle geometry of Alg. 5.1); see header.
#include "coop_mapping/rosi/laser_detector.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace coop_mapping {
namespace rosi {

Eigen::Vector2d fitCircleCentre(const std::vector<Eigen::Vector2d>& pts, double radius) {
  if (pts.empty()) return Eigen::Vector2d::Zero();
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& p : pts) m += p;
  m /= static_cast<double>(pts.size());
  if (m.norm() < 1e-9) return m;
  // Start behind the visible surface, seen from the observer at the origin.
  Eigen::Vector2d c = m + m.normalized() * radius * (M_PI / 4.0);
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
    Eigen::Vector2d Jtr = Eigen::Vector2d::Zero();
    for (const auto& p : pts) {
      const Eigen::Vector2d d = c - p;
      const double dn = d.norm();
      if (dn < 1e-9) continue;
      const Eigen::Vector2d J = d / dn;  // d(|c - p| - r)/dc
      JtJ += J * J.transpose();
      Jtr += J * (dn - radius);
    }
    // Points on a short arc constrain the centre weakly along the arc: a small damping
    // keeps the step well posed.
    JtJ += 1e-6 * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d step = JtJ.ldlt().solve(Jtr);
    c -= step;
    if (step.norm() < 1e-7) break;
  }
  return c;
}

std::vector<Eigen::Vector3d> detectBeacons(const RangeImage& img,
                                           const Eigen::Isometry3d& base_from_rosi,
                                           const BeaconLayout& layout,
                                           const BeaconDetectorConfig& config) {
  std::vector<Eigen::Vector3d> bright;
  for (size_t k = 0; k < img.size(); ++k) {
    if (!img.valid[k] || img.intensities[k] < config.intensity_threshold) continue;
    if (img.ranges[k] > config.max_range) continue;
    bright.push_back(base_from_rosi * img.points[k].cast<double>());
  }
  // Euclidean clustering (few hundred points: the quadratic flood is cheaper than a k-d tree).
  std::vector<int> cluster(bright.size(), -1);
  std::vector<std::vector<size_t>> clusters;
  const double r2 = config.cluster_radius * config.cluster_radius;
  for (size_t s = 0; s < bright.size(); ++s) {
    if (cluster[s] >= 0) continue;
    const int id = static_cast<int>(clusters.size());
    clusters.emplace_back();
    std::vector<size_t> stack{s};
    cluster[s] = id;
    while (!stack.empty()) {
      const size_t a = stack.back();
      stack.pop_back();
      clusters[id].push_back(a);
      for (size_t b = 0; b < bright.size(); ++b) {
        if (cluster[b] < 0 && (bright[a] - bright[b]).squaredNorm() <= r2) {
          cluster[b] = id;
          stack.push_back(b);
        }
      }
    }
  }
  std::vector<Eigen::Vector3d> centres;
  for (const auto& cl : clusters) {
    if (static_cast<int>(cl.size()) < config.min_points) continue;
    std::vector<Eigen::Vector2d> xy;
    double z = 0.0;
    for (size_t k : cl) {
      xy.emplace_back(bright[k].x(), bright[k].y());
      z += bright[k].z();
    }
    // The observer is at the base origin only approximately (the RoSi sits ahead of it);
    // fit the circle in coordinates centred on the scanner so "seen from the origin" holds.
    const Eigen::Vector2d o(base_from_rosi.translation().x(), base_from_rosi.translation().y());
    for (auto& p : xy) p -= o;
    const Eigen::Vector2d c = fitCircleCentre(xy, layout.radius) + o;
    centres.emplace_back(c.x(), c.y(), z / static_cast<double>(cl.size()));
  }
  return centres;
}

std::optional<DetectedPose> poseFromBeacons(const std::vector<Eigen::Vector2d>& centres,
                                            const BeaconLayout& layout,
                                            const BeaconDetectorConfig& config,
                                            std::string* error) {
  if (centres.size() != 3) {
    if (error) *error = "laser detector needs 3 beacons, found " + std::to_string(centres.size());
    return std::nullopt;
  }
  // Alg. 5.1 line 5: the axle base is the pair whose distance best matches left-right.
  const double axle = (layout.left - layout.right).norm();
  int best = -1;
  double best_err = 1e30;
  for (int k = 0; k < 3; ++k) {
    const double d = (centres[(k + 1) % 3] - centres[(k + 2) % 3]).norm();
    if (std::abs(d - axle) < best_err) best_err = std::abs(d - axle), best = k;
  }
  const Eigen::Vector2d head = centres[best];
  Eigen::Vector2d a = centres[(best + 1) % 3], b = centres[(best + 2) % 3];
  // Line 6: left and right from the side of the head (head ahead, left at +y).
  const Eigen::Vector2d mid = 0.5 * (a + b);
  const Eigen::Vector2d fwd = head - mid;
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  const Eigen::Vector2d layout_mid = 0.5 * (layout.left + layout.right);
  const Eigen::Vector2d layout_fwd = layout.head - layout_mid;
  const bool layout_left_is_plus = cross(layout_fwd, layout.left - layout_mid) > 0.0;
  if ((cross(fwd, a - mid) > 0.0) != layout_left_is_plus) std::swap(a, b);
  const Eigen::Vector2d left = a, right = b;
  // Triangle sides must match the layout.
  const double e1 = std::abs((left - right).norm() - axle);
  const double e2 = std::abs((head - left).norm() - (layout.head - layout.left).norm());
  const double e3 = std::abs((head - right).norm() - (layout.head - layout.right).norm());
  if (std::max({e1, e2, e3}) > config.side_tolerance) {
    if (error) {
      std::ostringstream s;
      s << "beacon triangle does not match the layout (side errors " << e1 << ", " << e2 << ", "
        << e3 << " m)";
      *error = s.str();
    }
    return std::nullopt;
  }
  // Lines 7-19: position = middle of the axle base, theta = atan2 of the head direction.
  double theta = std::atan2(fwd.y(), fwd.x()) - std::atan2(layout_fwd.y(), layout_fwd.x());
  // Refinement: least-squares 2D rigid fit (closed form) of the layout onto the centres.
  const Eigen::Vector2d src[3] = {layout.left, layout.right, layout.head};
  const Eigen::Vector2d dst[3] = {left, right, head};
  Eigen::Vector2d cs = (src[0] + src[1] + src[2]) / 3.0, cd = (dst[0] + dst[1] + dst[2]) / 3.0;
  double sxx = 0.0, sxy = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d p = src[k] - cs, q = dst[k] - cd;
    sxx += p.dot(q);
    sxy += cross(p, q);
  }
  const double theta_fit = std::atan2(sxy, sxx);
  // Keep Alg. 5.1's orientation unless the fit agrees (it always should with 3 good beacons).
  if (std::abs(std::remainder(theta_fit - theta, 2.0 * M_PI)) < 0.2) theta = theta_fit;
  const Eigen::Rotation2Dd R(theta);
  const Eigen::Vector2d t = cd - R * cs;
  DetectedPose pose;
  pose.x = t.x();
  pose.y = t.y();
  pose.theta = std::remainder(theta, 2.0 * M_PI);
  pose.beacons = {left, right, head};
  double ss = 0.0;
  for (int k = 0; k < 3; ++k) ss += (R * src[k] + t - dst[k]).squaredNorm();
  pose.rms = std::sqrt(ss / 3.0);
  return pose;
}

}  // namespace rosi
}  // namespace coop_mapping
