// `features: auto`: doors, extinguishers and distractors placed along straight wall runs of
// any floor plan, at any angle, deterministically from a seed (issue 3: any real building
// map can be used as a world; issue 18: real maps and rotated plans are not axis-aligned).
//
// Wall runs: the boundary contours of the free cells (cv::findContours), split into straight
// pieces by cv::approxPolyDP with the wall-face tolerance, each piece line-fitted
// (cv::fitLine). Spots every 0.25 m along the runs are shuffled with the seed; a spot takes a
// landmark when its slot fits the run, the wall behind it is straight over the slot
// (fitWallSpot: rays cast back onto the face, total-least-squares line), 1 m in front of it
// is free and lies in the main free area (the team can get there), and it keeps 0.6 m from
// the other landmarks and the explicit starts.
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim {

namespace {
constexpr double kSpotStep = 0.25;    ///< spacing of the candidate spots along a run (m)
constexpr double kMinRun = 0.5;       ///< shortest wall run reported (m)
constexpr double kFreeInFront = 1.0;  ///< free space in front of every auto landmark (m)
constexpr double kGap = 0.6;          ///< free distance between landmarks (m)
constexpr double kStartGap = 0.8;     ///< distance of a landmark from an explicit start (m)
constexpr double kSlotMargin = 0.15;  ///< wall on each side of a door's frame (m)

struct Spot {
  Eigen::Vector2d face;  ///< point on the wall face (approximate; fitWallSpot refines it)
  double yaw;            ///< outward normal
  double room;           ///< straight wall on each side of the point along the run (m)
};

// What was tried for one kind, to say why fewer were placed.
struct Tally {
  int spots = 0;         ///< spots on runs long enough for the slot
  int not_straight = 0;  ///< the wall behind is not straight over the slot
  int blocked = 0;       ///< less than kFreeInFront free in front
  int crowded = 0;       ///< too close to another landmark or a start (or overlapping)
};

std::string why(int missing, const Tally& t, double run_m, double tol) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(2);
  os << missing << " not placed: ";
  if (t.spots == 0) {
    os << "no wall run >= " << run_m << " m";
    return os.str();
  }
  os << "all " << t.spots << " spots on wall runs >= " << run_m << " m taken or rejected (";
  const char* sep = "";
  auto part = [&](int n, const char* what) {
    if (n <= 0) return;
    os << sep << n << " " << what;
    sep = ", ";
  };
  std::ostringstream straight;
  straight.setf(std::ios::fixed);
  straight.precision(2);
  straight << "wall not straight within " << tol << " m";
  part(t.not_straight, straight.str().c_str());
  part(t.blocked, "less than 1.0 m free in front");
  part(t.crowded, "within 0.6 m of another landmark or a start");
  os << ")";
  return os.str();
}

void appendCount(std::ostringstream& os, const char* name, const FeatureCount& c) {
  os << name << " " << c.asked << " asked, " << c.placed << " placed";
  if (c.outside_main > 0) {
    os << " (" << c.outside_main
       << " with no main free area in front: too few spots there, the team may not reach these)";
  }
  if (!c.why.empty()) os << " (" << c.why << ")";
}
}  // namespace

std::string FeatureReport::summary() const {
  if (!requested) return "features: none asked";
  std::ostringstream os;
  os << "features (auto, seed " << seed << "): ";
  appendCount(os, "doors", doors);
  os << "; ";
  appendCount(os, "extinguishers", extinguishers);
  os << "; ";
  appendCount(os, "distractors", distractors);
  os.setf(std::ios::fixed);
  os.precision(0);
  os << "; " << wall_runs << " wall runs >= 0.5 m (" << wall_run_m << " m)";
  return os.str();
}

bool World::inMainFreeArea(double x, double y) const {
  if (!isFree(x, y) || main_area_.empty()) return false;
  const Eigen::Vector2i c = cellOf(x, y);
  return main_area_.at<uint8_t>(c.y(), c.x()) != 0;
}

