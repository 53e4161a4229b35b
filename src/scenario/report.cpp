#include "coop_mapping/scenario/report.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace coop_mapping {
namespace scenario {

bool Grid2D::cellOf(double x, double y, int* cx, int* cy) const {
  *cx = static_cast<int>(std::floor((x - origin_x) / resolution));
  *cy = static_cast<int>(std::floor((y - origin_y) / resolution));
  return inside(*cx, *cy);
}

TaskTally tallyTasks(const std::set<TaskKey>& all, const std::set<TaskKey>& scanned) {
  TaskTally t;
  t.total = all.size();
  for (const auto& k : all) {
    const int done = static_cast<int>(scanned.count(k));
    t.done += done;
    auto& e = t.per_master[k.first];
    ++e.first;
    e.second += done;
  }
  return t;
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

}  // namespace scenario
}  // namespace coop_mapping
