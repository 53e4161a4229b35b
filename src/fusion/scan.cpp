// Scan data helpers: the homogeneous transformation of thesis 6.5.4 and the triangulation of
// organized range images (used when a scan arrives without its own mesh).
#include "coop_mapping/fusion/scan.h"

#include <cmath>

namespace coop_mapping {
namespace fusion {

bool ColoredPoint::finite() const {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

Eigen::Matrix4d homogeneousTransform(const Eigen::Isometry3d& pose) {
  // T = [R t; 0 1] (6.5.4); R the slave's orientation, t its position (the thesis' "3x3
  // translation vector" is a typo for a 3x1 vector).
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = pose.linear();
  T.block<3, 1>(0, 3) = pose.translation();
  return T;
}

std::vector<ColoredPoint> transformPoints(const std::vector<ColoredPoint>& points,
                                          const Eigen::Matrix4d& T, bool keep_invalid) {
  std::vector<ColoredPoint> out;
  out.reserve(points.size());
  const Eigen::Matrix3d R = T.block<3, 3>(0, 0);
  const Eigen::Vector3d t = T.block<3, 1>(0, 3);
  for (const auto& p : points) {
    if (!p.finite()) {
      if (keep_invalid) out.push_back(p);
      continue;
    }
    const Eigen::Vector3d q = R * Eigen::Vector3d(p.x, p.y, p.z) + t;
    ColoredPoint c = p;
    c.x = static_cast<float>(q.x());
    c.y = static_cast<float>(q.y());
    c.z = static_cast<float>(q.z());
    out.push_back(c);
  }
  return out;
}

namespace {
double dist(const ColoredPoint& a, const ColoredPoint& b) {
  const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}
double norm(const ColoredPoint& a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }
}  // namespace

std::vector<std::array<uint32_t, 3>> triangulateOrganized(const std::vector<ColoredPoint>& points,
                                                          uint32_t width, uint32_t height,
                                                          double max_edge, double max_edge_ratio) {
  std::vector<std::array<uint32_t, 3>> tris;
  if (width < 2 || height < 2 || static_cast<size_t>(width) * height != points.size()) return tris;
  // Sensor-frame ranges: an edge longer than max_edge_ratio * range spans a depth jump.
  auto ok = [&](uint32_t a, uint32_t b, uint32_t c) {
    const auto &pa = points[a], &pb = points[b], &pc = points[c];
    if (!pa.finite() || !pb.finite() || !pc.finite()) return false;
    const double r = std::min({norm(pa), norm(pb), norm(pc)});
    const double lim = std::min(max_edge, std::max(0.02, max_edge_ratio * r));
    return dist(pa, pb) < lim && dist(pb, pc) < lim && dist(pa, pc) < lim;
  };
  for (uint32_t r = 0; r + 1 < height; ++r) {
    for (uint32_t c = 0; c + 1 < width; ++c) {
      const uint32_t i00 = r * width + c, i01 = i00 + 1, i10 = i00 + width, i11 = i10 + 1;
      if (ok(i00, i10, i01)) tris.push_back({i00, i10, i01});
      if (ok(i01, i10, i11)) tris.push_back({i01, i10, i11});
    }
  }
  return tris;
}

bool validPose(const Eigen::Isometry3d& pose) {
  if (!pose.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = pose.linear();
  return (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-3 && R.determinant() > 0;
}

}  // namespace fusion
}  // namespace coop_mapping
