// Helpers for the exploration gtests: ASCII grids and a tiny segment world with ray casting
// (the ground truth that scan insertion and the ROS-free exploration runs are checked against).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <string>
#include <vector>

#include "coop_mapping/exploration/occupancy_grid.h"

namespace coop_mapping {
namespace exploration {
namespace testing_util {

/// Grid from ASCII rows: '.' open, '#' occupied, '?' unknown. Row r of `rows` is grid row
/// y = r (the picture is upside down w.r.t. the world, which does not matter for the tests).
inline OccupancyGrid asciiGrid(const std::vector<std::string>& rows, double resolution = 1.0) {
  GridParams p;
  p.height = static_cast<int>(rows.size());
  p.width = static_cast<int>(rows.front().size());
  p.resolution = resolution;
  p.origin_x = 0.0;
  p.origin_y = 0.0;
  OccupancyGrid g(p);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const char c = rows[y][x];
      g.setLogOdds(x, y, c == '.' ? -1.0f : (c == '#' ? 1.0f : 0.0f));
    }
  return g;
}

/// Parameters of a w x h grid of `res` m cells with its origin at (0, 0).
inline GridParams gridParams(int w, int h, double res) {
  GridParams p;
  p.width = w;
  p.height = h;
  p.resolution = res;
  p.origin_x = 0.0;
  p.origin_y = 0.0;
  return p;
}

/// Linear congruential generator: the same sequence everywhere, for random test grids.
struct Lcg {
  uint32_t seed;
  /// The next value in [0, 100).
  uint32_t percent() {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 16) % 100u;
  }
};

/// Fully open (or unknown) grid with origin 0.
inline OccupancyGrid uniformGrid(int w, int h, double res, float value) {
  OccupancyGrid g(gridParams(w, h, res));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) g.setLogOdds(x, y, value);
  return g;
}

struct Segment {
  Point2D a, b;
};

/// A floor plan made of wall segments.
struct SegmentWorld {
  std::vector<Segment> walls;
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;

  void box(double x0, double y0, double x1, double y1) {
    walls.push_back({{x0, y0}, {x1, y0}});
    walls.push_back({{x1, y0}, {x1, y1}});
    walls.push_back({{x1, y1}, {x0, y1}});
    walls.push_back({{x0, y1}, {x0, y0}});
  }
  void wall(double x0, double y0, double x1, double y1) { walls.push_back({{x0, y0}, {x1, y1}}); }

  /// Range along a ray (infinity if nothing within max_range).
  double cast(const Point2D& o, double angle, double max_range) const {
    const double dx = std::cos(angle), dy = std::sin(angle);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& s : walls) {
      const double ex = s.b.x - s.a.x, ey = s.b.y - s.a.y;
      const double den = dx * ey - dy * ex;
      if (std::fabs(den) < 1e-12) continue;
      const double t = ((s.a.x - o.x) * ey - (s.a.y - o.y) * ex) / den;
      const double u = ((s.a.x - o.x) * dy - (s.a.y - o.y) * dx) / den;
      if (t > 1e-9 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    return best <= max_range ? best : std::numeric_limits<double>::infinity();
  }

  LaserScan2D scan(const Pose2D& pose, int beams, double fov, double max_range) const {
    LaserScan2D s;
    s.angle_min = -fov / 2.0;
    s.angle_increment = beams > 1 ? fov / (beams - 1) : 0.0;
    s.range_max = max_range;
    s.ranges.resize(beams);
    for (int i = 0; i < beams; ++i) {
      const double r = cast(Point2D{pose.x, pose.y},
                            pose.theta + s.angle_min + i * s.angle_increment, max_range);
      s.ranges[i] =
          std::isfinite(r) ? static_cast<float>(r) : std::numeric_limits<float>::infinity();
    }
    return s;
  }

  double clearance(const Point2D& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& s : walls) {
      const double ex = s.b.x - s.a.x, ey = s.b.y - s.a.y;
      const double l2 = ex * ex + ey * ey;
      double t = l2 > 0 ? ((p.x - s.a.x) * ex + (p.y - s.a.y) * ey) / l2 : 0.0;
      t = std::max(0.0, std::min(1.0, t));
      best = std::min(best, std::hypot(p.x - (s.a.x + t * ex), p.y - (s.a.y + t * ey)));
    }
    return best;
  }

  /// Ground-truth free mask on the grid's layout: cells reachable from `start` whose centre is
  /// more than `margin` from every wall (flood fill, 4-connected, not crossing walls).
  std::vector<uint8_t> freeMask(const OccupancyGrid& grid, const Point2D& start,
                                double margin) const {
    const int w = grid.width(), h = grid.height();
    std::vector<uint8_t> ok(static_cast<size_t>(w) * h, 0), out(ok.size(), 0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Point2D c = grid.cellToWorld(Cell{x, y});
        ok[grid.index(x, y)] =
            c.x > min_x && c.x < max_x && c.y > min_y && c.y < max_y && clearance(c) > margin;
      }
    const Cell s = grid.worldToCell(start);
    std::queue<Cell> q;
    q.push(s);
    out[grid.index(s.x, s.y)] = 1;
    while (!q.empty()) {
      const Cell c = q.front();
      q.pop();
      const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const Cell n{c.x + dx[k], c.y + dy[k]};
        if (!grid.inBounds(n) || !ok[grid.index(n.x, n.y)] || out[grid.index(n.x, n.y)]) continue;
        // do not leak through a wall between two free cell centres
        const Point2D a = grid.cellToWorld(c), b = grid.cellToWorld(n);
        const double ang = std::atan2(b.y - a.y, b.x - a.x);
        if (std::isfinite(cast(a, ang, distance(a, b)))) continue;
        out[grid.index(n.x, n.y)] = 1;
        q.push(n);
      }
    }
    return out;
  }
};

}  // namespace testing_util
}  // namespace exploration
}  // namespace coop_mapping
