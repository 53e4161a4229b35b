#include "coop_mapping/features/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "scratch.h"

namespace coop_mapping {
namespace features {

namespace {

/// 3x3 Gaussian (sigma 0.8: weights 58, 140, 58 / 256 per axis) of rectangle r of a BGR
/// image into dst (r.size()), in exact integer arithmetic, so any rectangle gives the same
/// pixels as the whole image (OpenCV's GaussianBlur rounds differently for a ROI than for
/// the whole image). The image border is reflected (BORDER_REFLECT_101).
void smooth3x3(const cv::Mat& src, const cv::Rect& r, cv::Mat& dst) {
  const int W = src.cols, H = src.rows;
  auto refl = [](int i, int n) {
    return i < 0 ? std::min(1, n - 1) : (i >= n ? std::max(0, n - 2) : i);
  };
  thread_local std::vector<uint16_t> col;
  const int n = 3 * (r.width + 2);
  col.resize(n);
  const int xl = refl(r.x - 1, W), xr = refl(r.x + r.width, W);
  for (int y = r.y; y < r.y + r.height; ++y) {
    const uint8_t* a = src.ptr<uint8_t>(refl(y - 1, H));
    const uint8_t* b = src.ptr<uint8_t>(y);
    const uint8_t* c = src.ptr<uint8_t>(refl(y + 1, H));
    // Vertical pass over columns r.x - 1 .. r.x + width (reflected at the image border).
    uint16_t* t = col.data();
    for (int ch = 0; ch < 3; ++ch) {
      t[ch] =
          static_cast<uint16_t>(58 * a[3 * xl + ch] + 140 * b[3 * xl + ch] + 58 * c[3 * xl + ch]);
      t[n - 3 + ch] =
          static_cast<uint16_t>(58 * a[3 * xr + ch] + 140 * b[3 * xr + ch] + 58 * c[3 * xr + ch]);
    }
    const int o = 3 * r.x, m = 3 * r.width;
    for (int i = 0; i < m; ++i)
      t[3 + i] = static_cast<uint16_t>(58 * a[o + i] + 140 * b[o + i] + 58 * c[o + i]);
    uint8_t* d = dst.ptr<uint8_t>(y - r.y);
    for (int i = 0; i < m; ++i)
      d[i] = static_cast<uint8_t>((58u * t[i] + 140u * t[i + 3] + 58u * t[i + 6] + 32768u) >> 16);
  }
}

}  // namespace

Preprocessed preprocess(const cv::Mat& bgr) {
  Preprocessed p;
  preprocess(bgr, &p);
  p.smooth.release();
  return p;
}

void preprocess(const cv::Mat& bgr, Preprocessed* p) {
  p->bgr = bgr;
  p->o1.release();
  p->sparse_tiles.clear();
  // The HSV image of a lightly smoothed copy: sensor noise (night: sigma ~6 grey levels on a
  // dim surface) would otherwise scatter hue and saturation; edges use the sharp planes.
  // Every output goes into the existing buffers (cv::Mat::create is a no-op for the size).
  p->smooth.create(bgr.size(), CV_8UC3);
  smooth3x3(bgr, cv::Rect(0, 0, bgr.cols, bgr.rows), p->smooth);
  cv::cvtColor(p->smooth, p->hsv, cv::COLOR_BGR2HSV);
  cv::cvtColor(bgr, p->gray, cv::COLOR_BGR2GRAY);
  cv::split(bgr, p->channel);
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
  const cv::Rect big =
      cv::Rect(r.x - 1, r.y - 1, r.width + 2, r.height + 2) & cv::Rect(0, 0, img.cols, img.rows);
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
  cv::Mat o1;
  colourSegmentation(hsv, classes, &o1);
  return o1;
}

namespace {

/// Per-class bit tables of O1 (6.4.2): bit k of th[h] & ts[s] & tv[v] is set when (h, s, v)
/// matches classes[k] with its tolerances widened by (wh, ws, wv).
struct O1Tables {
  uint32_t th[256] = {0}, ts[256] = {0}, tv[256] = {0};
  O1Tables(const std::vector<ClassPrior>& classes, double wh, double ws, double wv) {
    CV_Assert(classes.size() <= 32);
    for (size_t k = 0; k < classes.size(); ++k) {
      const HsvReference& c = classes[k].colour;
      const uint32_t bit = 1u << k;
      for (int x = 0; x < 256; ++x) {
        if (x < 180 && hueDistance(x, c.h) <= c.tol_h + wh) th[x] |= bit;
        if (std::fabs(x - c.s) <= c.tol_s + ws) ts[x] |= bit;
        if (std::fabs(x - c.v) <= c.tol_v + wv) tv[x] |= bit;
      }
    }
  }
  /// O1 of `hsv` into `o1` (same size): the class of the lowest set bit (first match wins).
  void apply(const cv::Mat& hsv, cv::Mat& o1) const {
    for (int y = 0; y < hsv.rows; ++y) {
      const uint8_t* p = hsv.ptr<uint8_t>(y);
      uint8_t* o = o1.ptr<uint8_t>(y);
      for (int x = 0; x < hsv.cols; ++x, p += 3) {
        const uint32_t m = th[p[0]] & ts[p[1]] & tv[p[2]];
        o[x] = m ? static_cast<uint8_t>(__builtin_ctz(m) + 1) : 0;
      }
    }
  }
};

}  // namespace

void colourSegmentation(const cv::Mat& hsv, const std::vector<ClassPrior>& classes, cv::Mat* o1) {
  CV_Assert(hsv.type() == CV_8UC3 && classes.size() <= 32);
  // O1(x, y) of 6.4.2 with tolerances (matchesColour): the three conditions are separable,
  // so per class one bit in a hue, a saturation and a value table; a pixel's class is the
  // lowest set bit of the AND of its three entries (first match wins). One pass, no masks.
  const O1Tables t(classes, 0, 0, 0);
  o1->create(hsv.size(), CV_8U);
  t.apply(hsv, *o1);
}

void preprocessSparse(const cv::Mat& bgr, const std::vector<ClassPrior>& classes, Preprocessed* p) {
  CV_Assert(bgr.type() == CV_8UC3);
  p->bgr = bgr;
  cv::cvtColor(bgr, p->gray, cv::COLOR_BGR2GRAY);
  cv::split(bgr, p->channel);
  const int W = bgr.cols, H = bgr.rows;
  constexpr int kTile = 16, kStepX = 2, kStepY = 4;  // a door at a grazing angle is narrow
  const int tw = (W + kTile - 1) / kTile, th = (H + kTile - 1) / kTile;
  const size_t n_tiles = static_cast<size_t>(tw) * th;
  const uint8_t* hsv_data = p->hsv.data;
  const uint8_t* o1_data = p->o1.data;
  p->smooth.create(H, W, CV_8UC3);
  p->hsv.create(H, W, CV_8UC3);
  p->o1.create(H, W, CV_8U);
  // hsv and o1 are 0 outside the candidate tiles. Clearing both whole images costs ~0.1 ms
  // per image: when the buffers are the ones of the previous frame, only the tiles that
  // frame wrote and this one does not are cleared (below).
  const bool known = p->sparse_tiles.size() == n_tiles && p->sparse_size == bgr.size() &&
                     p->hsv.data == hsv_data && p->o1.data == o1_data;
  if (!known) {
    p->hsv.setTo(cv::Scalar::all(0));
    p->o1.setTo(cv::Scalar(0));
    p->sparse_tiles.assign(n_tiles, 0);
    p->sparse_size = bgr.size();
  }
  // Candidate tiles: a 2 x 4 sampling of the raw (unsmoothed, so noisier) image tested with
  // widened tolerances; a hit marks its tile and the 8 around it.
  thread_local std::vector<uint8_t> hit, cand;
  hit.assign(n_tiles, 0);
  cand.assign(n_tiles, 0);
  const O1Tables wide(classes, 8, 40, 40);
  for (int y = kStepY / 2; y < H; y += kStepY) {
    const uint8_t* row = bgr.ptr<uint8_t>(y);
    uint8_t* hrow = hit.data() + static_cast<size_t>(y / kTile) * tw;
    for (int x = 0; x < W; x += kStepX) {
      const int b = row[3 * x], g = row[3 * x + 1], r = row[3 * x + 2];
      const int v = std::max({b, g, r}), diff = v - std::min({b, g, r});
      const int s = v > 0 ? 255 * diff / v : 0;
      if (!(wide.ts[s] & wide.tv[v])) continue;
      int h = 0;
      if (diff > 0) {
        h = v == r   ? 60 * (g - b) / diff
            : v == g ? 120 + 60 * (b - r) / diff
                     : 240 + 60 * (r - g) / diff;
        if (h < 0) h += 360;
      }
      if (wide.th[std::min(179, h / 2)] & wide.ts[s] & wide.tv[v]) hrow[x / kTile] = 1;
    }
  }
  for (int ty = 0; ty < th; ++ty)
    for (int tx = 0; tx < tw; ++tx) {
      if (!hit[static_cast<size_t>(ty) * tw + tx]) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = ty + dy, xx = tx + dx;
          if (yy >= 0 && yy < th && xx >= 0 && xx < tw) cand[static_cast<size_t>(yy) * tw + xx] = 1;
        }
    }
  // Tiles of the previous frame that are no candidates now: back to 0.
  const cv::Rect image(0, 0, W, H);
  for (size_t i = 0; i < n_tiles; ++i) {
    if (!p->sparse_tiles[i] || cand[i]) continue;
    const cv::Rect r =
        cv::Rect(static_cast<int>(i % tw) * kTile, static_cast<int>(i / tw) * kTile, kTile, kTile) &
        image;
    p->hsv(r).setTo(cv::Scalar::all(0));
    p->o1(r).setTo(cv::Scalar(0));
  }
  p->sparse_tiles = cand;
  // Per tile row, each run of candidate tiles: 3x3 smoothing, HSV and O1 of that rectangle
  // (`smooth` serves as scratch).
  const O1Tables exact(classes, 0, 0, 0);
  for (int ty = 0; ty < th; ++ty) {
    const uint8_t* crow = cand.data() + static_cast<size_t>(ty) * tw;
    for (int tx = 0; tx < tw;) {
      if (!crow[tx]) {
        ++tx;
        continue;
      }
      int te = tx;
      while (te < tw && crow[te]) ++te;
      const cv::Rect r = cv::Rect(tx * kTile, ty * kTile, (te - tx) * kTile, kTile) & image;
      cv::Mat sm = p->smooth(r), hs = p->hsv(r), o = p->o1(r);
      smooth3x3(bgr, r, sm);
      cv::cvtColor(sm, hs, cv::COLOR_BGR2HSV);
      exact.apply(hs, o);
      tx = te;
    }
  }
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

/// HSV distance used by the growing criterion of Alg. 6.1 (hue in degrees, i.e. x2), times
/// 4 so that it is an integer: 4 * (2 dh + |ds| / 2 + |dv| / 4).
inline int hsvDistance4(const uint8_t* a, const uint8_t* b) {
  int dh = std::abs(int(a[0]) - int(b[0]));
  dh = std::min(dh, 180 - dh);
  return 8 * dh + 2 * std::abs(int(a[1]) - int(b[1])) + std::abs(int(a[2]) - int(b[2]));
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

namespace {

int findRoot(std::vector<int>& par, int i) {
  while (par[i] != i) i = par[i] = par[par[i]];
  return i;
}

// Pass 1 of growRegions(): every class pixel linked to its W, NW, N and NE neighbours that
// pass the growing criterion, with provisional labels (-1: no class) whose root is the
// smallest one; count: pixels per provisional label; span: first and last class pixel of
// every row.
void provisionalLabels(const cv::Mat& o1, const cv::Mat& hsv, double eps4, cv::Mat& labels,
                       std::vector<int>& parent, std::vector<int>& count,
                       std::vector<cv::Vec2i>& span) {
  const int W = o1.cols, H = o1.rows;
  auto link = [&](int a, int b) {  // union; the smaller label stays the root
    a = findRoot(parent, a);
    b = findRoot(parent, b);
    if (a < b)
      parent[b] = a;
    else if (b < a)
      parent[a] = b;
  };
  auto close = [eps4](const uint8_t* a, const uint8_t* b) { return hsvDistance4(a, b) < eps4; };
  for (int y = 0; y < H; ++y) {
    const uint8_t* orow = o1.ptr<uint8_t>(y);
    const uint8_t* oup = y > 0 ? o1.ptr<uint8_t>(y - 1) : nullptr;
    const uint8_t* hrow = hsv.ptr<uint8_t>(y);
    const uint8_t* hup = y > 0 ? hsv.ptr<uint8_t>(y - 1) : nullptr;
    int* lrow = labels.ptr<int>(y);
    const int* lup = y > 0 ? labels.ptr<int>(y - 1) : nullptr;
    std::fill(lrow, lrow + W, -1);
    span[y] = cv::Vec2i(W, -1);
    for (int x = 0; x < W; ++x) {
      // Most of an image is no class: skip 8 such pixels at a time.
      if ((x & 7) == 0 && x + 8 <= W) {
        uint64_t word;
        std::memcpy(&word, orow + x, 8);
        if (word == 0) {
          x += 7;
          continue;
        }
      }
      const uint8_t cls = orow[x];
      if (cls == 0) continue;
      span[y][0] = std::min(span[y][0], x);
      span[y][1] = x;
      const uint8_t* hc = hrow + 3 * x;
      int l = -1;
      auto consider = [&](int ln, const uint8_t* hn) {
        if (!close(hc, hn)) return;
        if (l < 0) {
          l = ln;
        } else if (ln != l) {
          link(l, ln);
        }
      };
      if (x > 0 && orow[x - 1] == cls) consider(lrow[x - 1], hc - 3);
      if (oup) {
        if (x > 0 && oup[x - 1] == cls) consider(lup[x - 1], hup + 3 * (x - 1));
        if (oup[x] == cls) consider(lup[x], hup + 3 * x);
        if (x + 1 < W && oup[x + 1] == cls) consider(lup[x + 1], hup + 3 * (x + 1));
      }
      if (l < 0) {
        l = static_cast<int>(parent.size());
        parent.push_back(l);
        count.push_back(0);
      }
      lrow[x] = l;
      ++count[l];
    }
  }
}

// Pass 2 of growRegions(): the roots numbered in creation order (= raster order of the
// seeds), labels rewritten to region indices, the pixels listed in raster order.
std::vector<Region> numberRegions(const cv::Mat& o1, cv::Mat& labels, std::vector<int>& parent,
                                  std::vector<int>& count, const std::vector<cv::Vec2i>& span) {
  const int H = o1.rows;
  // Roots in creation order -> region index; pixel counts summed per root.
  const int n = static_cast<int>(parent.size());
  thread_local std::vector<int> index;
  index.assign(n, -1);
  std::vector<Region> regions;
  for (int i = 0; i < n; ++i) {
    const int root = findRoot(parent, i);
    if (root == i) {
      index[i] = static_cast<int>(regions.size());
      regions.emplace_back();
    } else {
      count[root] += count[i];
    }
  }
  for (int i = 0; i < n; ++i) {
    const int root = findRoot(parent, i);
    index[i] = index[root];
    if (root == i) regions[index[i]].points.reserve(count[i]);
  }
  for (int y = 0; y < H; ++y) {
    const uint8_t* orow = o1.ptr<uint8_t>(y);
    int* lrow = labels.ptr<int>(y);
    for (int x = span[y][0]; x <= span[y][1]; ++x) {
      if (lrow[x] < 0) continue;
      const int id = index[lrow[x]];
      lrow[x] = id;
      Region& r = regions[id];
      if (r.class_index < 0) r.class_index = orow[x] - 1;
      r.points.emplace_back(x, y);
    }
  }
  return regions;
}

}  // namespace

std::vector<Region> growRegions(const cv::Mat& o1, const cv::Mat& hsv, double epsilon,
                                cv::Mat* labels_out) {
  CV_Assert(o1.type() == CV_8U && hsv.type() == CV_8UC3 && o1.size() == hsv.size());
  // Alg. 6.1 by raster-scan union-find labelling (the same regions as growRegionsFlood,
  // ~3x faster). The growing criterion links two 8-neighbours p, q of the same class with
  // |img(p) - img(q)| < epsilon; it is symmetric, so the region grown from a seed is the
  // connected component of the seed in that neighbour graph, whatever the visiting order,
  // and the seeds in raster order are the components' first pixels in raster order. Pass 1
  // links every pixel to its W, NW, N and NE neighbours (the other four link to it later)
  // with provisional labels whose root is the smallest (= first created) one; pass 2 numbers
  // the roots in creation order (= raster order of the seeds) and lists the pixels (raster
  // order within a region, where the flood gives stack order).
  cv::Mat local;
  cv::Mat& labels = labels_out ? *labels_out : local;
  labels.create(o1.size(), CV_32S);
  const double eps4 = 4.0 * epsilon;
  thread_local std::vector<int> parent, count;
  thread_local std::vector<cv::Vec2i> span;  // first and last class pixel of every row
  span.resize(o1.rows);
  parent.clear();
  count.clear();
  provisionalLabels(o1, hsv, eps4, labels, parent, count, span);
  std::vector<Region> regions = numberRegions(o1, labels, parent, count, span);
  for (Region& r : regions) updateRegionStats(&r);
  return regions;
}

std::vector<Region> growRegionsFlood(const cv::Mat& o1, const cv::Mat& hsv, double epsilon,
                                     cv::Mat* labels_out) {
  CV_Assert(o1.type() == CV_8U && hsv.type() == CV_8UC3 && o1.size() == hsv.size());
  cv::Mat local;
  cv::Mat& labels = labels_out ? *labels_out : local;
  labels.create(o1.size(), CV_32S);
  labels.setTo(cv::Scalar(-1));
  std::vector<Region> regions;
  thread_local std::vector<cv::Point> stack;
  const int W = o1.cols, H = o1.rows;
  const double eps4 = 4.0 * epsilon;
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
        const uint8_t* hc = hsv.ptr<uint8_t>(c.y) + 3 * c.x;
        for (int k = 0; k < 8; ++k) {
          const int qx = c.x + kDx[k], qy = c.y + kDy[k];
          if (qx < 0 || qy < 0 || qx >= W || qy >= H) continue;
          if (o1.ptr<uint8_t>(qy)[qx] != cls) continue;
          int& lq = labels.ptr<int>(qy)[qx];
          if (lq >= 0) continue;
          if (hsvDistance4(hsv.ptr<uint8_t>(qy) + 3 * qx, hc) >= eps4) continue;
          lq = id;
          r.points.push_back(cv::Point(qx, qy));
          stack.push_back(cv::Point(qx, qy));
        }
      }
      updateRegionStats(&r);
      regions.push_back(std::move(r));
    }
  }
  return regions;
}

