#include "coop_mapping/sim/rosi_scanner.h"

#include <cmath>
#include <limits>

namespace coop_mapping {
namespace sim {

namespace {
Lms200Config noiseConfig(const RosiConfig& c) {
  Lms200Config l;
  l.max_range = c.max_range;
  l.sigma = c.sigma;
  l.systematic_max = c.systematic_max;
  l.range_resolution = c.range_resolution;
  return l;
}
}  // namespace

int RosiConfig::pointsPerLine() const {
  return static_cast<int>(std::lround(cone / resolution)) + 1;
}

int RosiConfig::linesPerScan() const {
  return std::max(1,
                  static_cast<int>(std::lround(scan_angle / std::abs(rotation_speed) * line_rate)));
}

RosiScanner::RosiScanner(const RosiConfig& cfg, uint32_t seed)
    : cfg_(cfg), noise_(noiseConfig(cfg), seed) {}

Eigen::Vector3d RosiScanner::direction(double a, double b) {
  return Eigen::Vector3d(std::cos(a), std::sin(a) * std::cos(b), std::sin(a) * std::sin(b));
}

double RosiScanner::betaAt(double beta_start, int i) const {
  const int n = cfg_.pointsPerLine();
  return beta_start + (n > 1 ? static_cast<double>(i) / (n - 1) : 0.0) * cfg_.rotation_speed *
                          cfg_.line_duration;
}

void RosiScanner::scanLine(const World& world, const Eigen::Isometry3d& T, double beta_start,
                           const std::vector<Primitive>* extra, RosiLineScan* out) {
  const int n = cfg_.pointsPerLine();
  out->rotation_angle = beta_start;
  out->ranges.resize(n);
  out->intensities.resize(n);
  const Eigen::Vector3d o = T.translation();
  const Eigen::Matrix3d R = T.linear();
  // Primitives the scanner can see (once per line; the cone is about the rosi x axis).
  const Eigen::Vector2d fwd(R(0, 0), R(1, 0));  // every beam has x >= 0 in the rosi frame
  prims_ = world.visiblePrimitives(o, fwd, cfg_.max_range, extra);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = R * direction(alpha(i), betaAt(beta_start, i));
    const RayHit h = world.castRay3d(o, d, cfg_.max_range, prims_);
    if (!h.hit()) {
      out->ranges[i] = std::numeric_limits<float>::infinity();
      out->intensities[i] = 0.0f;
    } else {
      out->ranges[i] = noise_.apply(h.range);
      out->intensities[i] = static_cast<float>(remission(h.material));
    }
  }
}

void RosiScanner::fullScan(const World& world, const Eigen::Isometry3d& T, double beta0,
                           const std::vector<Primitive>* extra, std::vector<RosiLineScan>* lines) {
  const int m = cfg_.linesPerScan();
  lines->resize(m);
  for (int k = 0; k < m; ++k) {
    RosiLineScan& l = (*lines)[k];
    l.line_index = static_cast<uint32_t>(k);
    l.time_offset = k / cfg_.line_rate;
    scanLine(world, T, beta0 + cfg_.rotation_speed * l.time_offset, extra, &l);
  }
}

}  // namespace sim
}  // namespace coop_mapping
