// Distance transform of thesis 4.2.2 (eq. 4.1/4.2) and steepest-descent paths.
#include "coop_mapping/exploration/distance_transform.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace coop_mapping {
namespace exploration {

namespace {
constexpr float kSqrt2 = 1.41421356f;
// Neighbour order: 4 lateral then 4 diagonal.
constexpr int kDx[8] = {1, 0, -1, 0, 1, -1, -1, 1};
constexpr int kDy[8] = {0, 1, 0, -1, 1, 1, -1, -1};
}  // namespace

std::vector<uint8_t> traversabilityMask(const OccupancyGrid& grid,
                                        const TraversabilityParams& params) {
  return traversabilityMask(grid, params, nullptr);
}

std::vector<uint8_t> traversabilityMask(const OccupancyGrid& grid,
                                        const TraversabilityParams& params,
                                        std::vector<float>* weights) {
  const int w = grid.width(), h = grid.height();
  const double res = grid.resolution();
  const auto& lo = grid.logOdds();
  // Distance (cells) from every cell centre to the nearest Occupied cell centre.
  const std::vector<float> dist = occupiedClearance(grid);
  const float hard = static_cast<float>(params.hardClearance(res) / res);
  const bool soft = params.clearance_cost > 0.0 && params.comfort_clearance * (1.0 / res) > hard;
  const float comfort = static_cast<float>(params.comfort_clearance / res);
  const float extra = static_cast<float>(params.clearance_cost);
  if (weights) {
    weights->clear();
    if (soft) weights->assign(static_cast<size_t>(w) * h, 1.0f);
  }
  std::vector<uint8_t> blocked(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    const float* d = dist.data() + static_cast<size_t>(y) * w;
    const float* l = lo.data() + static_cast<size_t>(y) * w;
    uint8_t* out = blocked.data() + static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const float c = d[x];
      out[x] = (c < hard || l[x] > 0.0f || (!params.unknown_traversable && l[x] == 0.0f)) ? 1 : 0;
      if (weights && soft && c < comfort)
        (*weights)[static_cast<size_t>(y) * w + x] =
            1.0f + extra * std::min(1.0f, (comfort - c) / (comfort - hard));
    }
  }
  return blocked;
}

std::vector<float> occupiedClearance(const OccupancyGrid& grid) {
  const int w = grid.width(), h = grid.height();
  cv::Mat free_of_occ(h, w, CV_8UC1);
  const auto& lo = grid.logOdds();
  bool any_occupied = false;
  for (int y = 0; y < h; ++y) {
    uint8_t* row = free_of_occ.ptr<uint8_t>(y);
    const float* l = lo.data() + static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      row[x] = l[x] > 0.0f ? 0 : 255;
      any_occupied = any_occupied || l[x] > 0.0f;
    }
  }
  std::vector<float> out(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  if (!any_occupied) return out;
  // The result is written straight into `out` (same size and type: no reallocation).
  cv::Mat dist(h, w, CV_32F, out.data());
  cv::distanceTransform(free_of_occ, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  CV_Assert(dist.data == reinterpret_cast<uchar*>(out.data()));
  return out;
}

std::vector<Cell> inflationOffsets(const OccupancyGrid& grid, const TraversabilityParams& params) {
  const double hard = params.hardClearance(grid.resolution()) / grid.resolution();
  const int r = static_cast<int>(std::ceil(hard));
  std::vector<Cell> out;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (std::sqrt(static_cast<double>(dx * dx + dy * dy)) < hard) out.push_back(Cell{dx, dy});
  if (out.empty()) out.push_back(Cell{0, 0});
  return out;
}

bool inflatedObstacleAt(const OccupancyGrid& grid, const std::vector<Cell>& offsets,
                        const Cell& c) {
  // Cells outside the grid are not Occupied.
  for (const Cell& o : offsets) {
    const int x = c.x + o.x, y = c.y + o.y;
    if (grid.inBounds(x, y) && grid.logOdds(x, y) > 0.0f) return true;
  }
  return false;
}

void releaseAround(const OccupancyGrid& grid, const Cell& start, double radius_m,
                   std::vector<uint8_t>* blocked) {
  if (!blocked || !grid.inBounds(start)) return;
  const int r = static_cast<int>(std::ceil(radius_m / grid.resolution()));
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r * r) continue;
      const int x = start.x + dx, y = start.y + dy;
      if (!grid.inBounds(x, y)) continue;
      // Only inflation is released; Occupied and Unknown cells stay blocked (the start cell
      // itself is always a valid seed).
      if (grid.classify(x, y) == CellClass::OPEN) (*blocked)[grid.index(x, y)] = 0;
    }
}

