// View planning (scan places for the slaves' RoSi scans): see view_planner.h.
#include "coop_mapping/exploration/view_planner.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <sstream>

#include "coop_mapping/exploration/distance_transform.h"

namespace coop_mapping {
namespace exploration {

namespace {
bool finite(const Point2D& p) { return std::isfinite(p.x) && std::isfinite(p.y); }
bool finite(const Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}
float angleOff(float a, float b) {
  float d = std::fabs(a - b);
  d = std::fmod(d, static_cast<float>(2.0 * M_PI));
  return d > static_cast<float>(M_PI) ? static_cast<float>(2.0 * M_PI) - d : d;
}
}  // namespace

std::string validateViewPlannerParams(const ViewPlannerParams& p) {
  std::ostringstream e;
  if (!(p.range > 0.0) || !(p.min_range >= 0.0) || !(p.min_range < p.range))
    e << "range must be positive and min_range in [0, range)";
  else if (!(p.half_cone > 0.0 && p.half_cone < M_PI / 2.0))
    e << "half_cone must be in (0, pi/2)";
  else if (!std::isfinite(p.sensor_height) || !(p.wall_z_max > p.wall_z_min))
    e << "sensor_height must be finite and wall_z_max > wall_z_min";
  else if (!(p.min_height_fraction >= 0.0 && p.min_height_fraction <= 1.0))
    e << "min_height_fraction must be in [0, 1]";
  else if (!(p.max_incidence > 0.0 && p.max_incidence <= M_PI / 2.0))
    e << "max_incidence must be in (0, pi/2]";
  else if (!(p.candidate_spacing > 0.0) || p.headings < 1 || p.headings > 360)
    e << "candidate_spacing must be positive and headings in [1, 360]";
  else if (!(p.min_clearance >= 0.0) || p.min_new_cells < 1 ||
           !(p.min_new_fraction >= 0.0 && p.min_new_fraction < 1.0))
    e << "min_clearance >= 0, min_new_cells >= 1, min_new_fraction in [0, 1) required";
  else if (p.min_new_cells_unsettled < 0 ||
           !(p.unsettled_fraction >= 0.0 && p.unsettled_fraction <= 1.0))
    e << "min_new_cells_unsettled >= 0 and unsettled_fraction in [0, 1] required";
  else if (p.max_scans < 0 || !(p.landmark_bonus >= 0.0) ||
           !(p.landmark_max_range > p.landmark_min_range))
    e << "max_scans >= 0, landmark_bonus >= 0 and landmark_max_range > landmark_min_range required";
  return e.str();
}

ViewPlanner::ViewPlanner(const ViewPlannerParams& params) : params_(params) {
  // Smallest half height H of the band [-H, H] about the scanner that covers
  // min_height_fraction of the wall band [a, b] (heights relative to the scanner).
  const double a = params_.wall_z_min - params_.sensor_height,
               b = params_.wall_z_max - params_.sensor_height;
  const double need = params_.min_height_fraction * (b - a);
  auto covered = [&](double h) { return std::max(0.0, std::min(b, h) - std::max(a, -h)); };
  double lo = 0.0, hi = std::max(std::fabs(a), std::fabs(b));
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (covered(mid) >= need ? hi : lo) = mid;
  }
  band_half_ = hi;
}

int ViewPlanner::minGain(int wall_cells) const {
  return std::max(params_.min_new_cells,
                  static_cast<int>(std::ceil(params_.min_new_fraction * wall_cells)));
}

double ViewPlanner::maxOffHeading(double d) const {
  // Inside the cone up to |dz| <= d sqrt(cos^2 phi / cos^2 c - 1): the band_half_ needed
  // holds while cos phi >= cos c * sqrt(1 + (H/d)^2).
  if (d <= 1e-9) return -1.0;
  const double t = band_half_ / d;
  const double k = std::cos(params_.half_cone) * std::sqrt(1.0 + t * t);
  return k > 1.0 ? -1.0 : std::acos(k);
}

struct ViewPlanner::Context {
  const OccupancyGrid* grid = nullptr;
  std::vector<uint8_t> wall;       // 1 = wall cell
  std::vector<float> nx, ny;       // wall normals (towards the free side), 0 = unknown
  mutable std::vector<int> stamp;  // de-duplication per cast
  mutable int stamp_id = 0;
  // plan() only:
  int min_gain = 0;
  std::vector<Landmark2D> lms;    // the finite landmarks
  std::vector<uint8_t> faced;     // per lms: faced by a scan so far
  std::vector<uint8_t> covered;   // per cell: a wall cell some scan covers
  std::vector<Cell> cands;        // candidate places
  std::vector<size_t> offset{0};  // cands[k] sees all_seen[offset[k] .. offset[k + 1])
  std::vector<Seen> all_seen;
  std::vector<float> heading;  // the headings tried
  // cands[k]'s rays into Unknown: bearings unknown[unk_offset[k] .. unk_offset[k + 1])
  std::vector<size_t> unk_offset{0};
  std::vector<float> unknown;
};

int ViewPlanner::raysPerCast(const OccupancyGrid& g) const {
  return std::max(8,
                  static_cast<int>(std::ceil(2.0 * M_PI * params_.range / g.resolution() / 0.7)));
}

void ViewPlanner::castFrom(const Context& ctx, const Cell& c, std::vector<Seen>* out,
                           std::vector<float>* unknown) const {
  // Rays from the centre of cell c every 0.7 cells at the planning range; each stops at the
  // first Occupied cell (seen when it is a wall cell) or at an Unknown one (amanatides-Woo
  // traversal, so no cell on the ray is skipped).
  const OccupancyGrid& g = *ctx.grid;
  const double res = g.resolution();
  const double range_c = params_.range / res, min_c = params_.min_range / res;
  const int n = raysPerCast(g);
  const double ox = c.x + 0.5, oy = c.y + 0.5;
  const double cos_inc = std::cos(params_.max_incidence);
  const int id = ++ctx.stamp_id;
  const auto& lo = g.logOdds();
  const int w = g.width();
  for (int r = 0; r < n; ++r) {
    const double a = 2.0 * M_PI * r / n;
    const double dx = std::cos(a), dy = std::sin(a);
    int x = c.x, y = c.y;
    const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
    const double tdx = std::fabs(dx) > 1e-12 ? 1.0 / std::fabs(dx) : 1e30;
    const double tdy = std::fabs(dy) > 1e-12 ? 1.0 / std::fabs(dy) : 1e30;
    double tx = std::fabs(dx) > 1e-12 ? (dx > 0 ? (x + 1 - ox) : (ox - x)) * tdx : 1e30;
    double ty = std::fabs(dy) > 1e-12 ? (dy > 0 ? (y + 1 - oy) : (oy - y)) * tdy : 1e30;
    while (true) {
      double t;
      if (tx < ty) {
        x += sx;
        t = tx;
        tx += tdx;
      } else {
        y += sy;
        t = ty;
        ty += tdy;
      }
      if (t > range_c || !g.inBounds(x, y)) break;
      const int i = y * w + x;
      const float l = lo[i];
      if (l == 0.0f) {  // Unknown: nothing is known behind it
        if (unknown) unknown->push_back(static_cast<float>(a));
        break;
      }
      if (l < 0.0f) continue;
      // Occupied: the ray ends here
      if (!ctx.wall[i] || ctx.stamp[i] == id) break;
      const double cx = x + 0.5 - ox, cy = y + 0.5 - oy;
      const double d = std::hypot(cx, cy);
      if (d < min_c || d > range_c) break;
      ctx.stamp[i] = id;
      if ((ctx.nx[i] != 0.0f || ctx.ny[i] != 0.0f) &&
          std::fabs(cx * ctx.nx[i] + cy * ctx.ny[i]) / d < cos_inc)
        break;  // too oblique (the normal's sign is unknown: |cos|)
      const double off = maxOffHeading(d * res);
      if (off < 0.0) break;
      out->push_back(Seen{i, static_cast<float>(std::atan2(cy, cx)), static_cast<float>(off)});
      break;
    }
  }
}

namespace {
// Wall cells (Occupied with an Open 4-neighbour) and their normals: perpendicular to the
// principal direction of the Occupied cells in the 5 x 5 neighbourhood (so a wall one cell
// thick with free space on both sides, and its end cells, get the normal of the wall); no
// normal (0, 0) where that neighbourhood has no clear direction (corners, blobs).
void wallsOf(const OccupancyGrid& g, std::vector<uint8_t>* wall, std::vector<float>* nx,
             std::vector<float>* ny) {
  const int w = g.width(), h = g.height();
  const auto& lo = g.logOdds();
  wall->assign(lo.size(), 0);
  nx->assign(lo.size(), 0.0f);
  ny->assign(lo.size(), 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      if (!(lo[i] > 0.0f)) continue;
      const bool open4 = (x > 0 && lo[i - 1] < 0.0f) || (x + 1 < w && lo[i + 1] < 0.0f) ||
                         (y > 0 && lo[i - w] < 0.0f) || (y + 1 < h && lo[i + w] < 0.0f);
      if (!open4) continue;
      (*wall)[i] = 1;
      double sxx = 0, syy = 0, sxy = 0, mx = 0, my = 0;
      int n = 0;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h || !(lo[yy * w + xx] > 0.0f)) continue;
          mx += dx, my += dy, sxx += dx * dx, syy += dy * dy, sxy += dx * dy, ++n;
        }
      if (n < 3) continue;
      mx /= n, my /= n;
      const double cxx = sxx / n - mx * mx, cyy = syy / n - my * my, cxy = sxy / n - mx * my;
      const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
      const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
      const double l1 = tr / 2 + disc, l2 = tr / 2 - disc;
      if (!(l1 > 1e-9) || l2 > 0.3 * l1) continue;  // no clear direction
      // principal direction (tangent) t, normal = t rotated by 90 deg
      double tx = std::fabs(cxy) > 1e-12 ? l1 - cyy : (cxx >= cyy ? 1.0 : 0.0);
      double ty = std::fabs(cxy) > 1e-12 ? cxy : (cxx >= cyy ? 0.0 : 1.0);
      const double tn = std::hypot(tx, ty);
      (*nx)[i] = static_cast<float>(-ty / tn);
      (*ny)[i] = static_cast<float>(tx / tn);
    }
}
}  // namespace

