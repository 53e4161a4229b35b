#include "coop_mapping/features/segmentation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

namespace coop_mapping {
namespace features {

Preprocessed preprocess(const cv::Mat& bgr) {
  Preprocessed p;
  p.bgr = bgr;
  // The HSV image of a lightly smoothed copy: sensor noise (night: sigma ~6 grey levels on a
  // dim surface) would otherwise scatter hue and saturation; edges use the sharp planes.
  cv::Mat smooth;
  cv::GaussianBlur(bgr, smooth, cv::Size(3, 3), 0.8);
  cv::cvtColor(smooth, p.hsv, cv::COLOR_BGR2HSV);
  cv::cvtColor(bgr, p.gray, cv::COLOR_BGR2GRAY);
  cv::split(bgr, p.channel);
  return p;
}

cv::Mat cannyEdges(const cv::Mat& gray, const cv::Rect& roi, double low, double high) {
  const cv::Rect r = roi & cv::Rect(0, 0, gray.cols, gray.rows);
  cv::Mat edges;
  if (r.area() == 0) return cv::Mat::zeros(roi.size(), CV_8U);
  cv::Canny(gray(r), edges, low, high, 3, true);
  return edges;
}

cv::Mat gradientMagnitude(const cv::Mat& img, const cv::Rect& roi) {
  const cv::Rect r = roi & cv::Rect(0, 0, img.cols, img.rows);
  if (r.area() == 0) return cv::Mat::zeros(roi.size(), CV_32F);
  // Sobel on the ROI with a one-pixel border taken from the image when it exists; scaled by
  // 1/8 to grey levels per pixel; for colour images the largest magnitude of the planes.
  const cv::Rect big = cv::Rect(r.x - 1, r.y - 1, r.width + 2, r.height + 2) &
                       cv::Rect(0, 0, img.cols, img.rows);
  cv::Mat gx, gy, mag;
  cv::Sobel(img(big), gx, CV_32F, 1, 0, 3, 0.125);
  cv::Sobel(img(big), gy, CV_32F, 0, 1, 3, 0.125);
  cv::magnitude(gx.reshape(1), gy.reshape(1), mag);
  if (img.channels() > 1) {
    mag = mag.reshape(img.channels());
    std::vector<cv::Mat> planes;
    cv::split(mag, planes);
    cv::Mat m = planes[0];
    for (size_t k = 1; k < planes.size(); ++k) m = cv::max(m, planes[k]);
    mag = m;
  }
  return mag(cv::Rect(r.x - big.x, r.y - big.y, r.width, r.height)).clone();
}

double hueDistance(double h1, double h2) {
  double d = std::fabs(h1 - h2);
  return std::min(d, 180.0 - d);
}

bool matchesColour(const cv::Vec3b& hsv, const HsvReference& ref) {
  return hueDistance(hsv[0], ref.h) <= ref.tol_h && std::fabs(hsv[1] - ref.s) <= ref.tol_s &&
         std::fabs(hsv[2] - ref.v) <= ref.tol_v;
}

cv::Mat colourSegmentation(const cv::Mat& hsv, const std::vector<ClassPrior>& classes) {
  // O1(x, y) of 6.4.2 with tolerances: one cv::inRange per class (two when the hue
  // interval wraps around 0/180); the first matching class wins.
  cv::Mat o1 = cv::Mat::zeros(hsv.size(), CV_8U);
  cv::Mat mask, mask2;
  for (size_t k = 0; k < classes.size(); ++k) {
    const HsvReference& c = classes[k].colour;
    const double s_lo = std::max(0.0, c.s - c.tol_s), s_hi = std::min(255.0, c.s + c.tol_s);
    const double v_lo = std::max(0.0, c.v - c.tol_v), v_hi = std::min(255.0, c.v + c.tol_v);
    const double h_lo = c.h - c.tol_h, h_hi = c.h + c.tol_h;
    auto range = [&](double lo, double hi, cv::Mat* out) {
      cv::inRange(hsv, cv::Scalar(std::ceil(lo), s_lo, v_lo), cv::Scalar(std::floor(hi), s_hi, v_hi),
                  *out);
    };
    if (h_lo >= 0 && h_hi < 180) {
      range(h_lo, h_hi, &mask);
    } else if (h_lo < 0) {
      range(0, h_hi, &mask);
      range(180 + h_lo, 179, &mask2);
      mask |= mask2;
    } else {
      range(h_lo, 179, &mask);
      range(0, h_hi - 180, &mask2);
      mask |= mask2;
    }
    // First match wins: only pixels still unlabelled.
    cv::Mat free = (o1 == 0);
    mask &= free;
    o1.setTo(static_cast<int>(k + 1), mask);
  }
  return o1;
}

void updateRegionStats(Region* r) {
  if (r->points.empty()) {
    r->bbox = cv::Rect();
    r->pixels = 0;
    r->centroid = cv::Point2d();
    return;
  }
  int x0 = r->points[0].x, x1 = x0, y0 = r->points[0].y, y1 = y0;
  double sx = 0, sy = 0;
  for (const cv::Point& p : r->points) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
    sx += p.x;
    sy += p.y;
  }
  r->bbox = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  r->pixels = static_cast<int>(r->points.size()) - r->reflection_pixels;
  r->centroid = cv::Point2d(sx / r->points.size(), sy / r->points.size());
}

namespace {

/// HSV distance used by the growing criterion of Alg. 6.1 (hue in degrees, i.e. x2).
inline double hsvDistance(const cv::Vec3b& a, const cv::Vec3b& b) {
  return 2.0 * hueDistance(a[0], b[0]) + 0.5 * std::abs(int(a[1]) - int(b[1])) +
         0.25 * std::abs(int(a[2]) - int(b[2]));
}

const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

/// Union-find over region indices.
struct DisjointSet {
  std::vector<int> parent;
  explicit DisjointSet(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

std::vector<Region> growRegions(const cv::Mat& o1, const cv::Mat& hsv, double epsilon,
                                cv::Mat* labels_out) {
  CV_Assert(o1.type() == CV_8U && hsv.type() == CV_8UC3 && o1.size() == hsv.size());
  cv::Mat labels(o1.size(), CV_32S, cv::Scalar(-1));
  std::vector<Region> regions;
  std::vector<cv::Point> stack;
  const int W = o1.cols, H = o1.rows;
  // Alg. 6.1, line 1: while an unclassified seed pixel exists (raster order, 6.4.2 step 1).
  for (int y = 0; y < H; ++y) {
    const uint8_t* orow = o1.ptr<uint8_t>(y);
    int* lrow = labels.ptr<int>(y);
    for (int x = 0; x < W; ++x) {
      if (orow[x] == 0 || lrow[x] >= 0) continue;
      const int cls = orow[x];
      const int id = static_cast<int>(regions.size());
      Region r;
      r.class_index = cls - 1;
      // Lines 2-5: the seed initiates the region model.
      lrow[x] = id;
      stack.assign(1, cv::Point(x, y));
      r.points.push_back(cv::Point(x, y));
      // "RecursiveGrowing" of Alg. 6.1 with an explicit stack: the current pixel c is
      // popped, every unclassified neighbour q with ||c - q|| <= 1 (8-neighbourhood) and
      // |img(q) - img(c)| < epsilon joins R and becomes a current pixel in turn. The text
      // of 6.2.2 compares with the seed, the pseudo code with the current pixel; we follow
      // the pseudo code (it tolerates the smooth shading of a cylinder).
      while (!stack.empty()) {
        const cv::Point c = stack.back();
        stack.pop_back();
        const cv::Vec3b& hc = hsv.at<cv::Vec3b>(c.y, c.x);
        for (int k = 0; k < 8; ++k) {
          const int qx = c.x + kDx[k], qy = c.y + kDy[k];
          if (qx < 0 || qy < 0 || qx >= W || qy >= H) continue;
          if (o1.at<uint8_t>(qy, qx) != cls) continue;
          int& lq = labels.at<int>(qy, qx);
          if (lq >= 0) continue;
          if (hsvDistance(hsv.at<cv::Vec3b>(qy, qx), hc) >= epsilon) continue;
          lq = id;
          r.points.push_back(cv::Point(qx, qy));
          stack.push_back(cv::Point(qx, qy));
        }
      }
      updateRegionStats(&r);
      regions.push_back(std::move(r));
    }
  }
  if (labels_out) *labels_out = labels;
  return regions;
}

std::vector<Region> eliminateReflections(const std::vector<Region>& regions,
                                         const Preprocessed& pre,
                                         const std::vector<ClassPrior>& classes,
                                         const FeatureConfig& cfg, cv::Mat* labels) {
  if (regions.empty()) return regions;
  const int W = pre.hsv.cols, H = pre.hsv.rows;
  const cv::Rect image(0, 0, W, H);
  DisjointSet sets(regions.size());
  std::vector<std::vector<cv::Point>> added(regions.size());
  // Pixels taken by the reflection pass carry the (pre-merge) region id in `labels`.
  std::vector<cv::Point> stack;
  for (size_t i = 0; i < regions.size(); ++i) {
    const Region& r = regions[i];
    if (r.pixels < cfg.min_region_pixels / 4 + 1) continue;  // specks: post-processing
    const ClassPrior& prior = classes[r.class_index];
    const int mx = static_cast<int>(std::ceil(cfg.reflection_margin * r.bbox.width)) + 2;
    const int my = static_cast<int>(std::ceil(cfg.reflection_margin * r.bbox.height)) + 2;
    const cv::Rect box = cv::Rect(r.bbox.x - mx, r.bbox.y - my, r.bbox.width + 2 * mx,
                                  r.bbox.height + 2 * my) & image;
    // The gradient image of stage 1, computed where it is needed.
    const cv::Mat grad = gradientMagnitude(pre.bgr, box);
    // Mean value V of the region: a highlight is brighter than the surface it lies on.
    double mean_v = 0;
    const size_t step = std::max<size_t>(1, r.points.size() / 256);
    size_t nv = 0;
    for (size_t k = 0; k < r.points.size(); k += step, ++nv)
      mean_v += pre.hsv.at<cv::Vec3b>(r.points[k].y, r.points[k].x)[2];
    mean_v /= std::max<size_t>(1, nv);
    auto reflectionLike = [&](int x, int y) {
      const cv::Vec3b& p = pre.hsv.at<cv::Vec3b>(y, x);
      if (grad.at<float>(y - box.y, x - box.x) >= cfg.reflection_gradient) return false;
      // A highlight blends the surface colour with white: the hue stays, saturation drops,
      // value rises; its core is near white.
      const bool same_hue = p[1] >= 40 && p[2] >= mean_v + 10 &&
                            hueDistance(p[0], prior.colour.h) <= 1.5 * prior.colour.tol_h;
      const bool white_core = p[1] < 40 && p[2] > std::max(200.0, mean_v + 40);
      return same_hue || white_core;
    };
    stack.clear();
    for (const cv::Point& p : r.points) stack.push_back(p);
    while (!stack.empty()) {
      const cv::Point c = stack.back();
      stack.pop_back();
      for (int k = 0; k < 4; ++k) {
        const int qx = c.x + kDx[k], qy = c.y + kDy[k];
        if (!box.contains(cv::Point(qx, qy))) continue;
        int& lq = labels->at<int>(qy, qx);
        if (lq == static_cast<int>(i)) continue;
        if (lq >= 0) {
          // Another region: merge when it has the same class (the reflection split it).
          if (regions[lq].class_index == r.class_index) sets.join(static_cast<int>(i), lq);
          continue;
        }
        if (!reflectionLike(qx, qy)) continue;
        lq = static_cast<int>(i);
        added[i].push_back(cv::Point(qx, qy));
        stack.push_back(cv::Point(qx, qy));
      }
    }
  }
  // A reflection pass must not swallow most of a region's box: a flood that filled more
  // than the region itself was a leak into a bright wall, not a highlight. Undo it.
  for (size_t i = 0; i < regions.size(); ++i) {
    if (added[i].size() > regions[i].points.size()) {
      for (const cv::Point& p : added[i]) labels->at<int>(p.y, p.x) = -1;
      added[i].clear();
    }
  }
  std::vector<int> new_index(regions.size(), -1);
  std::vector<Region> out;
  for (size_t i = 0; i < regions.size(); ++i) {
    const int root = sets.find(static_cast<int>(i));
    if (new_index[root] < 0) {
      new_index[root] = static_cast<int>(out.size());
      Region m;
      m.class_index = regions[root].class_index;
      out.push_back(m);
    }
    Region& m = out[new_index[root]];
    m.points.insert(m.points.end(), regions[i].points.begin(), regions[i].points.end());
    m.points.insert(m.points.end(), added[i].begin(), added[i].end());
    m.reflection_pixels += regions[i].reflection_pixels + static_cast<int>(added[i].size());
  }
  for (size_t i = 0; i < regions.size(); ++i) {
    const int id = new_index[sets.find(static_cast<int>(i))];
    for (const cv::Point& p : regions[i].points) labels->at<int>(p.y, p.x) = id;
    for (const cv::Point& p : added[i]) labels->at<int>(p.y, p.x) = id;
  }
  for (Region& m : out) updateRegionStats(&m);
  return out;
}

std::vector<Region> postProcessRegions(const std::vector<Region>& regions,
                                       const FeatureConfig& cfg) {
  std::vector<int> big, small;
  for (size_t i = 0; i < regions.size(); ++i)
    (regions[i].pixels >= cfg.min_region_pixels ? big : small).push_back(static_cast<int>(i));
  std::vector<Region> out;
  out.reserve(big.size());
  for (int i : big) out.push_back(regions[i]);
  for (int s : small) {
    const Region& r = regions[s];
    // Merge into the nearest same-class big region within merge_gap of its box.
    int best = -1;
    double best_d = 1e9;
    for (size_t j = 0; j < out.size(); ++j) {
      if (out[j].class_index != r.class_index) continue;
      const cv::Rect& a = out[j].bbox;
      const cv::Rect& b = r.bbox;
      const int dx = std::max({0, a.x - (b.x + b.width - 1), b.x - (a.x + a.width - 1)}) ;
      const int dy = std::max({0, a.y - (b.y + b.height - 1), b.y - (a.y + a.height - 1)});
      const double d = std::max(dx, dy);
      if (d <= cfg.merge_gap + 1 && d < best_d) {
        best_d = d;
        best = static_cast<int>(j);
      }
    }
    if (best < 0) continue;  // rejected: no significant region to merge into
    Region& m = out[best];
    m.points.insert(m.points.end(), r.points.begin(), r.points.end());
    m.reflection_pixels += r.reflection_pixels;
    updateRegionStats(&m);
  }
  return out;
}

std::vector<Region> segmentRegions(const Preprocessed& pre, const FeatureConfig& cfg) {
  const cv::Mat o1 = colourSegmentation(pre.hsv, cfg.classes);
  cv::Mat labels;
  std::vector<Region> regions = growRegions(o1, pre.hsv, cfg.grow_epsilon, &labels);
  regions = eliminateReflections(regions, pre, cfg.classes, cfg, &labels);
  return postProcessRegions(regions, cfg);
}

}  // namespace features
}  // namespace coop_mapping