void releaseFootprint(const OccupancyGrid& grid, const Cell& start, double body_radius_m,
                      const TraversabilityParams& params, std::vector<uint8_t>* blocked) {
  const size_t cells = static_cast<size_t>(grid.width()) * static_cast<size_t>(grid.height());
  if (!blocked || blocked->size() != cells || !grid.inBounds(start) || !(body_radius_m > 0.0))
    return;
  const double res = grid.resolution();
  const int body = static_cast<int>(std::floor(body_radius_m / res));
  const auto inBody = [&](int x, int y) {
    const int dx = x - start.x, dy = y - start.y;
    return dx * dx + dy * dy <= body * body;
  };
  const std::vector<Cell> offsets = inflationOffsets(grid, params);
  int reach = 0;
  for (const Cell& o : offsets) reach = std::max({reach, std::abs(o.x), std::abs(o.y)});
  const int r = body + reach;
  for (int y = start.y - r; y <= start.y + r; ++y)
    for (int x = start.x - r; x <= start.x + r; ++x) {
      if (!grid.inBounds(x, y)) continue;
      uint8_t& b = (*blocked)[grid.index(x, y)];
      if (inBody(x, y)) {
        b = 0;
        continue;
      }
      const float l = grid.logOdds(x, y);
      if (l > 0.0f || (!params.unknown_traversable && l == 0.0f)) continue;  // stays blocked
      bool near_obstacle = false;
      for (const Cell& o : offsets) {
        const int ox = x + o.x, oy = y + o.y;
        if (grid.inBounds(ox, oy) && !inBody(ox, oy) && grid.logOdds(ox, oy) > 0.0f) {
          near_obstacle = true;
          break;
        }
      }
      b = near_obstacle ? 1 : 0;
    }
}

