// Occupancy grid with log-odds and Bresenham ray casting (thesis 4.2.1).
#include "coop_mapping/exploration/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

namespace coop_mapping {
namespace exploration {

OccupancyGrid::OccupancyGrid(const GridParams& params) : params_(params) {
  params_.width = std::max(1, params_.width);
  params_.height = std::max(1, params_.height);
  if (!(params_.resolution > 0.0)) params_.resolution = 0.2;
  if (!(params_.prior > 0.0 && params_.prior < 1.0)) params_.prior = 0.5;
  log_odds_.assign(static_cast<size_t>(params_.width) * params_.height, 0.0f);
}

Cell OccupancyGrid::worldToCell(const Point2D& p) const {
  return Cell{static_cast<int>(std::floor((p.x - params_.origin_x) / params_.resolution)),
              static_cast<int>(std::floor((p.y - params_.origin_y) / params_.resolution))};
}

Point2D OccupancyGrid::cellToWorld(const Cell& c) const {
  return Point2D{params_.origin_x + (c.x + 0.5) * params_.resolution,
                 params_.origin_y + (c.y + 0.5) * params_.resolution};
}

double OccupancyGrid::probability(int x, int y) const {
  const double l0 = std::log(params_.prior / (1.0 - params_.prior));
  const double l = l0 + log_odds_[index(x, y)];
  return 1.0 - 1.0 / (1.0 + std::exp(l));
}

std::vector<CellClass> OccupancyGrid::classes() const {
  std::vector<CellClass> out(log_odds_.size());
  for (size_t i = 0; i < log_odds_.size(); ++i) out[i] = classOf(log_odds_[i]);
  return out;
}

void OccupancyGrid::update(int idx, float delta) {
  float& l = log_odds_[idx];
  l = std::min(params_.log_odds_max, std::max(params_.log_odds_min, l + delta));
  // A cell that was observed must never fall back to "unknown" by coincidence of sums.
  if (l == 0.0f) l = delta > 0.0f ? 1e-3f : -1e-3f;
}

int OccupancyGrid::insertRay(const Point2D& from, const Point2D& to, bool hit) {
  return castRay(from, to, hit, false);
}

int OccupancyGrid::castRay(const Point2D& from, const Point2D& to, bool hit, bool skip_marked) {
  if (!std::isfinite(from.x) || !std::isfinite(from.y) || !std::isfinite(to.x) ||
      !std::isfinite(to.y))
    return 0;
  // Exact grid traversal (Amanatides & Woo): every cell the segment from -> to passes through,
  // from the true sensor origin rather than from cell centres (Bresenham between centres misses
  // cells near the origin). Cells outside the grid are skipped; the ray keeps going.
  const double inv = 1.0 / params_.resolution;
  const double gx = (from.x - params_.origin_x) * inv, gy = (from.y - params_.origin_y) * inv;
  const double ex = (to.x - params_.origin_x) * inv, ey = (to.y - params_.origin_y) * inv;
  int x = static_cast<int>(std::floor(gx)), y = static_cast<int>(std::floor(gy));
  const int bx = static_cast<int>(std::floor(ex)), by = static_cast<int>(std::floor(ey));
  const double dx = ex - gx, dy = ey - gy;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = dx != 0.0 ? std::fabs(1.0 / dx) : inf;
  const double tdy = dy != 0.0 ? std::fabs(1.0 / dy) : inf;
  double tmx = dx > 0 ? (x + 1 - gx) * tdx : (dx < 0 ? (gx - x) * tdx : inf);
  double tmy = dy > 0 ? (y + 1 - gy) * tdy : (dy < 0 ? (gy - y) * tdy : inf);
  const int w = params_.width, h = params_.height;
  const float miss = params_.log_odds_miss;
  int touched = 0;
  int steps = std::abs(bx - x) + std::abs(by - y);
  if (inBounds(x, y) && inBounds(bx, by)) {
    // Both ends inside: every crossed cell is (the grid is convex) -- branch-free stepping.
    int i = y * w + x;
    const int di_x = sx, di_y = sy * w;
    float* l = log_odds_.data();
    const uint8_t* m = mark_.empty() ? nullptr : mark_.data();
    const float lo = params_.log_odds_min;
    for (; steps > 0; --steps) {
      if (!skip_marked || !m[i]) {
        float v = std::max(lo, l[i] + miss);
        if (v == 0.0f) v = -1e-3f;
        l[i] = v;
        ++touched;
      }
      const bool step_x = tmx < tmy;
      i += step_x ? di_x : di_y;
      tmx += step_x ? tdx : 0.0;
      tmy += step_x ? 0.0 : tdy;
    }
  }
  for (; steps > 0; --steps) {
    if (static_cast<unsigned>(x) < static_cast<unsigned>(w) &&
        static_cast<unsigned>(y) < static_cast<unsigned>(h)) {
      const int i = y * w + x;
      if (!skip_marked || !mark_[i]) {
        update(i, miss);
        ++touched;
      }
    }
    if (tmx < tmy) {
      tmx += tdx;
      x += sx;
    } else {
      tmy += tdy;
      y += sy;
    }
  }
  if (inBounds(bx, by)) {
    update(index(bx, by), hit ? params_.log_odds_hit : miss);
    ++touched;
  }
  return touched;
}

int OccupancyGrid::insertScan(const Pose2D& sensor_pose, const LaserScan2D& scan,
                              double free_range) {
  if (!std::isfinite(sensor_pose.x) || !std::isfinite(sensor_pose.y) ||
      !std::isfinite(sensor_pose.theta))
    return 0;
  const double clear = free_range > 0.0 ? free_range : scan.range_max;
  const Point2D o{sensor_pose.x, sensor_pose.y};
  ends_.clear();
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (std::isnan(r) || r < scan.range_min) continue;
    const double a =
        sensor_pose.theta + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const bool hit = std::isfinite(r) && r < scan.range_max;
    const double d = hit ? r : clear;
    ends_.push_back(Beam{Point2D{o.x + d * std::cos(a), o.y + d * std::sin(a)}, hit});
  }
  insertBeams(o);
  return static_cast<int>(ends_.size());
}

void OccupancyGrid::insertBeams(const Point2D& origin) {
  // As OctoMap does: a cell that some beam of this scan hit is not also cleared by the other
  // beams of the same scan that graze it (the beams near a wall would otherwise erase it).
  if (mark_.size() != log_odds_.size()) mark_.assign(log_odds_.size(), 0);
  for (const auto& b : ends_) {
    if (!b.hit) continue;
    const Cell c = worldToCell(b.end);
    if (inBounds(c)) mark_[index(c.x, c.y)] = 1;
  }
  for (const auto& b : ends_) castRay(origin, b.end, b.hit, true);
  for (const auto& b : ends_) {
    if (!b.hit) continue;
    const Cell c = worldToCell(b.end);
    if (inBounds(c)) mark_[index(c.x, c.y)] = 0;
  }
}

void OccupancyGrid::insertEdgeMap(const Point2D& scan_position,
                                  const std::vector<Point2D>& obstacles,
                                  const std::vector<Point2D>& free_ends) {
  ends_.clear();
  for (const auto& p : free_ends) ends_.push_back(Beam{p, false});
  for (const auto& p : obstacles) ends_.push_back(Beam{p, true});
  insertBeams(scan_position);
}

void OccupancyGrid::clearDisc(const Point2D& center, double radius) {
  if (!std::isfinite(center.x) || !std::isfinite(center.y) || !(radius > 0.0)) return;
  const Cell c = worldToCell(center);
  const int r = static_cast<int>(std::ceil(radius / params_.resolution));
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (!inBounds(c.x + dx, c.y + dy)) continue;
      if (distance(cellToWorld(Cell{c.x + dx, c.y + dy}), center) > radius) continue;
      update(index(c.x + dx, c.y + dy), params_.log_odds_miss);
    }
}