std::vector<int> ViewPlanner::visibleWalls(const OccupancyGrid& grid, const Pose2D& pose) const {
  std::vector<int> out;
  if (grid.size() == 0 || !finite(pose) || !validateViewPlannerParams(params_).empty()) return out;
  const Cell c = grid.worldToCell({pose.x, pose.y});
  if (!grid.inBounds(c)) return out;
  Context ctx;
  ctx.grid = &grid;
  wallsOf(grid, &ctx.wall, &ctx.nx, &ctx.ny);
  ctx.stamp.assign(grid.size(), 0);
  std::vector<Seen> seen;
  castFrom(ctx, c, &seen);
  for (const Seen& s : seen)
    if (angleOff(s.bearing, static_cast<float>(pose.theta)) <= s.max_off) out.push_back(s.cell);
  std::sort(out.begin(), out.end());
  return out;
}

namespace {
// The first bad input of plan() ("" when none).
std::string planInputError(const ViewPlannerParams& params, const OccupancyGrid& grid,
                           const std::vector<Point2D>& reach_from,
                           const std::vector<ExistingScan>& existing) {
  if (const std::string e = validateViewPlannerParams(params); !e.empty()) return e;
  if (grid.size() == 0 || grid.width() <= 0 || grid.height() <= 0) return "the grid has no cells";
  for (const auto& p : reach_from)
    if (!finite(p)) return "a start position is not finite";
  for (const auto& s : existing)
    if (!finite(s.pose)) return "an existing scan's pose is not finite";
  return "";
}

// A (candidate, heading) of the lazy greedy with its gain bound.
struct QueueItem {
  double gain;
  size_t cand;
  int heading;
  int need;  ///< the wall cells it must add (min_gain, or min_new_cells_unsettled)
  bool operator<(const QueueItem& o) const {
    if (gain != o.gain) return gain < o.gain;
    if (cand != o.cand) return cand > o.cand;  // deterministic ties: lower index first
    return heading > o.heading;
  }
};
}  // namespace