void DistanceTransform::compute(int width, int height, const std::vector<uint8_t>& blocked,
                                const std::vector<Cell>& seeds, const std::vector<float>* weights) {
  width_ = std::max(0, width);
  height_ = std::max(0, height);
  stride_ = width_ + 2;
  const int n = stride_ * (height_ + 2);
  value_.assign(static_cast<size_t>(n), kInfinity);
  if (width_ == 0 || height_ == 0 || blocked.size() != static_cast<size_t>(width_) * height_)
    return;
  const size_t cells = static_cast<size_t>(width_) * height_;
  const bool weighted = weights && weights->size() == cells;
  // Padded "free" mask: border cells are blocked so neighbour access needs no bounds checks;
  // padded weights (>= 1) when given.
  std::vector<uint8_t> free(static_cast<size_t>(n), 0);
  std::vector<float> wpad;
  float max_w = 1.0f;
  if (weighted) wpad.assign(static_cast<size_t>(n), 1.0f);
  for (int y = 0; y < height_; ++y) {
    const uint8_t* b = blocked.data() + static_cast<size_t>(y) * width_;
    uint8_t* f = free.data() + pad(0, y);
    for (int x = 0; x < width_; ++x) f[x] = b[x] ? 0 : 1;
    if (weighted) {
      const float* src = weights->data() + static_cast<size_t>(y) * width_;
      float* dst = wpad.data() + pad(0, y);
      for (int x = 0; x < width_; ++x) {
        dst[x] = std::isfinite(src[x]) ? std::max(1.0f, src[x]) : 1.0f;
        max_w = std::max(max_w, dst[x]);
      }
    }
  }
  const int off[8] = {1,           stride_,     -1,           -stride_,
                      stride_ + 1, stride_ - 1, -stride_ - 1, -stride_ + 1};
  // Dial's bucket queue: every step costs >= 1, so all cells popped from bucket k (values in
  // [k, k+1)) are final; a step lands at most ceil(sqrt2 * max weight) buckets ahead, so a ring
  // of the next power of two above that suffices. Stale entries are skipped by checking the
  // value's bucket.
  int nb_buckets = 4;
  while (nb_buckets < static_cast<int>(std::ceil(kSqrt2 * max_w)) + 2) nb_buckets *= 2;
  const int mask = nb_buckets - 1;
  std::vector<std::vector<int>> bucket(static_cast<size_t>(nb_buckets));
  for (auto& b : bucket) b.reserve(1024);
  size_t pending = 0;
  for (const Cell& s : seeds) {
    if (!inBounds(s)) continue;
    const int i = pad(s.x, s.y);
    if (value_[i] == 0.0f) continue;
    value_[i] = 0.0f;
    free[i] = 1;  // a blocked seed still starts the wave (robot standing in the inflation)
    bucket[0].push_back(i);
    ++pending;
  }
  float* v = value_.data();
  const uint8_t* fr = free.data();
  const float* wt = weighted ? wpad.data() : nullptr;
  for (int k = 0; pending > 0; ++k) {
    std::vector<int>& cur = bucket[static_cast<size_t>(k & mask)];
    const float lo = static_cast<float>(k), hi = static_cast<float>(k + 1);
    for (size_t q = 0; q < cur.size(); ++q) {
      const int i = cur[q];
      const float d = v[i];
      if (!(d >= lo && d < hi))
        continue;  // stale (improved later into an earlier bucket... or done)
      // lateral
      for (int j = 0; j < 4; ++j) {
        const int nb = i + off[j];
        const float nd = d + (wt ? wt[nb] : 1.0f);
        if (fr[nb] && nd < v[nb]) {
          v[nb] = nd;
          bucket[static_cast<size_t>(static_cast<int>(nd) & mask)].push_back(nb);
          ++pending;
        }
      }
      // diagonal: no corner cutting between two blocked lateral neighbours
      for (int j = 4; j < 8; ++j) {
        const int nb = i + off[j];
        const float nd = d + kSqrt2 * (wt ? wt[nb] : 1.0f);
        if (fr[nb] && nd < v[nb] && (fr[i + kDx[j]] && fr[i + kDy[j] * stride_])) {
          v[nb] = nd;
          bucket[static_cast<size_t>(static_cast<int>(nd) & mask)].push_back(nb);
          ++pending;
        }
      }
    }
    pending -= cur.size();
    cur.clear();
  }
}

void DistanceTransform::compute(const OccupancyGrid& grid, const TraversabilityParams& params,
                                const std::vector<Cell>& seeds,
                                const std::vector<size_t>* extra_blocked) {
  std::vector<float> weights;
  std::vector<uint8_t> blocked = traversabilityMask(grid, params, &weights);
  if (extra_blocked)
    for (size_t i : *extra_blocked)
      if (i < blocked.size()) blocked[i] = 1;
  const double release =
      params.start_release_radius >= 0.0 ? params.start_release_radius : params.robot_radius;
  if (params.footprint_radius > 0.0)
    for (const Cell& s : seeds)
      releaseFootprint(grid, s, params.footprint_radius, params, &blocked);
  for (const Cell& s : seeds) releaseAround(grid, s, release, &blocked);
  compute(grid.width(), grid.height(), blocked, seeds, weights.empty() ? nullptr : &weights);
}

