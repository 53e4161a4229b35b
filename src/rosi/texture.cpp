// Texture integration with a z-buffer occlusion test (thesis 6.5.3); see texture.h.
#include "coop_mapping/rosi/texture.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coop_mapping {
namespace rosi {

bool CameraModel::project(const Eigen::Vector3d& p_rosi, double* u, double* v,
                          double* depth) const {
  const Eigen::Vector3d p = camera_from_rosi * p_rosi;
  if (p.z() <= 1e-6) return false;
  double x = p.x() / p.z(), y = p.y() / p.z();
  if (!D.empty()) {
    const double k1 = D.size() > 0 ? D[0] : 0.0, k2 = D.size() > 1 ? D[1] : 0.0;
    const double p1 = D.size() > 2 ? D[2] : 0.0, p2 = D.size() > 3 ? D[3] : 0.0;
    const double k3 = D.size() > 4 ? D[4] : 0.0;
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    x = xd;
    y = yd;
  }
  *u = K(0, 0) * x + K(0, 1) * y + K(0, 2);
  *v = K(1, 1) * y + K(1, 2);
  *depth = p.z();
  return *u >= 0.0 && *v >= 0.0 && *u < width && *v < height;
}

Eigen::Vector3d CameraModel::pixelRay(double u, double v) const {
  const double y = (v - K(1, 2)) / K(1, 1);
  const double x = (u - K(0, 2) - K(0, 1) * y) / K(0, 0);
  return Eigen::Vector3d(x, y, 1.0).normalized();
}

bool CameraModel::valid(std::string* error) const {
  if (width <= 0 || height <= 0) {
    if (error) *error = "camera model has no image size";
    return false;
  }
  if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0) || !K.allFinite() ||
      !camera_from_rosi.matrix().allFinite()) {
    if (error) *error = "camera model has invalid intrinsics or extrinsics";
    return false;
  }
  return true;
}

bool applyTexture(const cv::Mat& bgr, const CameraModel& camera, const TextureConfig& config,
                  RangeImage* image, TextureStats* stats, std::string* error) {
  if (!camera.valid(error)) return false;
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    if (error) *error = "texture image is empty or not 8-bit 3-channel (bgr8)";
    return false;
  }
  if (bgr.cols != camera.width || bgr.rows != camera.height) {
    if (error) {
      *error = "texture image is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
               ", camera model expects " + std::to_string(camera.width) + "x" +
               std::to_string(camera.height);
    }
    return false;
  }
  RangeImage& img = *image;
  const int cell = std::max(1, config.zbuffer_cell);
  const int gw = (camera.width + cell - 1) / cell, gh = (camera.height + cell - 1) / cell;
  std::vector<float> zbuf(static_cast<size_t>(gw) * gh, std::numeric_limits<float>::max());
  std::vector<float> depth(img.size(), 0.0f);
  const size_t n = img.size();

  // Footprint radius (in cells) per column from the angular spacing of the scan.
  const double focal = 0.5 * (camera.K(0, 0) + camera.K(1, 1));
  std::vector<int> col_radius(img.cols, 0);
  for (int c = 0; c < img.cols; ++c) {
    const double dcol = img.cols > 1 ? std::abs(img.col_alpha[1] - img.col_alpha[0]) : 0.0;
    const double drow = std::abs(img.rotation_per_row * std::sin(img.col_alpha[c]));
    const double spacing_px = focal * std::max(dcol, drow) * config.splat_scale;
    col_radius[c] = static_cast<int>(std::floor(spacing_px / cell));
  }

  // Pass 1: project and splat the nearest depth.
  TextureStats st;
  const Eigen::Matrix3d R = camera.camera_from_rosi.linear();
  const Eigen::Vector3d t = camera.camera_from_rosi.translation();
  const bool distorted = !camera.D.empty();
  const double fx = camera.K(0, 0), fy = camera.K(1, 1), cx = camera.K(0, 2), cy = camera.K(1, 2),
               skew = camera.K(0, 1);
  for (size_t k = 0; k < n; ++k) {
    img.pixel_u[k] = img.pixel_v[k] = -1.0f;
    img.coloured[k] = 0;
    if (!img.valid[k]) continue;
    double u, v, z;
    const Eigen::Vector3d p = img.points[k].cast<double>();
    if (distorted) {
      if (!camera.project(p, &u, &v, &z)) continue;
    } else {
      const Eigen::Vector3d q = R * p + t;
      if (q.z() <= 1e-6) continue;
      z = q.z();
      const double x = q.x() / z, y = q.y() / z;
      u = fx * x + skew * y + cx;
      v = fy * y + cy;
      if (u < 0.0 || v < 0.0 || u >= camera.width || v >= camera.height) continue;
    }
    img.pixel_u[k] = static_cast<float>(u);
    img.pixel_v[k] = static_cast<float>(v);
    depth[k] = static_cast<float>(z);
    ++st.in_view;
    const int gx = static_cast<int>(u) / cell, gy = static_cast<int>(v) / cell;
    const int rad = col_radius[k % img.cols];
    const int x0 = std::max(0, gx - rad), x1 = std::min(gw - 1, gx + rad);
    const int y0 = std::max(0, gy - rad), y1 = std::min(gh - 1, gy + rad);
    const float zf = static_cast<float>(z);
    for (int yy = y0; yy <= y1; ++yy) {
      float* row = &zbuf[static_cast<size_t>(yy) * gw];
      for (int xx = x0; xx <= x1; ++xx) row[xx] = std::min(row[xx], zf);
    }
  }

  // Pass 2: visible points take the colour of their pixel.
  for (size_t k = 0; k < n; ++k) {
    if (img.pixel_u[k] < 0.0f) continue;
    const int px = static_cast<int>(img.pixel_u[k]), py = static_cast<int>(img.pixel_v[k]);
    const float zmin = zbuf[static_cast<size_t>(py / cell) * gw + px / cell];
    const double tol = config.depth_tolerance + config.depth_tolerance_factor * depth[k];
    if (depth[k] > zmin + tol) {
      ++st.occluded;
      continue;
    }
    const cv::Vec3b& c = bgr.at<cv::Vec3b>(py, px);
    img.rgb[k] = {c[2], c[1], c[0]};
    img.coloured[k] = 1;
    ++st.coloured;
  }
  if (stats) *stats = st;
  return true;
}

}  // namespace rosi
}  // namespace coop_mapping