int OccupancyGrid::clearTrail(const Point2D& a, const Point2D& b, double radius,
                              double keep_radius) {
  if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y) ||
      !(radius > 0.0))
    return 0;
  const Cell lo = worldToCell(Point2D{std::min(a.x, b.x) - radius, std::min(a.y, b.y) - radius});
  const Cell hi = worldToCell(Point2D{std::max(a.x, b.x) + radius, std::max(a.y, b.y) + radius});
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  int changed = 0;
  for (int y = std::max(0, lo.y); y <= std::min(params_.height - 1, hi.y); ++y)
    for (int x = std::max(0, lo.x); x <= std::min(params_.width - 1, hi.x); ++x) {
      float& l = log_odds_[index(x, y)];
      if (!(l > 0.0f)) continue;
      const Point2D p = cellToWorld(Cell{x, y});
      const double t =
          len2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
      if (std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy)) > radius) continue;
      if (keep_radius > 0.0 && distance(p, b) <= keep_radius) continue;
      l = std::min(params_.log_odds_miss, -1e-3f);
      ++changed;
    }
  return changed;
}

OccupancyGrid::Growth OccupancyGrid::growToContain(const Point2D& lo, const Point2D& hi,
                                                   double chunk, double max_extent) {
  Growth g;
  if (!std::isfinite(lo.x) || !std::isfinite(lo.y) || !std::isfinite(hi.x) || !std::isfinite(hi.y))
    return g;
  const double res = params_.resolution;
  const int chunk_cells = std::max(1, static_cast<int>(std::ceil(std::max(chunk, res) / res)));
  const int max_cells = max_extent > 0.0 ? static_cast<int>(std::floor(max_extent / res))
                                         : std::numeric_limits<int>::max();
  const Cell a = worldToCell(Point2D{std::min(lo.x, hi.x), std::min(lo.y, hi.y)});
  const Cell b = worldToCell(Point2D{std::max(lo.x, hi.x), std::max(lo.y, hi.y)});
  // Cells to add on each side, rounded up to whole chunks.
  auto need = [&](int missing) {
    return missing <= 0 ? 0 : ((missing + chunk_cells - 1) / chunk_cells) * chunk_cells;
  };
  int left = need(-a.x), right = need(b.x - (params_.width - 1));
  int down = need(-a.y), up = need(b.y - (params_.height - 1));
  if (left + right + down + up == 0) return g;
  // Bounded memory: share what is left of max_extent between the two sides that asked.
  auto bound = [&](int size, int* l, int* r) {
    const int room = std::max(0, max_cells - size);
    if (*l + *r <= room) return false;
    if (*l == 0) {
      *r = room;
    } else if (*r == 0) {
      *l = room;
    } else {
      const int nl = std::min(*l, room - std::min(*r, room / 2));
      *r = std::min(*r, room - nl);
      *l = nl;
    }
    return true;
  };
  g.clipped = bound(params_.width, &left, &right);
  g.clipped = bound(params_.height, &down, &up) || g.clipped;
  if (left + right + down + up == 0) return g;
  const int nw = params_.width + left + right, nh = params_.height + down + up;
  std::vector<float> grown(static_cast<size_t>(nw) * nh, 0.0f);
  for (int y = 0; y < params_.height; ++y)
    std::copy_n(log_odds_.begin() + static_cast<size_t>(y) * params_.width, params_.width,
                grown.begin() + static_cast<size_t>(y + down) * nw + left);
  log_odds_.swap(grown);
  params_.width = nw;
  params_.height = nh;
  params_.origin_x -= left * res;
  params_.origin_y -= down * res;
  mark_.clear();  // scratch, re-allocated at the next scan
  g.grew = true;
  g.shift_x = left;
  g.shift_y = down;
  return g;
}

