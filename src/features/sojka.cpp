#include "coop_mapping/features/sojka.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace coop_mapping {
namespace features {

namespace {
inline double angleDiff(double a, double b) {
  double d = a - b;
  while (d > M_PI) d -= 2 * M_PI;
  while (d < -M_PI) d += 2 * M_PI;
  return d;
}

/// Weighted total-least-squares line through points; returns centroid and direction.
bool fitLine(const std::vector<cv::Point3d>& pts, cv::Point2d* c, cv::Point2d* dir) {
  double sw = 0, sx = 0, sy = 0;
  for (const auto& p : pts) {
    sw += p.z;
    sx += p.z * p.x;
    sy += p.z * p.y;
  }
  if (pts.size() < 3 || sw <= 0) return false;
  const double mx = sx / sw, my = sy / sw;
  double cxx = 0, cxy = 0, cyy = 0;
  for (const auto& p : pts) {
    cxx += p.z * (p.x - mx) * (p.x - mx);
    cxy += p.z * (p.x - mx) * (p.y - my);
    cyy += p.z * (p.y - my) * (p.y - my);
  }
  const double th = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  *c = cv::Point2d(mx, my);
  *dir = cv::Point2d(std::cos(th), std::sin(th));
  return true;
}

void refineCorner(const cv::Mat& b, const cv::Mat& gx, const cv::Mat& gy, const cv::Mat& mag,
                  const cv::Mat& phi, int qx, int qy, int R, const SojkaParams& p, SojkaCorner* sc,
                  int ox, int oy) {
  const int R2 = R + 1;
  if (qx - R2 < 0 || qy - R2 < 0 || qx + R2 >= b.cols || qy + R2 >= b.rows) return;
  double bmin = 1e9, bmax = -1e9;
  for (int dy = -R2; dy <= R2; ++dy)
    for (int dx = -R2; dx <= R2; ++dx) {
      const double v = b.at<float>(qy + dy, qx + dx);
      bmin = std::min(bmin, v);
      bmax = std::max(bmax, v);
    }
  const double mid = 0.5 * (bmin + bmax);
  std::vector<cv::Point3d> arm[2];
  for (int dy = -R2; dy <= R2; ++dy)
    for (int dx = -R2; dx <= R2; ++dx) {
      const double dist = std::hypot(dx, dy);
      if (dist > R2 + 0.01 || dist < 1.5) continue;
      const int xx = qx + dx, yy = qy + dy;
      const double g = mag.at<float>(yy, xx);
      if (g < p.min_gradient) continue;
      const double nx = gx.at<float>(yy, xx) / g, ny = gy.at<float>(yy, xx) / g;
      const double shift = (mid - b.at<float>(yy, xx)) / g;
      if (std::fabs(shift) > 1.5) continue;
      const double px = xx + nx * shift, py = yy + ny * shift;
      // Belongs to an arm through (near) Q: the arm's tangent passes close to Q.
      const double d_tan = nx * (px - qx) + ny * (py - qy);
      if (std::fabs(d_tan) > 1.5) continue;
      const double d = angleDiff(phi.at<float>(yy, xx), sc->direction);
      if (std::fabs(d) < 0.1) continue;  // ambiguous: between the arms
      arm[d > 0 ? 1 : 0].emplace_back(px, py, g);
    }
  cv::Point2d c1, d1, c2, d2;
  if (!fitLine(arm[0], &c1, &d1) || !fitLine(arm[1], &c2, &d2)) return;
  const double den = d1.x * d2.y - d1.y * d2.x;
  if (std::fabs(den) < 0.2) return;  // nearly parallel arms
  const double t = ((c2.x - c1.x) * d2.y - (c2.y - c1.y) * d2.x) / den;
  const cv::Point2d q(c1.x + t * d1.x, c1.y + t * d1.y);
  if (std::hypot(q.x - qx, q.y - qy) > 2.0) return;
  sc->position = cv::Point2d(q.x + ox, q.y + oy);
  // Angle between the arms, measured on the side of the corner's interior: the arms point
  // away from the corner towards their centroids.
  cv::Point2d a1 = c1 - q, a2 = c2 - q;
  const double n1 = std::hypot(a1.x, a1.y), n2 = std::hypot(a2.x, a2.y);
  if (n1 > 1e-6 && n2 > 1e-6)
    sc->angle = std::acos(std::max(-1.0, std::min(1.0, (a1.x * a2.x + a1.y * a2.y) / (n1 * n2))));
}

}  // namespace

namespace {

// A neighbourhood offset with its radial weight w_r, and the offset as an index step in the
// per-pixel arrays.
struct Off {
  int dx, dy, step;
  float dist2, wr;
};

// Per-pixel terms every candidate reuses (a pixel X lies in up to (2R+1)^2 neighbourhoods).
struct PixelTerms {
  std::vector<float> nxv, nyv, invg, sdir2, bv, phiv;
};

// The image area the candidates of the ROI need (the ROI padded by R + 3), cut down to the
// candidates' window when there is one.
cv::Rect workArea(const cv::Rect& roi_in, const cv::Rect& roi, const cv::Rect& image, int R,
                  const SojkaParams& p) {
  const int pad = R + 3;
  cv::Rect big =
      cv::Rect(roi.x - pad, roi.y - pad, roi.width + 2 * pad, roi.height + 2 * pad) & image;
  if (p.candidate_window > 0) {
    // Only the candidates' window is evaluated: it needs its Omega(Q) (R, R + 1 for the
    // refinement) plus the smoothing and Sobel support (4 + 1 px for sigma 1), so the
    // images are computed on that square only (the values there are the same).
    const int ccx = roi_in.x + roi_in.width / 2, ccy = roi_in.y + roi_in.height / 2;
    const int support = static_cast<int>(std::ceil(4 * std::max(0.0, p.smoothing))) + 1;
    const int h = p.candidate_window + 2 + R + 1 + support;
    big &= cv::Rect(ccx - h, ccy - h, 2 * h + 1, 2 * h + 1);
  }
  return big;
}

// Neighbourhood offsets with their radial weights w_r (Gaussian, sigma = R / 2).
void neighbourhoodOffsets(int R, int bw, std::vector<Off>* offs) {
  offs->clear();
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      const double d = std::hypot(dx, dy);
      if ((dx == 0 && dy == 0) || d > R + 0.01) continue;
      offs->push_back({dx, dy, dy * bw + dx, static_cast<float>(d * d),
                       static_cast<float>(std::exp(-d * d / (0.5 * R * R)))});
    }
}

// The unit gradient n = g / |g| (cos / sin of phi), noise^2 / |g|^2 for the direction
// spread, 1 / |g|; pixels below the weight threshold (0.25 min_gradient) get inv_g = 0.
void pixelTerms(const cv::Mat& b, const cv::Mat& gx, const cv::Mat& gy, const cv::Mat& mag,
                const cv::Mat& phi, const SojkaParams& p, PixelTerms* t) {
  const int bw = b.cols;
  const int npx = b.cols * b.rows;
  for (auto* v : {&t->nxv, &t->nyv, &t->invg, &t->sdir2, &t->bv, &t->phiv}) v->resize(npx);
  const float g_min = static_cast<float>(0.25 * p.min_gradient);
  const float noise2 = static_cast<float>(p.noise * p.noise);
  for (int y = 0; y < b.rows; ++y) {
    const float* gxr = gx.ptr<float>(y);
    const float* gyr = gy.ptr<float>(y);
    const float* mr = mag.ptr<float>(y);
    const float* br = b.ptr<float>(y);
    const float* pr = phi.ptr<float>(y);
    for (int x = 0; x < bw; ++x) {
      const int i = y * bw + x;
      const float g = mr[x];
      const float ig = g >= g_min && g > 0 ? 1.0f / g : 0.0f;
      t->invg[i] = ig;
      t->nxv[i] = gxr[x] * ig;
      t->nyv[i] = gyr[x] * ig;
      t->sdir2[i] = noise2 * ig * ig;
      t->bv[i] = br[x];
      t->phiv[i] = pr[x];
    }
  }
}

// Candidate Q at index qi: its apparency (sum of P_sg |g| w_r), mean gradient direction mu
// and direction variance over Omega(Q). False when Q is no corner candidate.
bool candidateTerms(const std::vector<Off>& offs, const PixelTerms& t, int qi, const SojkaParams& p,
                    std::vector<float>* wbuf, std::vector<float>* pbuf, double* app, double* mu,
                    double* var, double* dev) {
  const float bq = t.bv[qi];
  const size_t n_offs = offs.size();
  // Sums in double (weights span many orders of magnitude), terms in float.
  double sw = 0, sc = 0, ss = 0, sw2_noise = 0;
  for (size_t k = 0; k < n_offs; ++k) {
    const Off& o = offs[k];
    const int xi = qi + o.step;
    const float ig = t.invg[xi];
    (*wbuf)[k] = 0;
    if (ig == 0.0f) continue;  // |g(X)| < 0.25 min_gradient
    const float nx = t.nxv[xi], ny = t.nyv[xi];
    // Distance of X from the isoline b(Q), and of Q from the isoline tangent at X.
    const float d_iso = (t.bv[xi] - bq) * ig;
    const float d_tan = nx * o.dx + ny * o.dy;
    // Spread: 0.7 px for the position, plus the direction uncertainty times distance.
    const float s2 = 0.5f + t.sdir2[xi] * o.dist2;
    const float e = (d_iso * d_iso + d_tan * d_tan) / (2.0f * s2);
    if (e > 30.0f) continue;  // P_sg < 1e-13: X is irrelevant (area C of Fig. 6.22)
    const float psg = std::exp(-e);
    const float w = psg * o.wr / ig;  // P_sg |g| w_r
    (*wbuf)[k] = w;
    (*pbuf)[k] = t.phiv[xi];
    sw += w;
    sc += w * nx;  // cos(phi(X)) = gx / |g|
    ss += w * ny;  // sin(phi(X)) = gy / |g|
    sw2_noise += double(w) * w * t.sdir2[xi];
  }
  *app = sw;
  if (sw <= 1e-9 || *app < p.min_apparency) return false;
  *mu = std::atan2(ss, sc);
  *var = 0;
  for (size_t k = 0; k < n_offs; ++k) {
    if ((*wbuf)[k] <= 0) continue;
    const double d = angleDiff((*pbuf)[k], *mu);
    *var += (*wbuf)[k] * d * d;
  }
  *var /= sw;
  const double sigma_phi = std::sqrt(*var);
  // Two arms of angle alpha: their gradient directions differ by pi - alpha.
  *dev = 2.0 * sigma_phi;
  const double precision = std::sqrt(sw2_noise) / sw;  // of the mean direction
  return !(*dev < p.min_angle_dev || sigma_phi < 3.0 * precision);
}

// Is Corr at (x, y) > 0 the maximum of its 5x5 neighbourhood? Ties resolved towards the first
// in raster order.
bool isLocalMax(const cv::Mat& corr, int x, int y) {
  const float c = corr.at<float>(y, x);
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const int xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= corr.cols || yy >= corr.rows) continue;
      const float o = corr.at<float>(yy, xx);
      if (o > c || (o == c && (dy < 0 || (dy == 0 && dx < 0)))) return false;
    }
  return true;
}