std::vector<WallRun> World::wallRuns(double min_length) const {
  std::vector<WallRun> runs;
  const double res = resolution();
  // Free = 255 with a solid border: findContours ignores the outermost pixel row.
  cv::Mat pad;
  cv::copyMakeBorder(plan_.solid, pad, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(1));
  cv::Mat free_pad;
  cv::compare(pad, 0, free_pad, cv::CMP_EQ);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(free_pad, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  const double eps = wallFaceTolerance() / res;  // cells
  const double min_cells = std::max(2.0, min_length / res);
  // A contour step is 1 or sqrt(2) cells.
  const size_t min_pts = static_cast<size_t>(std::max(3.0, std::floor(min_cells / 1.5)));
  auto solidPad = [&](double x, double y) {
    const int ix = static_cast<int>(std::lround(x)), iy = static_cast<int>(std::lround(y));
    if (ix < 0 || iy < 0 || ix >= pad.cols || iy >= pad.rows) return true;
    return pad.at<uint8_t>(iy, ix) != 0;
  };
  std::vector<cv::Point> poly, pts;
  for (const auto& c : contours) {
    const int N = static_cast<int>(c.size());
    if (static_cast<size_t>(N) < min_pts) continue;
    cv::approxPolyDP(c, poly, eps, true);
    const int m = static_cast<int>(poly.size());
    if (m < 2) continue;
    // Indices of the vertices in the contour (approxPolyDP keeps the cyclic order but may
    // start anywhere); a vertex found out of order just gives a piece that fails the
    // residual check below.
    std::vector<int> idx(m, -1);
    for (int j = 0; j < N; ++j) {
      if (c[j] == poly[0]) {
        idx[0] = j;
        break;
      }
    }
    if (idx[0] < 0) continue;
    int j = idx[0];
    for (int k = 1; k < m; ++k) {
      for (int step = 1; step <= N; ++step) {
        const int q = (j + step) % N;
        if (c[q] == poly[k]) {
          idx[k] = q;
          j = q;
          break;
        }
      }
      if (idx[k] < 0) break;
    }
    for (int k = 0; k < m; ++k) {
      const int i0 = idx[k], i1 = idx[(k + 1) % m];
      if (i0 < 0 || i1 < 0) break;
      const int span = (i1 - i0 + N) % N;
      if (static_cast<size_t>(span + 1) < min_pts) continue;
      pts.clear();
      for (int s = 0; s <= span; ++s) pts.push_back(c[(i0 + s) % N]);
      cv::Vec4f line;
      cv::fitLine(pts, line, cv::DIST_L2, 0, 0.01, 0.01);
      const Eigen::Vector2d u(line[0], line[1]), p0(line[2], line[3]);
      const Eigen::Vector2d perp(-u.y(), u.x());
      double smin = std::numeric_limits<double>::infinity(), smax = -smin, resid = 0.0;
      int votes = 0;
      for (const auto& p : pts) {
        const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - p0;
        smin = std::min(smin, d.dot(u));
        smax = std::max(smax, d.dot(u));
        resid = std::max(resid, std::abs(d.dot(perp)));
        // Which side is solid: the contour runs over free cells next to the wall.
        votes += static_cast<int>(solidPad(p.x + perp.x(), p.y + perp.y())) -
                 static_cast<int>(solidPad(p.x - perp.x(), p.y - perp.y()));
      }
      if (resid > eps + 0.5 || votes == 0) continue;
      if ((smax - smin) * res < min_length) continue;
      const Eigen::Vector2d n = votes > 0 ? Eigen::Vector2d(-perp) : perp;
      // Padded pixel (x, y) is cell (x - 1, y - 1); the face is half a cell behind the
      // centres of the free cells along it.
      auto world = [&](double s) {
        const Eigen::Vector2d g = p0 + u * s - Eigen::Vector2d(1.0, 1.0);
        return Eigen::Vector2d(plan_.origin + res * (g + Eigen::Vector2d(0.5, 0.5)) -
                               n * 0.5 * res);
      };
      WallRun r;
      r.a = world(smin);
      r.b = world(smax);
      r.normal = n;
      runs.push_back(r);
    }
  }
  return runs;
}

// The largest offset along nn (from c) of the wall cells' outlines over the span
// |s| <= half about the foot of p_in on the fitted line (at least rmax).
double World::frontMostOffset(const Eigen::Vector2d& c, const Eigen::Vector2d& nn, double rmin,
                              double rmax, double probe, const Eigen::Vector2d& p_in,
                              double half) const {
  const double res = resolution();
  const Eigen::Vector2d an(-nn.y(), nn.x());
  const Eigen::Vector2d lo = c + nn * (rmin - 2.0 * res), hi = c + nn * (rmax + probe);
  double front_off = rmax;
  // The foot of the asked position on the fitted line (offset 0), the span's centre.
  const Eigen::Vector2d f0 = p_in - nn * (p_in - c).dot(nn);
  Eigen::Vector2d bmin = lo.cwiseMin(hi), bmax = lo.cwiseMax(hi);
  for (double sg : {-1.0, 1.0}) {
    bmin = bmin.cwiseMin(f0 + an * sg * half + nn * (rmin - 2.0 * res));
    bmax = bmax.cwiseMax(f0 + an * sg * half + nn * (rmax + probe));
    bmin = bmin.cwiseMin(f0 + an * sg * half + nn * (rmax + probe));
    bmax = bmax.cwiseMax(f0 + an * sg * half + nn * (rmin - 2.0 * res));
  }
  const Eigen::Vector2i c0 = cellOf(bmin.x(), bmin.y()), c1 = cellOf(bmax.x(), bmax.y());
  for (int iy = c0.y(); iy <= c1.y(); ++iy) {
    for (int ix = c0.x(); ix <= c1.x(); ++ix) {
      if (isFreeCell(ix, iy)) continue;
      const Eigen::Vector2d cc = cellCentre(ix, iy) - f0;
      // Cells reaching into the span (a corner of one centred up to 0.71 cells beyond).
      if (std::abs(cc.dot(an)) > half + 0.71 * res || cc.dot(nn) > rmax + probe) continue;
      // The cell's outline clipped to the span |s| <= half: its 4 edges.
      const double h2 = 0.5 * res;
      const Eigen::Vector2d cn[4] = {cc + Eigen::Vector2d(-h2, -h2), cc + Eigen::Vector2d(h2, -h2),
                                     cc + Eigen::Vector2d(h2, h2), cc + Eigen::Vector2d(-h2, h2)};
      for (int q = 0; q < 4; ++q) {
        const Eigen::Vector2d& e0 = cn[q];
        const Eigen::Vector2d& e1 = cn[(q + 1) % 4];
        const double s0 = e0.dot(an), s1 = e1.dot(an);
        double u0 = 0.0, u1 = 1.0;  // the part of e0 + u (e1 - e0) inside the span
        if (std::abs(s1 - s0) > 1e-12) {
          const double ua = (-half - s0) / (s1 - s0), ub = (half - s0) / (s1 - s0);
          u0 = std::max(u0, std::min(ua, ub));
          u1 = std::min(u1, std::max(ua, ub));
        } else if (std::abs(s0) > half) {
          continue;
        }
        if (u0 > u1) continue;
        for (double u : {u0, u1}) front_off = std::max(front_off, (e0 + u * (e1 - e0)).dot(nn));
      }
    }
  }
  return front_off;
}

World::SpotResult World::fitWallSpot(Eigen::Vector2d* pos, double* yaw, double half,
                                     double front) const {
  const double res = resolution(), tol = wallFaceTolerance();
  Eigen::Vector2d n(std::cos(*yaw), std::sin(*yaw));
  const Eigen::Vector2d start = *pos + n * 0.3;
  if (!isFree(start.x(), start.y())) return SPOT_NO_FRONT;
  const double t0 = castRay(start.x(), start.y(), std::atan2(-n.y(), -n.x()), 1.0);
  if (t0 >= 1.0) return SPOT_NO_WALL;
  Eigen::Vector2d f = start - n * t0;
  const double probe = tol + 2.0 * res, reach = 2.0 * probe + tol;
  // Samples every half cell or closer (no one-cell gap slips between two), one at s = 0.
  const int k = 2 * std::clamp(static_cast<int>(std::ceil(2.0 * half / res)), 1, 400);
  std::vector<Eigen::Vector2d> hits(static_cast<size_t>(k) + 1);
  auto along = [&](int i) { return -half + 2.0 * half * i / k; };
  // Three fits: the first from the asked normal (may be off by some degrees), the last
  // must be straight within the tolerance.
  constexpr int kIters = 3;
  const Eigen::Vector2d p_in = *pos;
  for (int iter = 0; iter < kIters; ++iter) {
    // The span is centred on the foot of the asked position on the current face line.
    f = p_in + n * (f - p_in).dot(n);
    const Eigen::Vector2d a(-n.y(), n.x());
    const double back = std::atan2(-n.y(), -n.x());
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int i = 0; i <= k; ++i) {
      const Eigen::Vector2d q = f + a * along(i) + n * probe;
      if (!isFree(q.x(), q.y())) return SPOT_NOT_STRAIGHT;  // something stands on the wall
      const double t = castRay(q.x(), q.y(), back, reach);
      if (t >= reach) return SPOT_NOT_STRAIGHT;  // a gap in the wall
      hits[i] = q - n * t;
      c += hits[i];
    }
    c /= (k + 1);
    // Total least squares line through the face points.
    double sxx = 0, sxy = 0, syy = 0;
    for (const auto& h : hits) {
      const Eigen::Vector2d d = h - c;
      sxx += d.x() * d.x();
      sxy += d.x() * d.y();
      syy += d.y() * d.y();
    }
    const double phi = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
    Eigen::Vector2d nn(-std::sin(phi), std::cos(phi));
    // Axis-aligned walls give exact axis normals (no 6e-17 from cos(pi/2)).
    for (int ax = 0; ax < 2; ++ax) {
      if (std::abs(nn[ax]) < 1e-12) {
        nn[ax] = 0.0;
        nn[1 - ax] = nn[1 - ax] > 0 ? 1.0 : -1.0;
      }
    }
    if (nn.dot(n) < 0) nn = -nn;
    if (nn.dot(n) < std::cos(30.0 * M_PI / 180.0)) return SPOT_NOT_STRAIGHT;
    double rmin = std::numeric_limits<double>::infinity(), rmax = -rmin;
    for (const auto& h : hits) {
      const double r = (h - c).dot(nn);
      rmin = std::min(rmin, r);
      rmax = std::max(rmax, r);
    }
    if (iter == kIters - 1) {
      // The front-most face line: no corner of a wall cell over the span stands in front
      // of it (a digitised wall at an angle pokes its cell corners out between the rays).
      const double front_off = frontMostOffset(c, nn, rmin, rmax, probe, p_in, half);
      if (front_off - rmin > tol) return SPOT_NOT_STRAIGHT;
      rmax = front_off;
    }
    // The front-most face line, at the foot of the asked position.
    f = p_in - nn * (p_in - c).dot(nn) + nn * rmax;
    n = nn;
  }
  f = p_in + n * (f - p_in).dot(n);
  if (front > 0.0) {
    const Eigen::Vector2d a(-n.y(), n.x());
    for (double d = 0.5 * res; d <= front + 1e-9; d += res) {
      for (int i = 0; i <= k; ++i) {
        const Eigen::Vector2d q = f + a * along(i) + n * d;
        if (!isFree(q.x(), q.y())) return SPOT_BLOCKED;
      }
    }
  }
  *pos = f;
  *yaw = std::atan2(n.y(), n.x());
  return SPOT_OK;
}