std::vector<int8_t> OccupancyGrid::toInt8() const {
  std::vector<int8_t> out(log_odds_.size());
  const double l0 = std::log(params_.prior / (1.0 - params_.prior));
  for (size_t i = 0; i < log_odds_.size(); ++i) {
    const float l = log_odds_[i];
    if (l == 0.0f) {
      out[i] = -1;
      continue;
    }
    const double p = 1.0 - 1.0 / (1.0 + std::exp(l0 + l));
    int v = static_cast<int>(std::lround(100.0 * p));
    // keep the class visible after rounding: open < prior value < occupied
    const int prior_v = static_cast<int>(std::lround(100.0 * params_.prior));
    if (l < 0.0f && v >= prior_v) v = prior_v - 1;
    if (l > 0.0f && v <= prior_v) v = prior_v + 1;
    out[i] = static_cast<int8_t>(std::min(100, std::max(0, v)));
  }
  return out;
}

bool OccupancyGrid::fromInt8(const std::vector<int8_t>& data) {
  if (data.size() != log_odds_.size()) return false;
  const double l0 = std::log(params_.prior / (1.0 - params_.prior));
  const int prior_v = static_cast<int>(std::lround(100.0 * params_.prior));
  for (size_t i = 0; i < data.size(); ++i) {
    const int v = data[i];
    if (v < 0 || v > 100 || v == prior_v) {
      log_odds_[i] = 0.0f;
      continue;
    }
    const double p = std::min(0.999, std::max(0.001, v / 100.0));
    float l = static_cast<float>(std::log(p / (1.0 - p)) - l0);
    l = std::min(params_.log_odds_max, std::max(params_.log_odds_min, l));
    if (l == 0.0f) l = v > prior_v ? 1e-3f : -1e-3f;
    log_odds_[i] = l;
  }
  return true;
}

