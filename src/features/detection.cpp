#include "coop_mapping/features/detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "scratch.h"

namespace coop_mapping {
namespace features {

namespace {

inline double pixelAt(const cv::Mat& gray, int line, int t, bool horizontal_edge) {
  // Vertical edge: `line` is a row, t runs along x. Horizontal edge: `line` is a column.
  return horizontal_edge ? gray.at<uint8_t>(t, line) : gray.at<uint8_t>(line, t);
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

cv::Mat regionMask(const Region& r) {
  cv::Mat m = detail::scratch(detail::kMask, r.bbox.height, r.bbox.width, CV_8U);
  m.setTo(0);
  for (const cv::Point& p : r.points) m.ptr<uint8_t>(p.y - r.bbox.y)[p.x - r.bbox.x] = 255;
  return m;
}

/// cannyEdges into this thread's scratch (valid until the next call).
cv::Mat cannyScratch(const cv::Mat& gray, const cv::Rect& roi, double low, double high) {
  const cv::Rect r = roi & cv::Rect(0, 0, gray.cols, gray.rows);
  if (r.area() == 0) return cv::Mat::zeros(roi.size(), CV_8U);
  cv::Mat edges = detail::scratch(detail::kEdges, r.height, r.width, CV_8U);
  cv::Canny(gray(r), edges, low, high, 3, true);
  return edges;
}

/// Holes of a region mask (255 where the mask is 0) in scratch.
cv::Mat holesOf(const cv::Mat& mask) {
  cv::Mat h = detail::scratch(detail::kHoles, mask.rows, mask.cols, CV_8U);
  cv::compare(mask, 0, h, cv::CMP_EQ);
  return h;
}

/// Coverage of edge pixels (+-1 px) along column (vertical) or row `c` of the ROI edge image.
int edgeCount(const cv::Mat& edges, bool vertical, int c) {
  const int n = vertical ? edges.rows : edges.cols;
  const int extent = vertical ? edges.cols : edges.rows;
  int count = 0;
  for (int t = 0; t < n; ++t) {
    bool e = false;
    for (int k = -1; k <= 1 && !e; ++k) {
      const int cc = c + k;
      if (cc < 0 || cc >= extent) continue;
      e = vertical ? edges.at<uint8_t>(t, cc) != 0 : edges.at<uint8_t>(cc, t) != 0;
    }
    count += e;
  }
  return count;
}

/// Outer frame edge (6.4.2 stage 3, "frame lines"): the door frame is a strip of another
/// colour between the leaf and the wall, so its outer edge is a step parallel to the leaf
/// border `pos(t)`, 3..search px beyond it. Deviation from the first implementation (Canny
/// with the leaf's thresholds): a light frame on a light wall is a step of ~30 grey levels by
/// day and ~7-10 at night with sigma-6 noise, which Canny at 40/120 misses on most doors
/// (recall 0.31). The step is measured on the grey image as the mean centred difference
/// across the line; it must keep its sign along the whole line (>= min_coverage of 8
/// segments with at least 0.35 of the mean step), so a partial edge does not count.
/// `value(row, col)` is the image; returns the offset (px) of the strongest step, or -1.
template <typename PosFn, typename ValueFn>
double outerEdgeIn(ValueFn value, int cols, int rows, bool vertical, PosFn pos, int t_lo, int t_hi,
                   int out_dir, int search, double min_step, double min_coverage) {
  const int n = t_hi - t_lo + 1;
  const int extent = vertical ? cols : rows;
  if (n < 8) return -1;
  constexpr int kSeg = 8;
  double best_k = -1, best_step = 0;
  for (int k = 3; k <= search; ++k) {
    double seg[kSeg] = {0};
    int seg_n[kSeg] = {0};
    double sum = 0;
    int count = 0;
    for (int t = t_lo; t <= t_hi; ++t) {
      const int c = static_cast<int>(std::lround(pos(t) + out_dir * k));
      if (c - 1 < 0 || c + 1 >= extent) continue;
      const int a = c + out_dir, b = c - out_dir;
      const double d = vertical ? value(t, a) - value(t, b) : value(a, t) - value(b, t);
      const int sidx = std::min(kSeg - 1, (t - t_lo) * kSeg / n);
      seg[sidx] += d;
      ++seg_n[sidx];
      sum += d;
      ++count;
    }
    if (count < n / 2) continue;
    const double mean = sum / count;
    if (std::fabs(mean) < min_step) continue;
    int good = 0;
    for (int q = 0; q < kSeg; ++q)
      good += seg_n[q] > 0 && seg[q] / seg_n[q] * mean > 0 &&
              std::fabs(seg[q] / seg_n[q]) >= 0.35 * std::fabs(mean);
    if (good < min_coverage * kSeg) continue;
    if (std::fabs(mean) > best_step) {
      best_step = std::fabs(mean);
      best_k = k;
    }
  }
  return best_k;
}

/// The outer edge on the grey image, else on the warm-cold chroma R - B (a neutral frame
/// on a warm wall of the same brightness, as in the simulator's doors seen at 50 deg).
template <typename PosFn>
double outerEdge(const Preprocessed& pre, bool vertical, PosFn pos, int t_lo, int t_hi, int out_dir,
                 int search, double min_step, double min_coverage) {
  const cv::Mat& g = pre.gray;
  const double k =
      outerEdgeIn([&g](int y, int x) { return double(g.at<uint8_t>(y, x)); }, g.cols, g.rows,
                  vertical, pos, t_lo, t_hi, out_dir, search, min_step, min_coverage);
  if (k > 0) return k;
  const cv::Mat& bgr = pre.bgr;
  return outerEdgeIn(
      [&bgr](int y, int x) {
        const cv::Vec3b& p = bgr.at<cv::Vec3b>(y, x);
        return double(p[2]) - p[0];
      },
      g.cols, g.rows, vertical, pos, t_lo, t_hi, out_dir, search, min_step, min_coverage);
}

/// Hough transform (1 px, 1 deg) of a strip's edge image; lines as (rho, theta, votes). The
/// edges are first thickened by 1 px across the line direction (`across_x`: the line runs
/// vertically), the +-1 px tolerance of the coverage method: Canny lines wander by a pixel.
std::vector<cv::Vec3f> houghLines(const cv::Mat& edges, double min_theta, double max_theta,
                                  bool across_x) {
  thread_local cv::Mat thick;
  cv::dilate(edges, thick,
             cv::getStructuringElement(cv::MORPH_RECT, across_x ? cv::Size(3, 1) : cv::Size(1, 3)));
  std::vector<cv::Vec3f> lines;
  cv::HoughLines(thick, lines, 1, CV_PI / 180, 3, 0, 0, min_theta, max_theta);
  // Votes of the thickened line count each row (column) at most about once more: clamp to
  // the line's length in the caller.
  return lines;
}

/// Border by Hough: the line with most votes within +-2 px of `border` at the strip's
/// middle (within 3 deg of the strip direction: the level camera keeps verticals vertical).
void houghBorder(const cv::Mat& edges, bool vertical, int offset, int border, int* best,
                 int* votes) {
  *best = -1;
  *votes = 0;
  const double mid = 0.5 * ((vertical ? edges.rows : edges.cols) - 1);
  const double tol = 3 * CV_PI / 180;
  // OpenCV's normal form x cos(theta) + y sin(theta) = rho: a vertical line has theta near 0
  // or pi, a horizontal one near pi/2.
  const std::vector<std::pair<double, double>> ranges =
      vertical ? std::vector<std::pair<double, double>>{{0.0, tol}, {CV_PI - tol, CV_PI}}
               : std::vector<std::pair<double, double>>{{0.5 * CV_PI - tol, 0.5 * CV_PI + tol}};
  for (const auto& range : ranges) {
    for (const cv::Vec3f& l : houghLines(edges, range.first, range.second, vertical)) {
      const double ct = std::cos(l[1]), st = std::sin(l[1]);
      const double den = vertical ? ct : st;
      if (std::fabs(den) < 0.5) continue;
      const double pos = (l[0] - mid * (vertical ? st : ct)) / den + offset;
      const int c = static_cast<int>(std::lround(pos));
      if (std::abs(c - border) > 2) continue;
      if (l[2] > *votes ||
          (l[2] == *votes && *best >= 0 && std::abs(c - border) < std::abs(*best - border))) {
        *votes = static_cast<int>(l[2]);
        *best = c;
      }
    }
  }
}

/// Top/bottom border by Hough: among the lines of the strip (theta 90 +- 35 deg) the one
/// with most votes within 2 px of the coarse line y = a + s x at mid x; returns votes /
/// length and the line in image coordinates.
double houghHorizontal(const cv::Mat& edges, const cv::Rect& roi, double a, double s, int x_lo,
                       int x_hi, double* out_a, double* out_s) {
  const double xm = 0.5 * (x_lo + x_hi);
  double best = 0;
  for (const cv::Vec3f& l : houghLines(edges, 0.5 * CV_PI - 0.61, 0.5 * CV_PI + 0.61, false)) {
    const double ct = std::cos(l[1]), st = std::sin(l[1]);
    if (std::fabs(st) < 0.5) continue;
    // In the strip: x' cos + y' sin = rho, x' = x - roi.x, y' = y - roi.y.
    const double slope = -ct / st;
    const double ia = l[0] / st + roi.y - slope * roi.x;
    if (std::fabs((ia + slope * xm) - (a + s * xm)) > 2.0) continue;
    if (l[2] > best) {
      best = l[2];
      *out_a = ia;
      *out_s = slope;
    }
  }
  return std::min(1.0, best / (x_hi - x_lo + 1));
}

/// Frame lines next to one border of the region (6.4.2 stage 3): the inner line is the
/// edge within 2 px of the region border (the leaf border, placed to subpixel precision);
/// the outer line a parallel edge further out (the frame's outer edge against the wall).
FrameLine findFrameLine(const Preprocessed& pre, const Region& r, int side, int plane,
                        const FeatureConfig& cfg) {
  // side: 0 left, 1 right, 2 top, 3 bottom.
  FrameLine line;
  const cv::Rect& b = r.bbox;
  const bool vertical = side < 2;
  const int search =
      static_cast<int>(std::max(cfg.frame_search, 0.15 * (vertical ? b.width : b.height)));
  const int border = side == 0   ? b.x
                     : side == 1 ? b.x + b.width - 1
                     : side == 2 ? b.y
                                 : b.y + b.height - 1;
  const int out_dir = (side == 0 || side == 2) ? -1 : +1;
  // Canny only where the inner line is searched (border +-2, +-1 of coverage, margin); the
  // outer frame edge is found on the grey image below.
  const int lo = border - 4, hi = border + 4;
  const int len_lo = vertical ? b.y + b.height / 10 : b.x + b.width / 10;
  const int len_hi =
      vertical ? b.y + b.height - 1 - b.height / 10 : b.x + b.width - 1 - b.width / 10;
  const cv::Mat& img = pre.plane(plane);
  const int extent = vertical ? img.cols : img.rows;
  if (len_hi <= len_lo) return line;
  const int lo_c = std::max(1, lo), hi_c = std::min(extent - 2, hi);
  if (hi_c <= lo_c) return line;
  const cv::Rect roi = vertical ? cv::Rect(lo_c - 1, len_lo, hi_c - lo_c + 3, len_hi - len_lo + 1)
                                : cv::Rect(len_lo, lo_c - 1, len_hi - len_lo + 1, hi_c - lo_c + 3);
  const cv::Mat edges = cannyScratch(img, roi, cfg.canny_low, cfg.canny_high);
  const int n = len_hi - len_lo + 1;
  // Inner line: best coverage within +-2 px of the border, ties to the nearest.
  int best = -1, best_count = 0;
  if (cfg.frame_lines == FrameLines::kHough) {
    // Hough variant (7.2 comparison; Rous et al. start from a Hough transform): the
    // straightest line of the strip's edge image, its votes as the coverage.
    houghBorder(edges, vertical, lo_c - 1, border, &best, &best_count);
  } else {
    for (int c = std::max(lo_c, border - 2); c <= std::min(hi_c, border + 2); ++c) {
      const int count = edgeCount(edges, vertical, c - (lo_c - 1));
      if (count > best_count ||
          (count == best_count && best >= 0 && std::abs(c - border) < std::abs(best - border))) {
        best_count = count;
        best = c;
      }
    }
  }
  line.coverage = std::min(1.0, static_cast<double>(best_count) / n);
  if (best < 0 || line.coverage < cfg.frame_min_coverage) return line;
  // Subpixel position of the region border: median over the line.
  std::vector<double> pos;
  for (int t = len_lo; t <= len_hi; ++t) {
    const double e = subpixelEdge(img, t, best, -out_dir, !vertical);
    if (std::isfinite(e) && std::fabs(e - best) < 2.5) pos.push_back(e);
  }
  line.position = pos.size() < static_cast<size_t>(n) / 3 + 1 ? best + 0.5 * out_dir : median(pos);
  line.found = true;
  // Outer line: the frame's outer edge, a parallel step further out (on the grey image).
  const double p0 = line.position;
  const double k = outerEdge(
      pre, vertical, [p0](int) { return p0; }, len_lo, len_hi, out_dir, search,
      cfg.frame_outer_min_step, cfg.frame_min_coverage);
  if (k > 0) {
    line.outer = true;
    line.outer_position = p0 + out_dir * k;
  }
  return line;
}

/// Top (side 2) or bottom (side 3) frame line: fitted to the region's first/last pixel of
/// every column (it may be slanted), placed to subpixel precision, supported by the Canny
/// edges along it; the outer line is a parallel edge further out.
FrameLine findHorizontalLine(const Preprocessed& pre, const Region& r, const cv::Mat& mask,
                             int side, int plane, const FeatureConfig& cfg) {
  FrameLine line;
  const cv::Rect& b = r.bbox;
  const bool top = side == 2;
  const int out_dir = top ? -1 : +1;
  const cv::Mat& img = pre.plane(plane);
  const int x_lo = b.x + b.width / 10, x_hi = b.x + b.width - 1 - b.width / 10;
  if (x_hi - x_lo < 1) return line;
  // Border pixel of every column (the region's outermost pixel on that side).
  std::vector<cv::Point2d> pts;
  for (int x = x_lo; x <= x_hi; ++x) {
    int yb = -1;
    for (int k = 0; k < b.height; ++k) {
      const int y = top ? k : b.height - 1 - k;
      if (mask.at<uint8_t>(y, x - b.x)) {
        yb = y + b.y;
        break;
      }
    }
    if (yb >= 0) pts.emplace_back(x, yb + 0.5 * out_dir);
  }
  if (pts.size() < 3) return line;
  auto fit = [](const std::vector<cv::Point2d>& p, double* a, double* s) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& q : p) {
      sx += q.x;
      sy += q.y;
      sxx += q.x * q.x;
      sxy += q.x * q.y;
    }
    const double n = static_cast<double>(p.size()), den = n * sxx - sx * sx;
    *s = std::fabs(den) < 1e-9 ? 0 : (n * sxy - sx * sy) / den;
    *a = (sy - *s * sx) / n;
  };
  double a, sl;
  fit(pts, &a, &sl);
  std::vector<cv::Point2d> in;
  for (const auto& q : pts)
    if (std::fabs(q.y - (a + sl * q.x)) <= 1.5) in.push_back(q);
  if (in.size() < 3) return line;
  fit(in, &a, &sl);
  // Canny support along the line and along parallel lines further out.
  const int search = static_cast<int>(std::max(cfg.frame_search, 0.15 * b.height));
  const double y_at_lo = a + sl * x_lo, y_at_hi = a + sl * x_hi;
  const int y_min = static_cast<int>(std::floor(std::min(y_at_lo, y_at_hi))) - 5;
  const int y_max = static_cast<int>(std::ceil(std::max(y_at_lo, y_at_hi))) + 5;
  const cv::Rect roi = cv::Rect(x_lo, y_min, x_hi - x_lo + 1, y_max - y_min + 1) &
                       cv::Rect(0, 0, img.cols, img.rows);
  if (roi.area() == 0) return line;
  const cv::Mat edges = cannyScratch(img, roi, cfg.canny_low, cfg.canny_high);
  auto coverage = [&](double offset) {
    int count = 0;
    for (int x = x_lo; x <= x_hi; ++x) {
      const int yc = static_cast<int>(std::lround(a + sl * x + offset));
      bool e = false;
      for (int k = -1; k <= 1 && !e; ++k) {
        const cv::Point q(x - roi.x, yc + k - roi.y);
        if (q.x >= 0 && q.y >= 0 && q.x < edges.cols && q.y < edges.rows)
          e = edges.at<uint8_t>(q) != 0;
      }
      count += e;
    }
    return static_cast<double>(count) / (x_hi - x_lo + 1);
  };
  if (cfg.frame_lines == FrameLines::kHough) {
    // Hough variant: the line of the strip's edge image nearest to the mask border fit
    // (slanted up to ~35 deg), its votes as the coverage.
    double ha = a, hs = sl;
    line.coverage = houghHorizontal(edges, roi, a, sl, x_lo, x_hi, &ha, &hs);
    if (line.coverage >= cfg.frame_min_coverage) {
      a = ha;
      sl = hs;
    }
  } else {
    line.coverage = coverage(0);
  }
  if (line.coverage < cfg.frame_min_coverage) return line;
  // Subpixel: the area method on every column, then the line refitted.
  double fa, fb;
  if (fitBorderLine(img, false, a, sl, -out_dir, x_lo, x_hi, &fa, &fb) &&
      std::fabs(fa + fb * 0.5 * (x_lo + x_hi) - (a + sl * 0.5 * (x_lo + x_hi))) < 1.5) {
    a = fa;
    sl = fb;
  }
  line.found = true;
  line.ref = 0;
  line.position = a;
  line.slope = sl;
  const double k = outerEdge(
      pre, false, [a, sl](int x) { return a + sl * x; }, x_lo, x_hi, out_dir, search,
      cfg.frame_outer_min_step, cfg.frame_min_coverage);
  if (k > 0) {
    line.outer = true;
    line.outer_position = a + out_dir * k;
  }
  return line;
}

/// Plane (B, G, R or grey) with the largest contrast between the region and a ring around it.
int bestPlane(const Preprocessed& pre, const Region& r) {
  const cv::Rect img(0, 0, pre.gray.cols, pre.gray.rows);
  const cv::Rect ring =
      cv::Rect(r.bbox.x - 3, r.bbox.y - 3, r.bbox.width + 6, r.bbox.height + 6) & img;
  double in[4] = {0, 0, 0, 0}, out[4] = {0, 0, 0, 0};
  int nin = 0, nout = 0;
  const size_t step = std::max<size_t>(1, r.points.size() / 400);
  for (size_t i = 0; i < r.points.size(); i += step) {
    const cv::Point& p = r.points[i];
    for (int k = 0; k < 4; ++k) in[k] += pre.plane(k).at<uint8_t>(p.y, p.x);
    ++nin;
  }
  auto sample = [&](int x, int y) {
    if (!img.contains(cv::Point(x, y)) || r.bbox.contains(cv::Point(x, y))) return;
    for (int k = 0; k < 4; ++k) out[k] += pre.plane(k).at<uint8_t>(y, x);
    ++nout;
  };
  for (int x = ring.x; x < ring.x + ring.width; ++x) {
    sample(x, ring.y);
    sample(x, ring.y + ring.height - 1);
  }
  for (int y = ring.y; y < ring.y + ring.height; ++y) {
    sample(ring.x, y);
    sample(ring.x + ring.width - 1, y);
  }
  if (nin == 0 || nout == 0) return 3;
  int best = 3;
  double best_c = -1;
  for (int k = 0; k < 4; ++k) {
    const double c = std::fabs(in[k] / nin - out[k] / nout);
    if (c > best_c) {
      best_c = c;
      best = k;
    }
  }
  return best;
}

}  // namespace

double subpixelEdge(const cv::Mat& gray, int line, double coarse, int inside_dir,
                    bool horizontal_edge) {
  const int c0 = static_cast<int>(std::lround(coarse));
  const int extent = horizontal_edge ? gray.rows : gray.cols;
  const int lines = horizontal_edge ? gray.cols : gray.rows;
  if (line < 0 || line >= lines || c0 - 3 < 0 || c0 + 3 >= extent)
    return std::numeric_limits<double>::quiet_NaN();
  const double out = pixelAt(gray, line, c0 - 3 * inside_dir, horizontal_edge);
  const double in = pixelAt(gray, line, c0 + 3 * inside_dir, horizontal_edge);
  if (std::fabs(in - out) < 15) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (int t = c0 - 2; t <= c0 + 2; ++t) {
    const double cov = (pixelAt(gray, line, t, horizontal_edge) - out) / (in - out);
    sum += std::min(1.0, std::max(0.0, cov));
  }
  // Window [c0-2, c0+2]: the inside covers `sum` pixels of it, from the inside end.
  return inside_dir > 0 ? (c0 + 2) + 0.5 - sum : (c0 - 2) - 0.5 + sum;
}

bool fitBorderLine(const cv::Mat& gray, bool vertical, double coarse_a, double coarse_b,
                   int inside_dir, int from, int to, double* a, double* b) {
  std::vector<cv::Point2d> pts;  // (t along the border, position)
  for (int t = std::min(from, to); t <= std::max(from, to); ++t) {
    const double coarse = coarse_a + coarse_b * t;
    const double e = subpixelEdge(gray, t, coarse, inside_dir, !vertical);
    if (std::isfinite(e) && std::fabs(e - coarse) < 3.0) pts.emplace_back(t, e);
  }
  auto fit = [&](const std::vector<cv::Point2d>& p, double* fa, double* fb) {
    double st = 0, se = 0, stt = 0, ste = 0;
    for (const auto& q : p) {
      st += q.x;
      se += q.y;
      stt += q.x * q.x;
      ste += q.x * q.y;
    }
    const double n = static_cast<double>(p.size());
    const double den = n * stt - st * st;
    if (std::fabs(den) < 1e-9) {
      *fb = 0;
      *fa = se / n;
    } else {
      *fb = (n * ste - st * se) / den;
      *fa = (se - *fb * st) / n;
    }
  };
  if (pts.size() < 3) return false;
  fit(pts, a, b);
  // One robust pass: drop points more than 0.5 px off the line.
  std::vector<cv::Point2d> in;
  for (const auto& q : pts)
    if (std::fabs(q.y - (*a + *b * q.x)) < 0.5) in.push_back(q);
  if (in.size() >= 3 && in.size() < pts.size()) fit(in, a, b);
  return true;
}

std::vector<Hypothesis> detectFeatures(const Preprocessed& pre, const std::vector<Region>& regions,
                                       const FeatureConfig& cfg) {
  std::vector<Hypothesis> out;
  out.reserve(regions.size());
  const int W = pre.gray.cols, H = pre.gray.rows;
  for (const Region& r : regions) {
    Hypothesis h;
    // The hypothesis keeps the region's statistics, not its pixel list (stages 3-4 need the
    // pixels only here; copying 10^5 points per door and image cost more than stage 3).
    h.region.class_index = r.class_index;
    h.region.bbox = r.bbox;
    h.region.pixels = r.pixels;
    h.region.reflection_pixels = r.reflection_pixels;
    h.region.centroid = r.centroid;
    const cv::Rect& b = r.bbox;
    h.clipped_left = b.x <= 1;
    h.clipped_top = b.y <= 1;
    h.clipped_right = b.x + b.width >= W - 1;
    h.clipped_bottom = b.y + b.height >= H - 1;
    const ClassPrior& prior = cfg.classes[r.class_index];
    h.edge_plane = bestPlane(pre, r);
    // Border adaptation with the edge image (6.4.2 stage 3): all four borders are placed on
    // the edge image when they are not cut by the image border; doors need left, right, top.
    if (!h.clipped_left) h.left = findFrameLine(pre, r, 0, h.edge_plane, cfg);
    if (!h.clipped_right) h.right = findFrameLine(pre, r, 1, h.edge_plane, cfg);
    const cv::Mat mask = regionMask(r);
    {
      // Fill ratio (stage 3) with enclosed holes filled: sensor noise punches pinholes into
      // the colour segmentation, the knob a small hole; neither makes the surface less
      // rectangular.
      // One 4-connected labelling of the holes; a component is enclosed when its box
      // does not reach the border of the region's box (from the statistics: no second pass
      // over the labels).
      const cv::Mat holes = holesOf(mask);
      cv::Mat lab = detail::scratch(detail::kHoleLabels, mask.rows, mask.cols, CV_32S);
      thread_local cv::Mat stats, cents;
      const int n = cv::connectedComponentsWithStats(holes, lab, stats, cents, 4, CV_32S);
      int enclosed = 0;
      for (int k = 1; k < n; ++k) {
        const int* st = stats.ptr<int>(k);
        if (st[cv::CC_STAT_LEFT] == 0 || st[cv::CC_STAT_TOP] == 0 ||
            st[cv::CC_STAT_LEFT] + st[cv::CC_STAT_WIDTH] >= b.width ||
            st[cv::CC_STAT_TOP] + st[cv::CC_STAT_HEIGHT] >= b.height)
          continue;
        enclosed += st[cv::CC_STAT_AREA];
      }
      h.fill = b.area() > 0 ? (static_cast<double>(r.points.size()) + enclosed) / b.area() : 0;
    }
    if (!h.clipped_top) h.top = findHorizontalLine(pre, r, mask, 2, h.edge_plane, cfg);
    if (!h.clipped_bottom) h.bottom = findHorizontalLine(pre, r, mask, 3, h.edge_plane, cfg);
    if (prior.needs_knob) {
      // Knob: a hole of the region that does not touch its box, small, on the side at
      // about mid height (Fig. 6.13b texture). Only where the class asks for it (the
      // labelling costs ~0.1 ms per door and image).
      const cv::Mat holes = holesOf(mask);
      cv::Mat lab = detail::scratch(detail::kHoleLabels, mask.rows, mask.cols, CV_32S), stats,
              cents;
      const int n = cv::connectedComponentsWithStats(holes, lab, stats, cents, 8, CV_32S);
      for (int k = 1; k < n; ++k) {
        const int x = stats.at<int>(k, cv::CC_STAT_LEFT), y = stats.at<int>(k, cv::CC_STAT_TOP);
        const int w = stats.at<int>(k, cv::CC_STAT_WIDTH),
                  hh = stats.at<int>(k, cv::CC_STAT_HEIGHT);
        const int area = stats.at<int>(k, cv::CC_STAT_AREA);
        if (x == 0 || y == 0 || x + w >= b.width || y + hh >= b.height) continue;
        if (area < 2 || area > 0.02 * b.area()) continue;
        const double cx = cents.at<double>(k, 0) / b.width, cy = cents.at<double>(k, 1) / b.height;
        if ((cx < 0.35 || cx > 0.65) && cy > 0.3 && cy < 0.75) h.has_knob = true;
      }
    }
    if (prior.needs_cylinder) {
      // Upright cylinder: the silhouette width is the same on every row between the
      // elliptic caps (ellipse/line approximation of 6.4.2).
      std::vector<double> widths;
      const int skip = std::max(1, b.height / 12);
      for (int y = skip; y < b.height - skip; ++y) {
        const uint8_t* row = mask.ptr<uint8_t>(y);
        int x0 = -1, x1 = -1;
        for (int x = 0; x < b.width; ++x)
          if (row[x]) {
            if (x0 < 0) x0 = x;
            x1 = x;
          }
        if (x0 >= 0) widths.push_back(x1 - x0 + 1);
      }
      if (!widths.empty()) {
        const double m = median(widths);
        int good = 0;
        for (double w : widths) good += std::fabs(w - m) <= std::max(1.0, 0.2 * m);
        h.cylinder_score = static_cast<double>(good) / (b.height - 2 * skip);
      }
    }
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace features
}  // namespace coop_mapping