namespace {
// The candidate spots every kSpotStep along the wall runs, shuffled by the seed; *run_m gets
// the runs' total length.
std::vector<Spot> shuffledSpots(const std::vector<WallRun>& runs, double res, uint32_t seed,
                                double* run_m) {
  std::vector<Spot> spots;
  for (const auto& r : runs) {
    const double L = r.length();
    *run_m += L;
    const Eigen::Vector2d u = (r.b - r.a) / L;
    const int steps = static_cast<int>(std::floor(L / kSpotStep));
    const double s0 = 0.5 * (L - steps * kSpotStep);
    const double yaw = std::atan2(r.normal.y(), r.normal.x());
    for (int i = 0; i <= steps; ++i) {
      const double s = s0 + i * kSpotStep;
      spots.push_back({r.a + u * s, yaw, std::min(s, L - s) + 0.5 * res});
    }
  }
  std::mt19937 rng(seed);
  // Fisher-Yates with our own index draws: std::shuffle's sequence is library-defined.
  for (size_t i = spots.size(); i > 1; --i) {
    const size_t j = rng() % i;
    std::swap(spots[i - 1], spots[j]);
  }
  return spots;
}

// The landmark of one kind (0 door, 1 extinguisher, 2 distractor: bins and panels in turn),
// the half width of its wall fit, the distance it keeps to others and its offset from the wall.
void autoLandmark(int kind, int placed_distractors, double wall_height, Landmark* lm,
                  double* fit_half, double* r_keep, double* off) {
  if (kind == 0) {
    lm->type = LandmarkType::DOOR;
    lm->width = 1.0;
    lm->frame_width = 0.06;
    lm->height = std::min(2.0, wall_height - 0.3);
    lm->colour = Rgb{30, 60, 190};
    *fit_half = 0.5 * lm->width + lm->frame_width;
    *r_keep = *fit_half;
  } else if (kind == 1) {
    lm->type = LandmarkType::EXTINGUISHER;
    lm->radius = 0.075;
    lm->height = 0.40;
    lm->z_min = 0.80;
    lm->width = 2 * lm->radius;
    lm->colour = Rgb{200, 25, 25};
    *fit_half = 0.2;
    *r_keep = 0.2;
    *off = lm->radius + 0.03;
  } else if (placed_distractors % 2 == 0) {
    lm->type = LandmarkType::BIN;
    lm->radius = 0.20;
    lm->height = 0.60;
    lm->width = 0.4;
    lm->colour = Rgb{200, 25, 25};
    *fit_half = 0.25;
    *r_keep = 0.3;
    *off = lm->radius + 0.05;
  } else {
    lm->type = LandmarkType::PANEL;
    lm->width = 0.5;
    lm->height = 0.35;
    lm->z_min = 1.0;
    lm->depth = 0.02;
    lm->colour = Rgb{30, 60, 190};
    *fit_half = 0.3;
    *r_keep = 0.3;
  }
}

}  // namespace