float DistanceTransform::value(const Cell& c) const {
  if (!inBounds(c)) return kInfinity;
  return value_[pad(c.x, c.y)];
}

std::vector<Cell> DistanceTransform::descend(const Cell& from, double heading,
                                             float tie_tolerance) const {
  std::vector<Cell> out;
  if (!reachable(from)) return out;
  Cell c = from;
  out.push_back(c);
  double dir = heading;
  const size_t limit = static_cast<size_t>(width_) * height_ + 1;
  // Steepest descent: the step with the largest drop per distance travelled; a step along an
  // optimal path drops exactly its own length (slope 1), so the descent follows a shortest
  // path. Among the steepest steps (within tie_tolerance) the one nearest the current heading
  // wins (4.2.2). Diagonal steps past a blocked lateral cell are not taken (as in the wave).
  while (value(c) > 0.0f && out.size() < limit) {
    const float vc = value(c);
    double slope[8];
    double best = 0.0;
    for (int j = 0; j < 8; ++j) {
      slope[j] = -1.0;
      const Cell n{c.x + kDx[j], c.y + kDy[j]};
      const float vn = value(n);
      if (!(vn < vc)) continue;
      if (j >= 4 && (!(value(Cell{c.x + kDx[j], c.y}) < kInfinity) ||
                     !(value(Cell{c.x, c.y + kDy[j]}) < kInfinity)))
        continue;
      slope[j] = (vc - vn) / (j >= 4 ? kSqrt2 : 1.0f);
      best = std::max(best, slope[j]);
    }
    if (!(best > 0.0)) break;  // cannot happen on a consistent transform
    int pick = -1;
    double pick_turn = 1e9;
    for (int j = 0; j < 8; ++j) {
      if (slope[j] < best - tie_tolerance) continue;
      const double turn = std::fabs(normalizeAngle(std::atan2(kDy[j], kDx[j]) - dir));
      if (turn < pick_turn - 1e-9) {
        pick_turn = turn;
        pick = j;
      }
    }
    if (pick < 0) break;
    dir = std::atan2(kDy[pick], kDx[pick]);
    c = Cell{c.x + kDx[pick], c.y + kDy[pick]};
    out.push_back(c);
  }
  if (value(out.back()) != 0.0f) return {};
  return out;
}

std::vector<Cell> DistanceTransform::pathTo(const Cell& goal, double heading_at_goal) const {
  std::vector<Cell> p = descend(goal, heading_at_goal);
  std::reverse(p.begin(), p.end());
  return p;
}

std::vector<Point2D> cellsToWorld(const OccupancyGrid& grid, const std::vector<Cell>& cells) {
  std::vector<Point2D> out;
  out.reserve(cells.size());
  for (const auto& c : cells) out.push_back(grid.cellToWorld(c));
  return out;
}

std::vector<Cell> simplifyPath(const std::vector<Cell>& cells) {
  if (cells.size() <= 2) return cells;
  std::vector<Cell> out{cells.front()};
  for (size_t i = 1; i + 1 < cells.size(); ++i) {
    const int dx0 = cells[i].x - cells[i - 1].x, dy0 = cells[i].y - cells[i - 1].y;
    const int dx1 = cells[i + 1].x - cells[i].x, dy1 = cells[i + 1].y - cells[i].y;
    if (dx0 != dx1 || dy0 != dy1) out.push_back(cells[i]);
  }
  out.push_back(cells.back());
  return out;
}

int countTurns(const std::vector<Cell>& cells) {
  return cells.size() <= 2 ? 0 : static_cast<int>(simplifyPath(cells).size()) - 2;
}

double pathLength(const std::vector<Cell>& cells) {
  double len = 0.0;
  for (size_t i = 1; i < cells.size(); ++i)
    len += (cells[i].x != cells[i - 1].x && cells[i].y != cells[i - 1].y) ? std::sqrt(2.0) : 1.0;
  return len;
}

}  // namespace exploration
}  // namespace coop_mapping
