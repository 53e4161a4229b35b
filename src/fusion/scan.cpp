// Scan data helpers: the homogeneous transformation of thesis 6.5.4, the scan-order
// triangulation of organized range images (6.5.3, Fig. 6.28; used when a scan arrives without
// its own mesh) and the range image rebuilt from a dense cloud and its validity mask.
#include "coop_mapping/fusion/scan.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
double norm(const ColoredPoint& a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }
}  // namespace

std::vector<std::array<uint32_t, 3>> triangulateOrganized(const std::vector<ColoredPoint>& points,
                                                          uint32_t width, uint32_t height,
                                                          const OrganizedMeshOptions& o) {
  std::vector<std::array<uint32_t, 3>> tris;
  if (width < 2 || height < 2 || static_cast<size_t>(width) * height != points.size()) return tris;
  // Ranges in the sensor frame (the scanner at the origin); NaN for invalid cells.
  std::vector<float> range(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    range[i] = points[i].finite() ? static_cast<float>(norm(points[i]))
                                  : std::numeric_limits<float>::quiet_NaN();
  const float base = static_cast<float>(o.jump_base), factor = static_cast<float>(o.jump_factor);
  auto edge = [&](uint32_t a, uint32_t b) {
    const float ra = range[a], rb = range[b];  // NaN compares false
    return std::abs(ra - rb) <= base + factor * std::min(ra, rb);
  };
  auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
    if (!edge(a, b) || !edge(b, c) || !edge(a, c)) return;
    const Eigen::Vector3f pa(points[a].x, points[a].y, points[a].z);
    const Eigen::Vector3f pb(points[b].x, points[b].y, points[b].z);
    const Eigen::Vector3f pc(points[c].x, points[c].y, points[c].z);
    // Normal towards the scanner: (b - a) x (c - a) . (origin - a) > 0 (Fig. 6.28's order).
    if ((pb - pa).cross(pc - pa).dot(-pa) >= 0.f)
      tris.push_back({a, b, c});
    else
      tris.push_back({a, c, b});
  };
  tris.reserve(static_cast<size_t>(width - 1) * (height - 1) * 2);
  for (uint32_t r = 0; r + 1 < height; ++r) {
    for (uint32_t c = 0; c + 1 < width; ++c) {
      const uint32_t i00 = r * width + c, i01 = i00 + 1, i10 = i00 + width, i11 = i10 + 1;
      add(i00, i10, i01);
      add(i01, i10, i11);
    }
  }
  return tris;
}

bool organizeScan(const std::vector<ColoredPoint>& dense, uint32_t width, uint32_t height,
                  const std::vector<uint8_t>& mask, std::vector<ColoredPoint>* organized,
                  std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  const size_t cells = static_cast<size_t>(width) * height;
  if (cells == 0)
    return fail("image layout " + std::to_string(width) + " x " + std::to_string(height) +
                " has no cells");
  if (mask.size() != (cells + 7) / 8)
    return fail("image_mask has " + std::to_string(mask.size()) + " bytes, " +
                std::to_string((cells + 7) / 8) + " expected for " + std::to_string(width) + " x " +
                std::to_string(height) + " cells");
  size_t set = 0;
  for (uint8_t b : mask) set += static_cast<size_t>(__builtin_popcount(b));
  if (set != dense.size())
    return fail("image_mask marks " + std::to_string(set) + " cells, the cloud has " +
                std::to_string(dense.size()) + " points");
  ColoredPoint invalid;
  invalid.x = invalid.y = invalid.z = std::numeric_limits<float>::quiet_NaN();
  organized->assign(cells, invalid);
  size_t next = 0;
  for (size_t k = 0; k < cells; ++k)
    if ((mask[k / 8] >> (k % 8)) & 1u) (*organized)[k] = dense[next++];
  return true;
}

bool validPose(const Eigen::Isometry3d& pose) {
  if (!pose.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = pose.linear();
  return (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-3 && R.determinant() > 0;
}

}  // namespace fusion
}  // namespace coop_mapping