std::array<int, 3> World::placeFeaturesAuto(uint32_t seed, int doors, int extinguishers,
                                            int distractors) {
  FeatureReport& rep = feature_report_;
  rep = FeatureReport();
  rep.requested = true;
  rep.seed = seed;
  rep.doors.asked = doors;
  rep.extinguishers.asked = extinguishers;
  rep.distractors.asked = distractors;
  const double res = resolution(), tol = wallFaceTolerance();
  const std::vector<WallRun> runs = wallRuns(kMinRun);
  rep.wall_runs = static_cast<int>(runs.size());
  const std::vector<Spot> spots = shuffledSpots(runs, res, seed, &rep.wall_run_m);
  auto farFromOthers = [&](const Eigen::Vector2d& p, double r) {
    for (const auto& lm : landmarks_) {
      const double ro = lm.isCylinder() ? lm.radius + 0.1 : 0.5 * lm.width + lm.frame_width;
      if ((lm.position - p).norm() < r + ro + kGap) return false;
    }
    for (const auto& kv : starts_) {
      if (std::hypot(kv.second.x - p.x(), kv.second.y - p.y()) < r + kStartGap) return false;
    }
    return true;
  };
  auto reachable = [&](const Eigen::Vector2d& face, const Eigen::Vector2d& n) {
    for (double d : {0.5, 0.75, 1.0}) {
      const Eigen::Vector2d q = face + n * d;
      if (inMainFreeArea(q.x(), q.y())) return true;
    }
    return false;
  };
  std::array<int, 3> placed = {0, 0, 0};
  const int total[3] = {doors, extinguishers, distractors};
  FeatureCount* counts[3] = {&rep.doors, &rep.extinguishers, &rep.distractors};
  for (int kind = 0; kind < 3; ++kind) {
    Tally tally;
    // Slot on the wall (half width, along the run) and the run length it needs.
    const double door_half = 0.5 * 1.0 + 0.06;
    const double need[3] = {door_half + kSlotMargin, 0.3, 0.4};
    // Pass 0 keeps to spots whose front lies in the main free area; when they run out,
    // pass 1 takes the others too and the report says how many are outside it.
    for (int pass = 0; pass < 2 && placed[kind] < total[kind]; ++pass) {
      for (const auto& sp : spots) {
        if (placed[kind] >= total[kind]) break;
        if (sp.room < need[kind]) continue;
        const Eigen::Vector2d n0(std::cos(sp.yaw), std::sin(sp.yaw));
        if (reachable(sp.face, n0) != (pass == 0)) continue;  // the other pass's spot
        ++tally.spots;
        Landmark lm;
        double fit_half = 0.0, r_keep = 0.0, off = 0.0;
        autoLandmark(kind, placed[2], wall_height_, &lm, &fit_half, &r_keep, &off);
        if (!farFromOthers(sp.face + n0 * off, r_keep)) {
          ++tally.crowded;
          continue;
        }
        Eigen::Vector2d pos = sp.face;
        double yaw = sp.yaw;
        const SpotResult fit = fitWallSpot(&pos, &yaw, fit_half, kFreeInFront);
        if (fit == SPOT_BLOCKED) {
          ++tally.blocked;
          continue;
        }
        if (fit != SPOT_OK) {
          ++tally.not_straight;
          continue;
        }
        const Eigen::Vector2d n(std::cos(yaw), std::sin(yaw));
        lm.position = pos + n * off;
        lm.yaw = yaw;
        std::string err;
        if (!farFromOthers(lm.position, r_keep) || !insertLandmark(lm, &err)) {
          ++tally.crowded;
          continue;
        }
        ++placed[kind];
        if (pass == 1) ++counts[kind]->outside_main;
      }
    }
    counts[kind]->placed = placed[kind];
    if (placed[kind] < total[kind]) {
      counts[kind]->why = why(total[kind] - placed[kind], tally, 2.0 * need[kind], tol);
    }
  }
  return placed;
}

}  // namespace sim
}  // namespace coop_mapping
