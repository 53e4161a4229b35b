// Synthetic structured room + RoSi-like rotating line scanner (tests and benchmarks).
#include "coop_mapping/fusion/synthetic_room.h"

#include <cmath>
#include <limits>
#include <random>

namespace coop_mapping {
namespace fusion {

SyntheticRoom SyntheticRoom::standard() {
  SyntheticRoom room;
  room.boxes.push_back({{2.0, 1.5, 0.0}, {2.4, 1.9, 2.8}, {{180, 180, 60}}});  // pillar
  room.boxes.push_back({{5.5, 5.2, 0.0}, {7.2, 5.8, 1.2}, {{150, 90, 40}}});   // cabinet
  room.boxes.push_back({{6.0, 1.0, 0.0}, {6.7, 1.6, 0.7}, {{200, 40, 40}}});   // crate
  room.boxes.push_back({{0.0, 3.5, 0.9}, {0.3, 4.5, 1.5}, {{40, 160, 40}}});   // shelf on a wall
  return room;
}

OccupancyGrid2D SyntheticRoom::floorPlan(double resolution) const {
  OccupancyGrid2D g;
  g.resolution = resolution;
  const double t = wall_thickness;
  g.origin_x = -t;
  g.origin_y = -t;
  g.width = static_cast<uint32_t>(std::ceil((size_x + 2 * t) / resolution - 1e-9));
  g.height = static_cast<uint32_t>(std::ceil((size_y + 2 * t) / resolution - 1e-9));
  g.data.assign(static_cast<size_t>(g.width) * g.height, 0);
  for (uint32_t r = 0; r < g.height; ++r) {
    for (uint32_t c = 0; c < g.width; ++c) {
      const double x = g.origin_x + (c + 0.5) * resolution;
      const double y = g.origin_y + (r + 0.5) * resolution;
      bool occ = x < 0 || y < 0 || x > size_x || y > size_y;
      for (const auto& b : boxes)
        occ = occ || (x >= b.min.x() && x <= b.max.x() && y >= b.min.y() && y <= b.max.y());
      g.data[static_cast<size_t>(r) * g.width + c] = occ ? 100 : 0;
    }
  }
  return g;
}

double SyntheticRoom::raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                              std::array<uint8_t, 3>* color) const {
  const double inf = std::numeric_limits<double>::infinity();
  // Exit of the room's interior box (slab method): walls, floor, ceiling.
  const Eigen::Vector3d lo(0, 0, 0), hi(size_x, size_y, height);
  double best = inf;
  int face = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) continue;
    const double t = ((d[i] > 0 ? hi[i] : lo[i]) - o[i]) / d[i];
    if (t > 0 && t < best) {
      best = t;
      face = 2 * i + (d[i] > 0 ? 1 : 0);
    }
  }
  static const std::array<std::array<uint8_t, 3>, 6> kFaceColors = {{{{200, 200, 230}},
                                                                     {{230, 200, 200}},
                                                                     {{200, 230, 200}},
                                                                     {{230, 230, 190}},
                                                                     {{120, 120, 120}},
                                                                     {{245, 245, 245}}}};
  std::array<uint8_t, 3> col = face >= 0 ? kFaceColors[face] : std::array<uint8_t, 3>{{0, 0, 0}};
  // Entry into any box.
  for (const auto& b : boxes) {
    double t0 = 0.0, t1 = inf;
    bool hit = true;
    for (int i = 0; i < 3 && hit; ++i) {
      if (std::abs(d[i]) < 1e-12) {
        hit = o[i] >= b.min[i] && o[i] <= b.max[i];
        continue;
      }
      double a = (b.min[i] - o[i]) / d[i], c = (b.max[i] - o[i]) / d[i];
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
      hit = t0 <= t1;
    }
    if (hit && t0 > 1e-9 && t0 < best) {
      best = t0;
      col = b.color;
    }
  }
  if (color) *color = col;
  return best;
}

Scan syntheticScan(const SyntheticRoom& room, const Eigen::Isometry3d& sensor_pose,
                   const SyntheticScanOptions& o) {
  Scan scan;
  scan.pose = sensor_pose;
  scan.width = o.points_per_line;
  scan.height = o.lines;
  scan.points.resize(static_cast<size_t>(o.lines) * o.points_per_line);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.range_noise);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Vector3d origin = sensor_pose.translation();
  for (uint32_t l = 0; l < o.lines; ++l) {
    const double az = 2.0 * M_PI * l / o.lines;
    for (uint32_t j = 0; j < o.points_per_line; ++j) {
      const double el = o.min_elevation + (o.max_elevation - o.min_elevation) * j /
                                              std::max<uint32_t>(1, o.points_per_line - 1);
      const Eigen::Vector3d ds(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                               std::sin(el));
      std::array<uint8_t, 3> col{};
      const double r = room.raycast(origin, sensor_pose.linear() * ds, &col);
      ColoredPoint& p = scan.points[static_cast<size_t>(l) * o.points_per_line + j];
      if (!std::isfinite(r) || r > o.max_range) {
        p.x = p.y = p.z = nan;
        continue;
      }
      const double rn = r + (o.range_noise > 0 ? noise(rng) : 0.0);
      p.x = static_cast<float>(ds.x() * rn);
      p.y = static_cast<float>(ds.y() * rn);
      p.z = static_cast<float>(ds.z() * rn);
      p.r = col[0];
      p.g = col[1];
      p.b = col[2];
      p.intensity = static_cast<float>(std::max(0.05, 1.0 - r / 30.0));
    }
  }
  return scan;
}

}  // namespace fusion
}  // namespace coop_mapping
