// A cell path moved off the walls where it is tight (path_centring.h).
#include "coop_mapping/exploration/path_centring.h"

#include <algorithm>
#include <cmath>

namespace coop_mapping {
namespace exploration {

namespace {

/// Distance from p to the nearest of `obstacles` (1e9: none).
double clearance(const Point2D& p, const std::vector<Point2D>& obstacles) {
  double d2 = 1e18;
  for (const auto& o : obstacles) {
    const double dx = o.x - p.x, dy = o.y - p.y;
    d2 = std::min(d2, dx * dx + dy * dy);
  }
  return std::sqrt(d2);
}

}  // namespace

int centrePath(const OccupancyGrid& grid, const PathCentringParams& params,
               std::vector<Point2D>* path) {
  if (!path || path->size() < 3 || !(params.max_shift > 0.0) || !(params.step > 0.0)) return 0;
  const std::vector<Point2D> in = *path;
  const double reach = params.comfort + params.max_shift;
  const int r = static_cast<int>(std::ceil(reach / grid.resolution()));
  std::vector<Point2D> near;
  int moved = 0;
  for (size_t i = 1; i + 1 < in.size(); ++i) {
    const Point2D& p = in[i];
    // the Occupied cell centres within reach
    near.clear();
    const Cell c = grid.worldToCell(p);
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if (grid.inBounds(c.x + dx, c.y + dy) &&
            grid.classify(c.x + dx, c.y + dy) == CellClass::OCCUPIED)
          near.push_back(grid.cellToWorld(Cell{c.x + dx, c.y + dy}));
    const double d0 = clearance(p, near);
    if (d0 >= params.comfort) continue;
    // the normal to the path at p (from its neighbours)
    const double tx = in[i + 1].x - in[i - 1].x, ty = in[i + 1].y - in[i - 1].y;
    const double tl = std::hypot(tx, ty);
    if (!(tl > 0.0)) continue;
    const double nx = -ty / tl, ny = tx / tl;
    double best = d0, best_o = 0.0;
    const int k = static_cast<int>(std::floor(params.max_shift / params.step + 1e-9));
    for (int j = -k; j <= k; ++j) {
      const double o = j * params.step;
      const double d = clearance(Point2D{p.x + o * nx, p.y + o * ny}, near);
      // a clearly larger clearance, or as large nearer to the cell path
      if (d > best + 1e-6 || (d > best - 1e-6 && std::fabs(o) < std::fabs(best_o))) {
        best = std::max(best, d);
        best_o = o;
      }
    }
    if (best_o != 0.0 && best > d0 + 1e-6) {
      (*path)[i] = Point2D{p.x + best_o * nx, p.y + best_o * ny};
      ++moved;
    }
  }
  return moved;
}

}  // namespace exploration
}  // namespace coop_mapping
