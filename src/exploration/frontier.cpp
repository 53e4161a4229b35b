// Frontier cells and region growing (thesis 4.2.1, Fig. 4.2).
#include "coop_mapping/exploration/frontier.h"

#include <algorithm>
#include <cmath>

namespace coop_mapping {
namespace exploration {

std::vector<uint8_t> frontierCells(const OccupancyGrid& grid) {
  const int w = grid.width(), h = grid.height();
  std::vector<uint8_t> mask(static_cast<size_t>(w) * h, 0);
  const float* l = grid.logOdds().data();
  // Open (l < 0) with an Unknown (l == 0) 4-neighbour. Rows are handled with raw pointers and
  // the border columns / rows separately so the inner loop has no bounds checks.
  for (int y = 0; y < h; ++y) {
    const float* row = l + static_cast<size_t>(y) * w;
    const float* up = y + 1 < h ? row + w : nullptr;
    const float* dn = y > 0 ? row - w : nullptr;
    uint8_t* out = mask.data() + static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      if (!(row[x] < 0.0f)) continue;
      const bool unknown = (x + 1 < w && row[x + 1] == 0.0f) || (x > 0 && row[x - 1] == 0.0f) ||
                           (up && up[x] == 0.0f) || (dn && dn[x] == 0.0f);
      out[x] = unknown ? 1 : 0;
    }
  }
  return mask;
}

bool frontierWithin(const OccupancyGrid& grid, const Cell& c, int radius) {
  const int w = grid.width(), h = grid.height();
  const float* l = grid.logOdds().data();
  for (int y = std::max(0, c.y - radius); y <= std::min(h - 1, c.y + radius); ++y)
    for (int x = std::max(0, c.x - radius); x <= std::min(w - 1, c.x + radius); ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!(l[i] < 0.0f)) continue;
      if ((x + 1 < w && l[i + 1] == 0.0f) || (x > 0 && l[i - 1] == 0.0f) ||
          (y + 1 < h && l[i + w] == 0.0f) || (y > 0 && l[i - w] == 0.0f))
        return true;
    }
  return false;
}

std::vector<FrontierRegion> groupFrontierRegions(const OccupancyGrid& grid,
                                                 const std::vector<uint8_t>& frontier_mask,
                                                 const FrontierParams& params) {
  std::vector<FrontierRegion> regions;
  const int w = grid.width(), h = grid.height();
  if (frontier_mask.size() != static_cast<size_t>(w) * h) return regions;
  const int min_cells =
      params.min_cells > 0
          ? params.min_cells
          : std::max(1, static_cast<int>(std::ceil(params.robot_width / grid.resolution() - 1e-9)));
  std::vector<uint8_t> visited(frontier_mask.size(), 0);
  std::vector<int> stack;
  for (int start = 0; start < static_cast<int>(frontier_mask.size()); ++start) {
    if (!frontier_mask[start] || visited[start]) continue;
    // Region growing: 8-connected flood fill over frontier cells.
    FrontierRegion reg;
    stack.clear();
    stack.push_back(start);
    visited[start] = 1;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const Cell c = grid.cellOf(i);
      reg.cells.push_back(c);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy) continue;
          const int nx = c.x + dx, ny = c.y + dy;
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const int j = ny * w + nx;
          if (frontier_mask[j] && !visited[j]) {
            visited[j] = 1;
            stack.push_back(j);
          }
        }
    }
    if (static_cast<int>(reg.cells.size()) < min_cells) continue;
    std::sort(reg.cells.begin(), reg.cells.end(),
              [](const Cell& a, const Cell& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
    double sx = 0.0, sy = 0.0;
    for (const auto& c : reg.cells) {
      const Point2D p = grid.cellToWorld(c);
      sx += p.x;
      sy += p.y;
    }
    reg.centroid = Point2D{sx / reg.cells.size(), sy / reg.cells.size()};
    // Snap: the region cell nearest the centroid (the centroid itself if it is a region cell).
    double best = 1e300;
    for (const auto& c : reg.cells) {
      const double d = distance(grid.cellToWorld(c), reg.centroid);
      if (d < best) {
        best = d;
        reg.target = c;
      }
    }
    reg.target_world = grid.cellToWorld(reg.target);
    reg.extent = reg.cells.size() * grid.resolution();
    reg.id = static_cast<int>(regions.size());
    regions.push_back(std::move(reg));
  }
  return regions;
}

std::vector<FrontierRegion> findFrontierRegions(const OccupancyGrid& grid,
                                                const FrontierParams& params) {
  return groupFrontierRegions(grid, frontierCells(grid), params);
}

void snapTargets(const OccupancyGrid& grid, const DistanceTransform& dt,
                 std::vector<FrontierRegion>* regions) {
  if (!regions) return;
  for (auto& reg : *regions) {
    if (dt.reachable(reg.target)) {
      reg.reachable = true;
      continue;
    }
    double best = 1e300;
    bool found = false;
    for (const auto& c : reg.cells) {
      if (!dt.reachable(c)) continue;
      const double d = distance(grid.cellToWorld(c), reg.centroid);
      if (d < best) {
        best = d;
        reg.target = c;
        found = true;
      }
    }
    reg.reachable = found;
    reg.target_world = grid.cellToWorld(reg.target);
  }
}

}  // namespace exploration
}  // namespace coop_mapping