// Landmarks a scan from cell c with heading theta faces (Alg. 6.4 window, line of sight).
bool ViewPlanner::faces(const Context& ctx, const Point2D& from, double theta,
                        const Landmark2D& lm) const {
  const OccupancyGrid& grid = *ctx.grid;
  const double cell = grid.resolution();
  const double d = std::hypot(lm.x - from.x, lm.y - from.y);
  if (d < params_.landmark_min_range || d > params_.landmark_max_range) return false;
  if (angleOff(static_cast<float>(std::atan2(lm.y - from.y, lm.x - from.x)),
               static_cast<float>(theta)) > params_.half_cone)
    return false;
  for (double s = 0.0; s < d - 0.3; s += 0.5 * cell) {  // it sits in a wall: stop short
    const Cell q =
        grid.worldToCell({from.x + (lm.x - from.x) * s / d, from.y + (lm.y - from.y) * s / d});
    if (!grid.inBounds(q) || grid.classify(q.x, q.y) == CellClass::OCCUPIED) return false;
  }
  return true;
}

// Cover of the existing scans: done ones first (for existing_remaining), then all.
void ViewPlanner::coverExisting(Context& ctx, const std::vector<ExistingScan>& existing,
                                ViewPlanResult* res) const {
  const OccupancyGrid& grid = *ctx.grid;
  ctx.covered.assign(grid.size(), 0);
  std::vector<uint8_t>& covered = ctx.covered;
  std::vector<std::vector<int>> ex_cells(existing.size());
  std::vector<Seen> seen;
  for (size_t k = 0; k < existing.size(); ++k) {
    const Pose2D& p = existing[k].pose;
    const Cell c = grid.worldToCell({p.x, p.y});
    if (!grid.inBounds(c)) continue;
    seen.clear();
    castFrom(ctx, c, &seen);
    for (const Seen& s : seen)
      if (angleOff(s.bearing, static_cast<float>(p.theta)) <= s.max_off)
        ex_cells[k].push_back(s.cell);
    for (size_t j = 0; j < ctx.lms.size(); ++j)
      if (!ctx.faced[j] && faces(ctx, {p.x, p.y}, p.theta, ctx.lms[j])) ctx.faced[j] = 1;
  }
  for (size_t k = 0; k < existing.size(); ++k)
    if (existing[k].done)
      for (int i : ex_cells[k]) covered[i] = 1;
  res->existing_remaining.resize(existing.size(), 0);
  for (size_t k = 0; k < existing.size(); ++k)
    for (int i : ex_cells[k]) res->existing_remaining[k] += covered[i] ? 0 : 1;
  for (size_t k = 0; k < existing.size(); ++k)
    for (int i : ex_cells[k]) covered[i] = 1;
  for (uint8_t v : covered) res->covered_before += v;
  res->covered_after = res->covered_before;
}

