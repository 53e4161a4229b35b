#include "coop_mapping/protocol/edge_map.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

namespace coop_mapping {
namespace protocol {

std::pair<int, int> GridMap::cellOf(double x, double y) const {
  return {static_cast<int>(std::floor((x - origin_x) / resolution)),
          static_cast<int>(std::floor((y - origin_y) / resolution))};
}

std::pair<double, double> GridMap::centre(int x, int y) const {
  return {origin_x + (x + 0.5) * resolution, origin_y + (y + 0.5) * resolution};
}

std::vector<std::pair<int, int>> bresenham(int x0, int y0, int x1, int y1) {
  std::vector<std::pair<int, int>> out;
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  out.reserve(static_cast<size_t>(std::max(dx, -dy)) + 1);
  while (true) {
    out.emplace_back(x0, y0);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
  return out;
}

EdgeMapData extractEdgeMap(const GridMap& g, double sx, double sy, double stheta,
                           const EdgeMapOptions& o) {
  EdgeMapData e;
  e.resolution = g.resolution;
  e.scan_x = sx;
  e.scan_y = sy;
  e.scan_theta = stheta;
  e.sensor_range = o.sensor_range;
  const auto [cx, cy] = g.cellOf(sx, sy);
  if (!g.inside(cx, cy) || g.cells.size() != static_cast<size_t>(g.width) * g.height) return e;
  // One ray per cell on the range circle: every cell within range is on some ray.
  const int r_cells = std::max(1, static_cast<int>(std::ceil(o.sensor_range / g.resolution)));
  const int rays = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * r_cells * 1.5)));
  std::set<std::pair<int, int>> obstacle_cells, free_cells;
  auto isFree = [&](int x, int y) {
    const int v = g.at(x, y);
    return v >= 0 && v <= o.free_threshold;
  };
  // The receiver traces Bresenham from the scanning cell straight to each end; that line is
  // not always a prefix of our longer ray, so an end is kept only if its own line crosses
  // free cells alone (otherwise we step back along the ray to one that does).
  auto clean = [&](int x, int y, bool end_free) {
    const auto l = bresenham(cx, cy, x, y);
    for (size_t i = 0; i + 1 < l.size(); ++i) {
      if (!g.inside(l[i].first, l[i].second) || !isFree(l[i].first, l[i].second)) return false;
    }
    return !end_free || isFree(x, y);
  };
  for (int k = 0; k < rays; ++k) {
    const double a = stheta + 2.0 * M_PI * k / rays;
    const int tx = cx + static_cast<int>(std::lround(r_cells * std::cos(a)));
    const int ty = cy + static_cast<int>(std::lround(r_cells * std::sin(a)));
    const auto line = bresenham(cx, cy, tx, ty);
    size_t last = 0;  // index of the last free cell of the ray
    bool hit = false;
    for (size_t i = 1; i < line.size(); ++i) {
      const auto [x, y] = line[i];
      if (!g.inside(x, y)) break;
      const int v = g.at(x, y);
      if (v >= o.occupied_threshold) {
        hit = clean(x, y, false);
        if (hit) obstacle_cells.insert({x, y});
        break;
      }
      if (v < 0 || v > o.free_threshold) break;  // unknown or uncertain: seen free up to here
      last = i;
    }
    if (hit) continue;
    while (last > 0 && !clean(line[last].first, line[last].second, true)) --last;
    if (last > 0) free_cells.insert(line[last]);
  }
  for (const auto& c : obstacle_cells) {
    const auto [x, y] = g.centre(c.first, c.second);
    e.obstacles.push_back({x, y});
  }
  for (const auto& c : free_cells) {
    const auto [x, y] = g.centre(c.first, c.second);
    e.free_ends.push_back({x, y});
  }
  return e;
}

size_t reconstructEdgeMap(const EdgeMapData& e, GridMap* g) {
  if (!g || g->width <= 0 || g->height <= 0 ||
      g->cells.size() != static_cast<size_t>(g->width) * g->height) {
    return 0;
  }
  const auto [cx, cy] = g->cellOf(e.scan_x, e.scan_y);
  size_t written = 0;
  auto setCell = [&](int x, int y, int8_t v) {
    if (!g->inside(x, y)) return;
    g->at(x, y) = v;
    ++written;
  };
  // Free space first (every ray), then the obstacle ends, so a ray grazing another ray's
  // obstacle cell cannot erase it.
  auto trace = [&](const Point2& p, bool include_end) {
    const auto [tx, ty] = g->cellOf(p.x, p.y);
    const auto line = bresenham(cx, cy, tx, ty);
    const size_t n = include_end ? line.size() : line.size() - 1;
    for (size_t i = 0; i < n; ++i) setCell(line[i].first, line[i].second, 0);
  };
  for (const auto& p : e.obstacles) trace(p, false);
  for (const auto& p : e.free_ends) trace(p, true);
  for (const auto& p : e.obstacles) {
    const auto [x, y] = g->cellOf(p.x, p.y);
    setCell(x, y, 100);
  }
  return written;
}

size_t edgeMapWireBytes(const EdgeMapData& e, size_t frame_id_length) {
  // Header (seq 4 + stamp 8 + frame_id 4+n) + resolution 4 + Pose2D 24 + sensor_range 4 +
  // two Point32[] (4 + 12 each).
  return 4 + 8 + 4 + frame_id_length + 4 + 24 + 4 + 4 + 12 * e.obstacles.size() + 4 +
         12 * e.free_ends.size();
}

size_t gridWireBytes(const GridMap& g, size_t frame_id_length) {
  // Header + MapMetaData (time 8, resolution 4, width 4, height 4, Pose 56) + int8[] (4 + n).
  return 4 + 8 + 4 + frame_id_length + 8 + 4 + 4 + 4 + 56 + 4 + g.cells.size();
}

}  // namespace protocol
}  // namespace coop_mapping
