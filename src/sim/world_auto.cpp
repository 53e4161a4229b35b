// `features: auto`: doors, extinguishers and distractors placed along straight wall runs of
// any floor plan, deterministically from a seed (issue 3: any real building map can be used
// as a world).
#include <algorithm>
#include <cmath>
#include <random>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim {

namespace {
struct Candidate {
  Eigen::Vector2d face;  ///< point on the wall face
  double yaw;            ///< outward normal
  double run_left;       ///< free wall length on each side of the point (m)
};
}  // namespace

std::array<int, 3> World::placeFeaturesAuto(uint32_t seed, int doors, int extinguishers,
                                            int distractors) {
  const double res = resolution();
  const int W = plan_.width, H = plan_.height;
  auto solidAt = [&](int ix, int iy) { return !isFreeCell(ix, iy); };
  // Free space needed in front of a feature so it can be seen (and is not in a 1-cell gap).
  const int front_cells = std::max(2, static_cast<int>(std::ceil(1.0 / res)));
  std::vector<Candidate> cands;
  const double spacing = 0.25;
  const int step = std::max(1, static_cast<int>(std::round(spacing / res)));
  // Four wall orientations; a face cell is free with a solid neighbour behind it (-normal).
  for (int dir = 0; dir < 4; ++dir) {
    const int nx = dir == 0 ? 1 : (dir == 1 ? -1 : 0);
    const int ny = dir == 2 ? 1 : (dir == 3 ? -1 : 0);
    const double yaw = std::atan2(static_cast<double>(ny), static_cast<double>(nx));
    // Walk lines parallel to the wall: for x-normals the run goes along y and vice versa.
    const int lines = nx != 0 ? W : H, len = nx != 0 ? H : W;
    for (int l = 0; l < lines; ++l) {
      int run_start = -1;
      for (int k = 0; k <= len; ++k) {
        bool face = false;
        if (k < len) {
          const int ix = nx != 0 ? l : k, iy = nx != 0 ? k : l;
          face = isFreeCell(ix, iy) && solidAt(ix - nx, iy - ny);
          if (face) {
            for (int f = 1; f <= front_cells && face; ++f) face = isFreeCell(ix + f * nx, iy + f * ny);
          }
        }
        if (face && run_start < 0) run_start = k;
        if (!face && run_start >= 0) {
          const int run_end = k - 1;  // inclusive
          for (int c = run_start; c <= run_end; c += step) {
            const int ix = nx != 0 ? l : c, iy = nx != 0 ? c : l;
            Eigen::Vector2d p = cellCentre(ix, iy) - 0.5 * res * Eigen::Vector2d(nx, ny);
            const double left = std::min(c - run_start, run_end - c) * res + 0.5 * res;
            cands.push_back({p, yaw, left});
          }
          run_start = -1;
        }
      }
    }
  }
  std::mt19937 rng(seed);
  // Fisher-Yates with our own index draws: std::shuffle's sequence is library-defined.
  for (size_t i = cands.size(); i > 1; --i) {
    const size_t j = rng() % i;
    std::swap(cands[i - 1], cands[j]);
  }
  std::array<int, 3> placed = {0, 0, 0};
  auto farFromOthers = [&](const Eigen::Vector2d& p, double r) {
    for (const auto& lm : landmarks_) {
      const double ro = lm.isCylinder() ? lm.radius + 0.1 : 0.5 * lm.width + lm.frame_width;
      if ((lm.position - p).norm() < r + ro + 0.6) return false;
    }
    for (const auto& kv : starts_) {
      if (std::hypot(kv.second.x - p.x(), kv.second.y - p.y()) < r + 0.8) return false;
    }
    return true;
  };
  const int total[3] = {doors, extinguishers, distractors};
  for (int kind = 0; kind < 3; ++kind) {
    for (const auto& c : cands) {
      if (placed[kind] >= total[kind]) break;
      Landmark lm;
      const Eigen::Vector2d n(std::cos(c.yaw), std::sin(c.yaw));
      if (kind == 0) {
        lm.type = LandmarkType::DOOR;
        lm.width = 1.0;
        lm.height = std::min(2.0, wall_height_ - 0.3);
        lm.colour = Rgb{30, 60, 190};
        lm.position = c.face;
        lm.yaw = c.yaw;
        if (c.run_left < 0.5 * lm.width + lm.frame_width + 0.15) continue;
        if (!farFromOthers(c.face, 0.5 * lm.width + lm.frame_width)) continue;
      } else if (kind == 1) {
        lm.type = LandmarkType::EXTINGUISHER;
        lm.radius = 0.075;
        lm.height = 0.40;
        lm.z_min = 0.80;
        lm.colour = Rgb{200, 25, 25};
        lm.position = c.face + n * (lm.radius + 0.03);
        lm.yaw = c.yaw;
        lm.width = 2 * lm.radius;
        if (c.run_left < 0.3) continue;
        if (!farFromOthers(lm.position, 0.2)) continue;
      } else {
        const bool bin = placed[2] % 2 == 0;
        if (bin) {
          lm.type = LandmarkType::BIN;
          lm.radius = 0.20;
          lm.height = 0.60;
          lm.width = 0.4;
          lm.colour = Rgb{200, 25, 25};
          lm.position = c.face + n * (lm.radius + 0.05);
        } else {
          lm.type = LandmarkType::PANEL;
          lm.width = 0.5;
          lm.height = 0.35;
          lm.z_min = 1.0;
          lm.depth = 0.02;
          lm.colour = Rgb{30, 60, 190};
          lm.position = c.face;
        }
        lm.yaw = c.yaw;
        if (c.run_left < 0.4) continue;
        if (!farFromOthers(lm.position, 0.3)) continue;
      }
      std::string err;
      if (addLandmark(lm, &err)) ++placed[kind];
    }
  }
  (void)H;
  return placed;
}

}  // namespace sim
}  // namespace coop_mapping