// Cells reachable from the seeds through the clearance mask (eq. 4.1); empty without seeds.
std::vector<uint8_t> ViewPlanner::reachableFrom(const OccupancyGrid& grid,
                                                const std::vector<uint8_t>& mask,
                                                const std::vector<Point2D>& reach_from) const {
  std::vector<uint8_t> reachable;
  if (reach_from.empty()) return reachable;
  const int w = grid.width(), h = grid.height();
  std::vector<uint8_t> wave_mask = mask;
  std::vector<Cell> seeds;
  for (const auto& p : reach_from) {
    const Cell c = grid.worldToCell(p);
    if (!grid.inBounds(c)) continue;
    seeds.push_back(c);
    releaseAround(grid, c, params_.min_clearance + 2.0 * grid.resolution(), &wave_mask);
  }
  DistanceTransform dt;
  dt.compute(w, h, wave_mask, seeds);
  reachable.assign(grid.size(), 0);
  if (!seeds.empty())
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) reachable[y * w + x] = dt.reachable({x, y}) ? 1 : 0;
  return reachable;
}

// Candidate places (every candidate_spacing, with clearance, reachable) and the uncovered
// wall cells each sees (ctx.all_seen[ctx.offset[k] .. ctx.offset[k + 1]) for ctx.cands[k]).
void ViewPlanner::collectCandidates(Context& ctx, const std::vector<uint8_t>& mask,
                                    const std::vector<uint8_t>& reachable,
                                    ViewPlanResult* res) const {
  const OccupancyGrid& grid = *ctx.grid;
  const int w = grid.width(), h = grid.height();
  const double cell = grid.resolution();
  // Distance to the nearest wall cell nobody covers yet (OpenCV): a place farther than the
  // planning range from all of them cannot add anything and is not ray cast (the re-plan of a
  // grid that grew a little casts only near the new walls).
  cv::Mat uncovered(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    uint8_t* row = uncovered.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) row[x] = (ctx.wall[y * w + x] && !ctx.covered[y * w + x]) ? 0 : 255;
  }
  cv::Mat near_uncovered;
  cv::distanceTransform(uncovered, near_uncovered, cv::DIST_L2, 3);
  const float range_cells = static_cast<float>(params_.range / cell) + 1.0f;
  const int step = std::max(1, static_cast<int>(std::lround(params_.candidate_spacing / cell)));
  std::vector<Seen>& all_seen = ctx.all_seen;
  const bool track_unknown = params_.min_new_cells_unsettled > ctx.min_gain;
  std::vector<float> unknown;
  for (int y = step / 2; y < h; y += step)
    for (int x = step / 2; x < w; x += step) {
      const int i = y * w + x;
      if (mask[i] || !(grid.logOdds()[i] < 0.0f) || (!reachable.empty() && !reachable[i])) continue;
      ++res->candidates;
      if (near_uncovered.at<float>(y, x) > range_cells) continue;
      const size_t before = all_seen.size();
      unknown.clear();
      castFrom(ctx, {x, y}, &all_seen, track_unknown ? &unknown : nullptr);
      // only the cells nobody covers yet matter from here on
      size_t keep = before;
      for (size_t k = before; k < all_seen.size(); ++k)
        if (!ctx.covered[all_seen[k].cell]) all_seen[keep++] = all_seen[k];
      if (static_cast<int>(keep - before) < ctx.min_gain) keep = before;  // can never be chosen
      all_seen.resize(keep);
      if (keep == before) continue;
      ctx.cands.push_back({x, y});
      ctx.offset.push_back(all_seen.size());
      ctx.unknown.insert(ctx.unknown.end(), unknown.begin(), unknown.end());
      ctx.unk_offset.push_back(ctx.unknown.size());
    }
}