namespace {

/// gradientMagnitude of a BGR image at one pixel (3x3 Sobel / 8, largest of the planes; the
/// image border reflected as cv::BORDER_REFLECT_101, as gradientMagnitude does).
float gradientAt(const cv::Mat& img, int x, int y) {
  auto refl = [](int i, int n) { return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i); };
  const int xm = refl(x - 1, img.cols), xp = refl(x + 1, img.cols);
  const uint8_t* rm = img.ptr<uint8_t>(refl(y - 1, img.rows));
  const uint8_t* r0 = img.ptr<uint8_t>(y);
  const uint8_t* rp = img.ptr<uint8_t>(refl(y + 1, img.rows));
  int best = 0;
  for (int c = 0; c < 3; ++c) {
    const int gx = (rm[3 * xp + c] - rm[3 * xm + c]) + 2 * (r0[3 * xp + c] - r0[3 * xm + c]) +
                   (rp[3 * xp + c] - rp[3 * xm + c]);
    const int gy = (rp[3 * xm + c] - rm[3 * xm + c]) + 2 * (rp[3 * x + c] - rm[3 * x + c]) +
                   (rp[3 * xp + c] - rm[3 * xp + c]);
    best = std::max(best, gx * gx + gy * gy);
  }
  return 0.125f * std::sqrt(static_cast<float>(best));
}

