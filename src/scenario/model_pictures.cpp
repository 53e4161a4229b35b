// Model pictures fitted to the model's bounding box (see model_pictures.h).
#include "coop_mapping/scenario/model_pictures.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace coop_mapping {
namespace scenario {

namespace {

const cv::Vec3b kBackground(32, 32, 32);

bool usable(const ColoredPoint& p, double cut_z) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.z <= cut_z;
}

cv::Mat emptyPicture() { return cv::Mat(64, 64, CV_8UC3, cv::Scalar(kBackground)); }

// Colour of a point: the turbo colour map over [z_lo, z_hi] or the point's own colour.
class Colouring {
 public:
  Colouring(const ModelPictureOptions& o, double z_lo, double z_hi)
      : by_height_(o.colour_by_height), z_lo_(z_lo), z_span_(std::max(1e-3, z_hi - z_lo)) {
    cv::Mat ramp(256, 1, CV_8U);
    for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i) = static_cast<uint8_t>(i);
    cv::applyColorMap(ramp, lut_, cv::COLORMAP_TURBO);
  }
  cv::Vec3b operator()(const ColoredPoint& p, float shade) const {
    cv::Vec3b c(p.b, p.g, p.r);
    if (by_height_) {
      // Turbo's darkest ends (near-black blue, dark red) are left out: the floor stays
      // visible on the dark background and the wall tops a bright red.
      const double t = std::clamp((p.z - z_lo_) / z_span_, 0.0, 1.0);
      c = lut_.at<cv::Vec3b>(static_cast<int>(std::lround((0.12 + 0.8 * t) * 255)));
    }
    return cv::Vec3b(static_cast<uint8_t>(c[0] * shade), static_cast<uint8_t>(c[1] * shade),
                     static_cast<uint8_t>(c[2] * shade));
  }

 private:
  bool by_height_;
  double z_lo_, z_span_;
  cv::Mat lut_;
};

// Square splat of side `size` centred on (u, v), z-buffered: `closer(a, b)` is true when depth a
// wins over the stored depth b.
template <class Closer>
void splat(cv::Mat& img, cv::Mat& depth, double u, double v, int size, float d,
           const cv::Vec3b& colour, Closer closer) {
  const int u0 = static_cast<int>(std::floor(u - 0.5 * (size - 1)));
  const int v0 = static_cast<int>(std::floor(v - 0.5 * (size - 1)));
  for (int dv = 0; dv < size; ++dv) {
    const int vv = v0 + dv;
    if (vv < 0 || vv >= img.rows) continue;
    for (int du = 0; du < size; ++du) {
      const int uu = u0 + du;
      if (uu < 0 || uu >= img.cols) continue;
      float& z = depth.at<float>(vv, uu);
      if (!closer(d, z)) continue;
      z = d;
      img.at<cv::Vec3b>(vv, uu) = colour;
    }
  }
}

double quantile(std::vector<float>& v, double q) {
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

ModelBounds modelBounds(const std::vector<ColoredPoint>& pts, const ModelPictureOptions& o) {
  ModelBounds b;
  std::array<std::vector<float>, 3> axis;
  for (auto& a : axis) a.reserve(pts.size());
  for (const auto& p : pts) {
    if (!usable(p, o.cut_z)) continue;
    axis[0].push_back(p.x);
    axis[1].push_back(p.y);
    axis[2].push_back(p.z);
  }
  b.points = axis[0].size();
  if (b.points == 0) return b;
  const double q = std::clamp(o.outlier_fraction, 0.0, 0.2);
  for (int i = 0; i < 3; ++i) {
    b.lo[i] = quantile(axis[i], q);
    b.hi[i] = quantile(axis[i], 1.0 - q);
  }
  return b;
}

cv::Mat renderModelTop(const std::vector<ColoredPoint>& pts, const ModelPictureOptions& o) {
  const ModelBounds b = modelBounds(pts, o);
  if (!b.valid()) return emptyPicture();
  const int L = std::max(64, o.long_side_px);
  const double margin = std::clamp(o.margin, 0.0, 0.3) * L;
  const double ex = std::max(0.1, b.hi.x() - b.lo.x()), ey = std::max(0.1, b.hi.y() - b.lo.y());
  const double scale = (L - 2 * margin) / std::max(ex, ey);  // px per m
  const int w = std::max(64, static_cast<int>(std::ceil(ex * scale + 2 * margin)));
  const int h = std::max(64, static_cast<int>(std::ceil(ey * scale + 2 * margin)));
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(kBackground));
  cv::Mat zbuf(h, w, CV_32F, cv::Scalar(-std::numeric_limits<float>::max()));
  // The box is centred in the picture (the short side's margin may be larger).
  const double u0 = 0.5 * (w - ex * scale), v0 = 0.5 * (h - ey * scale);
  // At least 2 px: walls seen from above are lines of one point's width.
  const int size = std::clamp(static_cast<int>(std::lround(o.point_size_m * scale)), 2, 8);
  const Colouring colour(o, b.lo.z(), std::min(o.cut_z, b.hi.z()));
  for (const auto& p : pts) {
    if (!usable(p, o.cut_z)) continue;
    const double u = u0 + (p.x - b.lo.x()) * scale;
    const double v = h - v0 - (p.y - b.lo.y()) * scale;  // north up
    splat(img, zbuf, u, v, size, p.z, colour(p, 1.0f), [](float a, float z) { return a > z; });
  }
  return img;
}