bool OccupancyGrid::fuse(const OccupancyGrid& other) {
  if (other.width() != width() || other.height() != height() ||
      std::abs(other.resolution() - resolution()) > 1e-9 ||
      std::abs(other.params().origin_x - params_.origin_x) > 1e-9 ||
      std::abs(other.params().origin_y - params_.origin_y) > 1e-9)
    return false;
  for (size_t i = 0; i < log_odds_.size(); ++i)
    if (other.log_odds_[i] != 0.0f) update(static_cast<int>(i), other.log_odds_[i]);
  return true;
}

double OccupancyGrid::exploredFraction(const std::vector<uint8_t>& reference_free) const {
  if (reference_free.size() != log_odds_.size()) return 0.0;
  size_t total = 0, seen = 0;
  for (size_t i = 0; i < log_odds_.size(); ++i) {
    if (!reference_free[i]) continue;
    ++total;
    if (log_odds_[i] < 0.0f) ++seen;
  }
  return total == 0 ? 0.0 : static_cast<double>(seen) / static_cast<double>(total);
}

size_t OccupancyGrid::count(CellClass c) const {
  size_t n = 0;
  for (float l : log_odds_) n += classOf(l) == c ? 1 : 0;
  return n;
}

void appendScanToEdgeMap(const Pose2D& sensor_pose, const LaserScan2D& scan, double resolution,
                         EdgeMapData* edge_map) {
  if (!edge_map || !(resolution > 0.0)) return;
  auto key = [resolution](const Point2D& p) {
    const int64_t cx = static_cast<int64_t>(std::floor(p.x / resolution));
    const int64_t cy = static_cast<int64_t>(std::floor(p.y / resolution));
    return (cx << 32) ^ (cy & 0xffffffff);
  };
  std::unordered_set<int64_t> seen_obstacles, seen_free;
  for (const auto& p : edge_map->obstacles) seen_obstacles.insert(key(p));
  for (const auto& p : edge_map->free_ends) seen_free.insert(key(p));
  edge_map->sensor_range = scan.range_max;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (std::isnan(r) || r < scan.range_min) continue;
    const double a =
        sensor_pose.theta + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const bool hit = std::isfinite(r) && r < scan.range_max;
    const double d = hit ? r : scan.range_max;
    const Point2D p{sensor_pose.x + d * std::cos(a), sensor_pose.y + d * std::sin(a)};
    if (hit) {
      if (seen_obstacles.insert(key(p)).second) edge_map->obstacles.push_back(p);
    } else if (seen_free.insert(key(p)).second) {
      edge_map->free_ends.push_back(p);
    }
  }
}

}  // namespace exploration
}  // namespace coop_mapping