// Gain of (candidate, heading): uncovered wall cells in the cone.
int ViewPlanner::cellsGain(const Context& ctx, size_t ci, int k) const {
  int g = 0;
  for (size_t j = ctx.offset[ci]; j < ctx.offset[ci + 1]; ++j) {
    const Seen& s = ctx.all_seen[j];
    if (!ctx.covered[s.cell] && angleOff(s.bearing, ctx.heading[k]) <= s.max_off) ++g;
  }
  return g;
}

// Unfaced landmarks (candidate, heading) faces (the landmark bonus).
int ViewPlanner::landmarkCount(const Context& ctx, size_t ci, int k) const {
  int n = 0;
  const Point2D p = ctx.grid->cellToWorld(ctx.cands[ci]);
  for (size_t j = 0; j < ctx.lms.size(); ++j)
    if (!ctx.faced[j] && faces(ctx, p, ctx.heading[k], ctx.lms[j])) ++n;
  return n;
}

// Greedy set cover over (candidate, heading) with the gain of cellsGain() + the landmark bonus.
void ViewPlanner::chooseScans(Context& ctx, ViewPlanResult* res) const {
  const int H = params_.headings;
  const int min_gain = ctx.min_gain;
  ctx.heading.resize(H);
  for (int k = 0; k < H; ++k) ctx.heading[k] = static_cast<float>(2.0 * M_PI * k / H);
  const std::vector<float>& heading = ctx.heading;
  const bool no_lms = ctx.lms.empty();
  const double cone_rays = raysPerCast(*ctx.grid) * params_.half_cone / M_PI;
  std::priority_queue<QueueItem> queue;
  for (size_t ci = 0; ci < ctx.cands.size(); ++ci) {
    std::vector<int> g(H, 0);
    for (size_t j = ctx.offset[ci]; j < ctx.offset[ci + 1]; ++j) {
      const Seen& s = ctx.all_seen[j];
      for (int k = 0; k < H; ++k)
        if (angleOff(s.bearing, heading[k]) <= s.max_off) ++g[k];
    }
    // unsettled headings: more than unsettled_fraction of the cone's rays end in Unknown
    std::vector<int> u(H, 0);
    for (size_t j = ctx.unk_offset[ci]; j < ctx.unk_offset[ci + 1]; ++j)
      for (int k = 0; k < H; ++k)
        if (angleOff(ctx.unknown[j], heading[k]) <= params_.half_cone) ++u[k];
    for (int k = 0; k < H; ++k) {
      const double gain =
          g[k] + (no_lms ? 0.0 : params_.landmark_bonus * landmarkCount(ctx, ci, k));
      const int need = u[k] > params_.unsettled_fraction * cone_rays
                           ? std::max(min_gain, params_.min_new_cells_unsettled)
                           : min_gain;
      if (gain >= need && g[k] >= need) queue.push({gain, ci, k, need});
    }
  }
  // Lazy greedy: gains only shrink as the cover grows, so a re-evaluated top that still beats
  // the next bound is the true maximum.
  while (!queue.empty() && static_cast<int>(res->scans.size()) < params_.max_scans) {
    QueueItem top = queue.top();
    queue.pop();
    const int cells_now = cellsGain(ctx, top.cand, top.heading);
    const int lm_now = no_lms ? 0 : landmarkCount(ctx, top.cand, top.heading);
    const double gain_now = cells_now + params_.landmark_bonus * lm_now;
    if (gain_now < top.need || cells_now < top.need) continue;  // a landmark alone is no scan
    if (!queue.empty() && gain_now < queue.top().gain) {
      queue.push({gain_now, top.cand, top.heading, top.need});
      continue;
    }
    PlannedScan s;
    const Point2D p = ctx.grid->cellToWorld(ctx.cands[top.cand]);
    s.pose = Pose2D{p.x, p.y, normalizeAngle(heading[top.heading])};
    s.new_cells = cells_now;
    s.landmarks = lm_now;
    for (size_t j = ctx.offset[top.cand]; j < ctx.offset[top.cand + 1]; ++j) {
      const Seen& q = ctx.all_seen[j];
      if (angleOff(q.bearing, heading[top.heading]) <= q.max_off) {
        ++s.seen_cells;
        ctx.covered[q.cell] = 1;
      }
    }
    for (size_t j = 0; j < ctx.lms.size(); ++j)
      if (!ctx.faced[j] && faces(ctx, p, heading[top.heading], ctx.lms[j])) ctx.faced[j] = 1;
    res->covered_after += cells_now;
    res->scans.push_back(s);
  }
}