/// eliminateReflections on `regions` in place (their pixel lists are moved, not copied).
void eliminateReflectionsInPlace(std::vector<Region>* regions_io, const Preprocessed& pre,
                                 const std::vector<ClassPrior>& classes, const FeatureConfig& cfg,
                                 cv::Mat* labels) {
  std::vector<Region>& regions = *regions_io;
  if (regions.empty()) return;
  const int W = pre.hsv.cols, H = pre.hsv.rows;
  const cv::Rect image(0, 0, W, H);
  DisjointSet sets(regions.size());
  std::vector<std::vector<cv::Point>> added(regions.size());
  // Pixels taken by the reflection pass carry the (pre-merge) region id in `labels`.
  thread_local std::vector<cv::Point> stack;
  for (size_t i = 0; i < regions.size(); ++i) {
    const Region& r = regions[i];
    if (r.pixels < cfg.min_region_pixels / 4 + 1) continue;  // specks: post-processing
    const ClassPrior& prior = classes[r.class_index];
    const int mx = static_cast<int>(std::ceil(cfg.reflection_margin * r.bbox.width)) + 2;
    const int my = static_cast<int>(std::ceil(cfg.reflection_margin * r.bbox.height)) + 2;
    const cv::Rect box =
        cv::Rect(r.bbox.x - mx, r.bbox.y - my, r.bbox.width + 2 * mx, r.bbox.height + 2 * my) &
        image;
    // Mean value V of the region: a highlight is brighter than the surface it lies on.
    double mean_v = 0;
    const size_t step = std::max<size_t>(1, r.points.size() / 256);
    size_t nv = 0;
    for (size_t k = 0; k < r.points.size(); k += step, ++nv)
      mean_v += pre.hsv.at<cv::Vec3b>(r.points[k].y, r.points[k].x)[2];
    mean_v /= std::max<size_t>(1, nv);
    auto reflectionLike = [&](int x, int y) {
      const cv::Vec3b& p = pre.hsv.at<cv::Vec3b>(y, x);
      // A highlight blends the surface colour with white: the hue stays, saturation drops,
      // value rises; its core is near white.
      const bool same_hue = p[1] >= 40 && p[2] >= mean_v + 10 &&
                            hueDistance(p[0], prior.colour.h) <= 1.5 * prior.colour.tol_h;
      const bool white_core = p[1] < 40 && p[2] > std::max(200.0, mean_v + 40);
      if (!same_hue && !white_core) return false;
      // The gradient image of stage 1 at this pixel only: the flood examines the region's
      // border ring, a small part of the box.
      return gradientAt(pre.bgr, x, y) < cfg.reflection_gradient;
    };
    stack.assign(r.points.begin(), r.points.end());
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
    if (m.points.empty()) {
      m.points = std::move(regions[i].points);  // the root comes first: same order as a copy
    } else {
      m.points.insert(m.points.end(), regions[i].points.begin(), regions[i].points.end());
    }
    m.points.insert(m.points.end(), added[i].begin(), added[i].end());
    m.reflection_pixels += regions[i].reflection_pixels + static_cast<int>(added[i].size());
  }
  for (size_t id = 0; id < out.size(); ++id)
    for (const cv::Point& p : out[id].points) labels->ptr<int>(p.y)[p.x] = static_cast<int>(id);
  for (Region& m : out) updateRegionStats(&m);
  regions = std::move(out);
}