// Quadratic subpixel refinement of the maximum of Corr at (x, y): the offset from (x, y).
cv::Point2d subpixelOffset(const cv::Mat& corr, int x, int y) {
  const float c = corr.at<float>(y, x);
  auto at = [&](int xx, int yy) {
    if (xx < 0 || yy < 0 || xx >= corr.cols || yy >= corr.rows) return 0.0;
    return static_cast<double>(corr.at<float>(yy, xx));
  };
  auto offset = [](double m, double c0, double pl) {
    const double den = m - 2 * c0 + pl;
    if (den >= -1e-12) return 0.0;
    return std::max(-0.5, std::min(0.5, 0.5 * (m - pl) / den));
  };
  return cv::Point2d(offset(at(x - 1, y), c, at(x + 1, y)), offset(at(x, y - 1), c, at(x, y + 1)));
}

}  // namespace

std::vector<SojkaCorner> detectSojkaCorners(const cv::Mat& gray, const cv::Rect& roi_in,
                                            const SojkaParams& p) {
  std::vector<SojkaCorner> out;
  const cv::Rect image(0, 0, gray.cols, gray.rows);
  const cv::Rect roi = roi_in & image;
  if (roi.area() == 0) return out;
  const int R = std::max(2, p.radius);
  const cv::Rect big = workArea(roi_in, roi, image, R, p);
  // Scratch of this thread (the ROI sizes repeat: no allocation after the first frames).
  thread_local cv::Mat b, gx, gy, mag, phi, corr, appar, angle, mean_dir;
  gray(big).convertTo(b, CV_32F);
  if (p.smoothing > 0) cv::GaussianBlur(b, b, cv::Size(0, 0), p.smoothing);
  // Sobel / 8 = brightness change per pixel.
  cv::Sobel(b, gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(b, gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  cv::cartToPolar(gx, gy, mag, phi);  // phi in [0, 2pi)

  const int bw = big.width;
  thread_local std::vector<Off> offs;
  neighbourhoodOffsets(R, bw, &offs);
  thread_local PixelTerms terms;
  pixelTerms(b, gx, gy, mag, phi, p, &terms);

  const int rx0 = roi.x - big.x, ry0 = roi.y - big.y;
  for (cv::Mat* m : {&corr, &appar, &angle, &mean_dir}) {
    m->create(roi.size(), CV_32F);
    m->setTo(cv::Scalar(0));
  }
  thread_local std::vector<float> wbuf, pbuf;
  wbuf.resize(offs.size());
  pbuf.resize(offs.size());
  // Candidates Q: the whole ROI, or only the window around its centre when the caller
  // looks for the corner near a predicted point (`candidate_window`, plus the 2 px of the
  // local-maximum test).
  int cx0 = 0, cx1 = roi.width - 1, cy0 = 0, cy1 = roi.height - 1;
  if (p.candidate_window > 0) {
    const int ccx = roi_in.x + roi_in.width / 2 - roi.x, ccy = roi_in.y + roi_in.height / 2 - roi.y;
    const int h = p.candidate_window + 2;
    cx0 = std::max(cx0, ccx - h);
    cx1 = std::min(cx1, ccx + h);
    cy0 = std::max(cy0, ccy - h);
    cy1 = std::min(cy1, ccy + h);
  }
  for (int y = cy0; y <= cy1; ++y) {
    for (int x = cx0; x <= cx1; ++x) {
      const int qx = x + rx0, qy = y + ry0;
      const double gq = mag.at<float>(qy, qx);
      if (gq < p.min_gradient) continue;
      if (qx - R < 0 || qy - R < 0 || qx + R >= big.width || qy + R >= big.height) continue;
      double app, mu, var, dev;
      if (!candidateTerms(offs, terms, qy * bw + qx, p, &wbuf, &pbuf, &app, &mu, &var, &dev))
        continue;
      corr.at<float>(y, x) = static_cast<float>(gq * var);
      appar.at<float>(y, x) = static_cast<float>(app);
      angle.at<float>(y, x) = static_cast<float>(M_PI - dev);
      mean_dir.at<float>(y, x) = static_cast<float>(mu);
    }
  }
  // Local maxima of Corr (5x5), with a quadratic subpixel refinement.
  for (int y = 0; y < roi.height; ++y) {
    for (int x = 0; x < roi.width; ++x) {
      const float c = corr.at<float>(y, x);
      if (c <= 0) continue;
      if (!isLocalMax(corr, x, y)) continue;
      SojkaCorner sc;
      const cv::Point2d off = subpixelOffset(corr, x, y);
      sc.position = cv::Point2d(roi.x + x + off.x, roi.y + y + off.y);
      sc.response = c;
      sc.apparency = appar.at<float>(y, x);
      sc.angle = angle.at<float>(y, x);
      sc.direction = mean_dir.at<float>(y, x);
      // Subpixel location from the isoline model: the points X of Omega(Q) with high
      // P_sg, moved along their gradient onto the mid-level isoline of the local contrast,
      // form the two straight arms of the corner (split by the sign of phi(X) - mu); the
      // arms' intersection is the corner, their directions give its angle. Points within
      // 1.5 px of Q are left out (blurring rounds the apex).
      refineCorner(b, gx, gy, mag, phi, x + rx0, y + ry0, R, p, &sc, big.x, big.y);
      out.push_back(sc);
    }
  }
  std::sort(out.begin(), out.end(),
            [](const SojkaCorner& a, const SojkaCorner& b) { return a.response > b.response; });
  return out;
}

}  // namespace features
}  // namespace coop_mapping
