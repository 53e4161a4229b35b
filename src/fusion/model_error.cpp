// Model error of the fused map against the ground-truth floor plan (see model_error.h).
#include "coop_mapping/fusion/model_error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace coop_mapping {
namespace fusion {

ModelErrorEvaluator::ModelErrorEvaluator(const OccupancyGrid2D& truth, double wall_height,
                                         double floor_z, int occupied_threshold)
    : truth_(truth), floor_z_(floor_z), ceiling_z_(floor_z + wall_height) {
  if (!truth.valid() || !(wall_height > 0)) return;
  // Nearest wall cell per cell: OpenCV's distance transform with per-pixel labels (zero
  // pixels = walls); the label of a wall pixel is its own, so labels map back to cells.
  const int w = static_cast<int>(truth.width), h = static_cast<int>(truth.height);
  cv::Mat src(h, w, CV_8UC1);
  bool any = false;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const bool wall = truth.at(c, r) >= occupied_threshold;
      src.at<uint8_t>(r, c) = wall ? 0 : 255;
      any = any || wall;
    }
  if (!any) return;
  cv::Mat dist, labels;
  cv::distanceTransform(src, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<int> cell_of_label(static_cast<size_t>(w) * h + 1, -1);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      if (src.at<uint8_t>(r, c) == 0) cell_of_label[labels.at<int>(r, c)] = r * w + c;
  nearest_.assign(static_cast<size_t>(w) * h, -1);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) nearest_[r * w + c] = cell_of_label[labels.at<int>(r, c)];
  valid_ = true;
}

double ModelErrorEvaluator::wallDistance2D(double x, double y) const {
  const int w = static_cast<int>(truth_.width), h = static_cast<int>(truth_.height);
  const double res = truth_.resolution;
  const int c0 = std::clamp(static_cast<int>(std::floor((x - truth_.origin_x) / res)), 0, w - 1);
  const int r0 = std::clamp(static_cast<int>(std::floor((y - truth_.origin_y) / res)), 0, h - 1);
  double best = std::numeric_limits<double>::infinity();
  // The labelled nearest cells of the 3x3 neighbourhood; exact point-to-square distance.
  for (int dr = -1; dr <= 1; ++dr)
    for (int dc = -1; dc <= 1; ++dc) {
      const int r = r0 + dr, c = c0 + dc;
      if (r < 0 || c < 0 || r >= h || c >= w) continue;
      const int n = nearest_[r * w + c];
      if (n < 0) continue;
      const double x0 = truth_.origin_x + (n % w) * res, y0 = truth_.origin_y + (n / w) * res;
      const double dx = std::max({x0 - x, 0.0, x - (x0 + res)});
      const double dy = std::max({y0 - y, 0.0, y - (y0 + res)});
      best = std::min(best, std::hypot(dx, dy));
    }
  return best;
}

double ModelErrorEvaluator::pointError(const Eigen::Vector3d& p) const {
  if (!valid_) return std::numeric_limits<double>::quiet_NaN();
  const double dz_out = std::max({floor_z_ - p.z(), 0.0, p.z() - ceiling_z_});
  const double wall = std::hypot(wallDistance2D(p.x(), p.y()), dz_out);
  return std::min({std::abs(p.z() - floor_z_), std::abs(p.z() - ceiling_z_), wall});
}

ModelErrorStats ModelErrorEvaluator::evaluate(const std::vector<ColoredPoint>& points) const {
  ModelErrorStats s;
  if (!valid_) return s;
  std::vector<double> e;
  e.reserve(points.size());
  for (const auto& p : points)
    if (p.finite()) e.push_back(pointError(Eigen::Vector3d(p.x, p.y, p.z)));
  if (e.empty()) return s;
  s.points = e.size();
  double sum = 0;
  for (double v : e) sum += v;
  s.mean = sum / e.size();
  std::sort(e.begin(), e.end());
  s.median = e[e.size() / 2];
  s.p95 = e[std::min(e.size() - 1, static_cast<size_t>(0.95 * e.size()))];
  s.max = e.back();
  return s;
}

}  // namespace fusion
}  // namespace coop_mapping