/// postProcessRegions in place (pixel lists moved).
void postProcessInPlace(std::vector<Region>* regions_io, const FeatureConfig& cfg);

}  // namespace

std::vector<Region> eliminateReflections(const std::vector<Region>& regions,
                                         const Preprocessed& pre,
                                         const std::vector<ClassPrior>& classes,
                                         const FeatureConfig& cfg, cv::Mat* labels) {
  std::vector<Region> r = regions;
  eliminateReflectionsInPlace(&r, pre, classes, cfg, labels);
  return r;
}

std::vector<Region> postProcessRegions(const std::vector<Region>& regions,
                                       const FeatureConfig& cfg) {
  std::vector<Region> r = regions;
  postProcessInPlace(&r, cfg);
  return r;
}

namespace {

void postProcessInPlace(std::vector<Region>* regions_io, const FeatureConfig& cfg) {
  std::vector<Region>& regions = *regions_io;
  std::vector<int> big, small;
  for (size_t i = 0; i < regions.size(); ++i)
    (regions[i].pixels >= cfg.min_region_pixels ? big : small).push_back(static_cast<int>(i));
  std::vector<Region> out;
  out.reserve(big.size());
  for (int i : big) out.push_back(std::move(regions[i]));
  for (int s : small) {
    const Region& r = regions[s];
    // Merge into the nearest same-class big region within merge_gap of its box.
    int best = -1;
    double best_d = 1e9;
    for (size_t j = 0; j < out.size(); ++j) {
      if (out[j].class_index != r.class_index) continue;
      const cv::Rect& a = out[j].bbox;
      const cv::Rect& b = r.bbox;
      const int dx = std::max({0, a.x - (b.x + b.width - 1), b.x - (a.x + a.width - 1)});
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
  regions = std::move(out);
}

}  // namespace

std::vector<Region> segmentRegions(const Preprocessed& pre, const FeatureConfig& cfg) {
  // Scratch images of this thread, reused from call to call (no page faults per frame).
  thread_local cv::Mat o1_buf, labels;
  const bool have_o1 = !pre.o1.empty() && pre.o1.size() == pre.hsv.size();
  if (!have_o1) colourSegmentation(pre.hsv, cfg.classes, &o1_buf);
  const cv::Mat& o1 = have_o1 ? pre.o1 : o1_buf;
  std::vector<Region> regions = growRegions(o1, pre.hsv, cfg.grow_epsilon, &labels);
  eliminateReflectionsInPlace(&regions, pre, cfg.classes, cfg, &labels);
  postProcessInPlace(&regions, cfg);
  return regions;
}

}  // namespace features
}  // namespace coop_mapping
