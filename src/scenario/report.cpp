#include "coop_mapping/scenario/report.h"

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace coop_mapping {
namespace scenario {

bool Grid2D::cellOf(double x, double y, int* cx, int* cy) const {
  *cx = static_cast<int>(std::floor((x - origin_x) / resolution));
  *cy = static_cast<int>(std::floor((y - origin_y) / resolution));
  return inside(*cx, *cy);
}

double pathLength(const std::vector<Eigen::Vector2d>& path) {
  double len = 0.0;
  for (size_t i = 1; i < path.size(); ++i) len += (path[i] - path[i - 1]).norm();
  return len;
}

double overlapRatio(const std::vector<std::vector<uint8_t>>& masks) {
  if (masks.empty()) return 0.0;
  const size_t n = masks.front().size();
  size_t sum = 0, uni = 0;
  for (size_t i = 0; i < n; ++i) {
    int c = 0;
    for (const auto& m : masks) c += (i < m.size() && m[i]) ? 1 : 0;
    sum += c;
    uni += c > 0 ? 1 : 0;
  }
  return uni == 0 ? 0.0 : double(sum) / double(uni) - 1.0;
}

namespace {
const cv::Scalar kRobotColours[] = {
    {200, 60, 20}, {20, 120, 230}, {40, 170, 40}, {180, 40, 180},
    {0, 160, 200}, {120, 120, 0},  {90, 60, 200}, {30, 90, 150},
};
}  // namespace

cv::Mat renderExploration(const Grid2D& grid, const std::vector<Track>& tracks,
                          const std::vector<MapLandmark>& landmarks,
                          const std::vector<Eigen::Vector2d>& scan_places,
                          const std::vector<Eigen::Vector2d>& frontiers, int ppc) {
  if (!grid.valid() || ppc < 1) return cv::Mat(1, 1, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::Mat img(grid.height * ppc, grid.width * ppc, CV_8UC3);
  for (int cy = 0; cy < grid.height; ++cy) {
    for (int cx = 0; cx < grid.width; ++cx) {
      const int8_t v = grid.at(cx, cy);
      const uint8_t g = v < 0 ? 160 : (v >= 50 ? 0 : 255);
      // Image row 0 is the top: flip y so north is up.
      cv::rectangle(img, cv::Rect(cx * ppc, (grid.height - 1 - cy) * ppc, ppc, ppc),
                    cv::Scalar(g, g, g), cv::FILLED);
    }
  }
  auto px = [&](const Eigen::Vector2d& p) {
    const double fx = (p.x() - grid.origin_x) / grid.resolution * ppc;
    const double fy = (grid.height - (p.y() - grid.origin_y) / grid.resolution) * ppc;
    return cv::Point(static_cast<int>(std::lround(fx)), static_cast<int>(std::lround(fy)));
  };
  for (const auto& f : frontiers) cv::circle(img, px(f), 2, cv::Scalar(0, 200, 255), cv::FILLED);
  for (size_t i = 0; i < tracks.size(); ++i) {
    const cv::Scalar c = kRobotColours[i % 8];
    const auto& path = tracks[i].path;
    for (size_t k = 1; k < path.size(); ++k) {
      if (!tracks[i].master && (k / 4) % 2 == 1) continue;  // slaves dashed
      cv::line(img, px(path[k - 1]), px(path[k]), c, tracks[i].master ? 2 : 1, cv::LINE_AA);
    }
    if (!path.empty()) {
      cv::circle(img, px(path.front()), 4, c, cv::FILLED);
      cv::putText(img, tracks[i].robot, px(path.back()) + cv::Point(4, -4),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, c, 1, cv::LINE_AA);
    }
  }
  for (const auto& s : scan_places) {
    cv::drawMarker(img, px(s), cv::Scalar(0, 140, 0), cv::MARKER_TILTED_CROSS, 8, 2);
  }
  for (const auto& l : landmarks) {
    const cv::Scalar c = l.landmark_class == 2 ? cv::Scalar(0, 0, 230) : cv::Scalar(230, 80, 0);
    cv::drawMarker(img, px(l.position.head<2>()), c, cv::MARKER_DIAMOND, 8, 2);
  }
  return img;
}

cv::Mat renderTopView(const std::vector<ColoredPoint>& pts, double cut_z, double ppm) {
  float minx = std::numeric_limits<float>::max(), miny = minx;
  float maxx = -minx, maxy = -minx, minz = minx, maxz = -minx;
  for (const auto& p : pts) {
    if (p.z > cut_z || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    minx = std::min(minx, p.x), maxx = std::max(maxx, p.x);
    miny = std::min(miny, p.y), maxy = std::max(maxy, p.y);
    minz = std::min(minz, p.z), maxz = std::max(maxz, p.z);
  }
  if (minx > maxx) return cv::Mat(64, 64, CV_8UC3, cv::Scalar(40, 40, 40));
  const int w = std::min(4000, static_cast<int>((maxx - minx) * ppm) + 20);
  const int h = std::min(4000, static_cast<int>((maxy - miny) * ppm) + 20);
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::Mat zbuf(h, w, CV_32F, cv::Scalar(-1e9f));
  const float zr = std::max(1e-3f, maxz - minz);
  for (const auto& p : pts) {
    if (p.z > cut_z || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const int u = 10 + static_cast<int>((p.x - minx) * ppm);
    const int v = h - 10 - static_cast<int>((p.y - miny) * ppm);
    if (u < 0 || v < 0 || u >= w || v >= h || zbuf.at<float>(v, u) >= p.z) continue;
    zbuf.at<float>(v, u) = p.z;
    const float shade = 0.45f + 0.55f * (p.z - minz) / zr;
    img.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<uint8_t>(p.b * shade),
                                        static_cast<uint8_t>(p.g * shade),
                                        static_cast<uint8_t>(p.r * shade));
  }
  return img;
}

cv::Mat renderPerspective(const std::vector<ColoredPoint>& pts, double cut_z, int width, int height,
                          const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          double fov_deg) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::Mat zbuf(height, width, CV_32F, cv::Scalar(std::numeric_limits<float>::max()));
  const Eigen::Vector3d fwd = (target - eye).normalized();
  Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ());
  if (right.norm() < 1e-6) right = Eigen::Vector3d::UnitX();
  right.normalize();
  const Eigen::Vector3d up = right.cross(fwd);
  const double f = 0.5 * width / std::tan(0.5 * fov_deg * M_PI / 180.0);
  for (const auto& p : pts) {
    if (p.z > cut_z || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - eye;
    const double zc = d.dot(fwd);
    if (zc < 0.1) continue;
    const int u = static_cast<int>(0.5 * width + f * d.dot(right) / zc);
    const int v = static_cast<int>(0.5 * height - f * d.dot(up) / zc);
    for (int dv = 0; dv < 2; ++dv) {
      for (int du = 0; du < 2; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= width || vv >= height) continue;
        if (zbuf.at<float>(vv, uu) <= zc) continue;
        zbuf.at<float>(vv, uu) = static_cast<float>(zc);
        const float shade = static_cast<float>(std::clamp(1.2 - zc / 60.0, 0.4, 1.0));
        img.at<cv::Vec3b>(vv, uu) = cv::Vec3b(static_cast<uint8_t>(p.b * shade),
                                              static_cast<uint8_t>(p.g * shade),
                                              static_cast<uint8_t>(p.r * shade));
      }
    }
  }
  return img;
}

}  // namespace scenario
}  // namespace coop_mapping