ViewPlanResult ViewPlanner::plan(const OccupancyGrid& grid, const std::vector<Point2D>& reach_from,
                                 const std::vector<ExistingScan>& existing,
                                 const std::vector<Landmark2D>& landmarks) const {
  ViewPlanResult res;
  if (const std::string e = planInputError(params_, grid, reach_from, existing); !e.empty()) {
    res.error = "view planner: " + e;
    return res;
  }
  Context ctx;
  ctx.grid = &grid;
  wallsOf(grid, &ctx.wall, &ctx.nx, &ctx.ny);
  ctx.stamp.assign(grid.size(), 0);
  for (uint8_t v : ctx.wall) res.wall_cells += v;
  ctx.min_gain = minGain(res.wall_cells);
  for (const auto& l : landmarks)
    if (std::isfinite(l.x) && std::isfinite(l.y)) ctx.lms.push_back(l);
  ctx.faced.assign(ctx.lms.size(), 0);
  coverExisting(ctx, existing, &res);
  res.ok = true;
  if (params_.max_scans == 0 || res.wall_cells == 0) return res;

  // Candidate places: clearance (inflated mask) and reachable from the seeds (eq. 4.1).
  TraversabilityParams tp;
  tp.robot_radius = params_.min_clearance;
  const std::vector<uint8_t> mask = traversabilityMask(grid, tp);
  std::vector<uint8_t> reach_mask;  // the slaves' own inflation (reach_clearance)
  if (params_.reach_clearance >= 0.0 && params_.reach_clearance != params_.min_clearance &&
      !reach_from.empty()) {
    TraversabilityParams rp = tp;
    rp.robot_radius = params_.reach_clearance;
    reach_mask = traversabilityMask(grid, rp);
  }
  const std::vector<uint8_t> reachable =
      reachableFrom(grid, reach_mask.empty() ? mask : reach_mask, reach_from);
  collectCandidates(ctx, mask, reachable, &res);
  chooseScans(ctx, &res);
  return res;
}

}  // namespace exploration
}  // namespace coop_mapping