cv::Mat renderModelPerspective(const std::vector<ColoredPoint>& pts, const ModelPictureOptions& o) {
  const ModelBounds b = modelBounds(pts, o);
  if (!b.valid()) return emptyPicture();
  const double az = o.azimuth_deg * M_PI / 180.0;
  const double el = std::clamp(o.elevation_deg, 5.0, 85.0) * M_PI / 180.0;
  const Eigen::Vector3d fwd(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                            -std::sin(el));
  const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = right.cross(fwd);
  const Eigen::Vector3d centre = 0.5 * (b.lo + b.hi);

  // Camera distance: the least at which every corner of the box is within the field of view
  // (a square picture of that field of view), so the perspective is that of a camera just
  // outside the building.
  std::array<Eigen::Vector3d, 8> corners;
  for (int i = 0; i < 8; ++i)
    corners[i] = Eigen::Vector3d(i & 1 ? b.hi.x() : b.lo.x(), i & 2 ? b.hi.y() : b.lo.y(),
                                 i & 4 ? b.hi.z() : b.lo.z()) -
                 centre;
  const double t = std::tan(0.5 * std::clamp(o.fov_deg, 10.0, 120.0) * M_PI / 180.0);
  double dist = 0.5;
  for (const auto& c : corners) {
    const double z = c.dot(fwd);
    dist = std::max({dist, std::abs(c.dot(right)) / t - z, std::abs(c.dot(up)) / t - z, 0.5 - z});
  }
  const Eigen::Vector3d eye = centre - dist * fwd;

  // Zoom and principal point: the projected box fills the picture's long side (or the short
  // side, whichever binds) and is centred; the picture takes the box's aspect.
  double umin = std::numeric_limits<double>::max(), umax = -umin, vmin = umin, vmax = -umin;
  for (const auto& c : corners) {
    const Eigen::Vector3d d = c + centre - eye;
    const double zc = d.dot(fwd);
    umin = std::min(umin, d.dot(right) / zc), umax = std::max(umax, d.dot(right) / zc);
    vmin = std::min(vmin, -d.dot(up) / zc), vmax = std::max(vmax, -d.dot(up) / zc);
  }
  const int L = std::max(64, o.long_side_px);
  const double m = std::clamp(o.margin, 0.0, 0.3);
  const double su = std::max(1e-6, umax - umin), sv = std::max(1e-6, vmax - vmin);
  // Aspect kept within 1:2 .. 2:1 so a long corridor stays a readable picture.
  const double aspect = std::clamp(sv / su, 0.5, 2.0);  // height / width
  const int w = aspect <= 1.0 ? L : std::max(64, static_cast<int>(std::lround(L / aspect)));
  const int h = aspect <= 1.0 ? std::max(64, static_cast<int>(std::lround(L * aspect))) : L;
  const double f = std::min(w * (1 - 2 * m) / su, h * (1 - 2 * m) / sv);
  const double pu = 0.5 * w - f * 0.5 * (umin + umax), pv = 0.5 * h - f * 0.5 * (vmin + vmax);

  cv::Mat img(h, w, CV_8UC3, cv::Scalar(kBackground));
  cv::Mat zbuf(h, w, CV_32F, cv::Scalar(std::numeric_limits<float>::max()));
  double zmin = std::numeric_limits<double>::max(), zmax = 0.0;
  for (const auto& c : corners) {
    const double zc = (c + centre - eye).dot(fwd);
    zmin = std::min(zmin, zc), zmax = std::max(zmax, zc);
  }
  const double zspan = std::max(1e-3, zmax - zmin);
  const Colouring colour(o, b.lo.z(), std::min(o.cut_z, b.hi.z()));
  for (const auto& p : pts) {
    if (!usable(p, o.cut_z)) continue;
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - eye;
    const double zc = d.dot(fwd);
    if (zc < 0.05) continue;
    const double u = pu + f * d.dot(right) / zc, v = pv - f * d.dot(up) / zc;
    const int size = std::clamp(static_cast<int>(std::lround(o.point_size_m * f / zc)), 1, 8);
    // Depth cue: farther points darker (1.0 .. 0.6 over the box's depth).
    const float shade = static_cast<float>(1.0 - 0.4 * std::clamp((zc - zmin) / zspan, 0.0, 1.0));
    splat(img, zbuf, u, v, size, static_cast<float>(zc), colour(p, shade),
          [](float a, float z) { return a < z; });
  }
  return img;
}

cv::Rect contentBox(const cv::Mat& picture) {
  if (picture.empty() || picture.type() != CV_8UC3) return {};
  const cv::Vec3b bg = picture.at<cv::Vec3b>(0, 0);
  int u0 = picture.cols, v0 = picture.rows, u1 = -1, v1 = -1;
  for (int v = 0; v < picture.rows; ++v) {
    const cv::Vec3b* row = picture.ptr<cv::Vec3b>(v);
    for (int u = 0; u < picture.cols; ++u) {
      if (row[u] == bg) continue;
      u0 = std::min(u0, u), u1 = std::max(u1, u);
      v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
  }
  if (u1 < 0) return {};
  return cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
}

}  // namespace scenario
}  // namespace coop_mapping
