// ROS-free pieces of the scenario report (issue 10): the figures of summary.json and the
// exploration picture, exploration.png (model_top.png, model_perspective.png: model_pictures.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace coop_mapping {
namespace scenario {

/// A 2D occupancy grid in the nav_msgs convention (-1 unknown, 0 free .. 100 occupied).
struct Grid2D {
  int width = 0;
  int height = 0;
  double resolution = 0.05;
  double origin_x = 0.0;  ///< world x of cell (0, 0)'s corner
  double origin_y = 0.0;
  std::vector<int8_t> data;  ///< row-major, row 0 at origin_y

  bool valid() const { return width > 0 && height > 0 && data.size() == size_t(width) * height; }
  int8_t at(int cx, int cy) const { return data[size_t(cy) * width + cx]; }
  bool inside(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width && cy < height; }
  /// @brief Cell of a world point; false when outside.
  bool cellOf(double x, double y, int* cx, int* cy) const;
};

struct Track {
  std::string robot;
  bool master = true;
  std::vector<Eigen::Vector2d> path;
};

struct MapLandmark {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  int landmark_class = 0;  ///< LandmarkObservation.CLASS_*
};

struct ColoredPoint {
  float x = 0, y = 0, z = 0;
  uint8_t r = 200, g = 200, b = 200;
};

/// @brief Length of a polyline (m).
double pathLength(const std::vector<Eigen::Vector2d>& path);

/// @brief Explored free cells / ground-truth free cells. `truth_free(x, y)` tells whether
/// the world point is free in the ground truth; only ground-truth free cells are counted.
template <typename TruthFree>
double coverageRatio(const Grid2D& explored, TruthFree truth_free, double free_threshold = 50);

/// A task's identity: its owner master and id.
using TaskKey = std::pair<std::string, uint32_t>;

/// Tasks of a run: all, scanned, and per owner master (total, scanned).
struct TaskTally {
  size_t total = 0;
  size_t done = 0;
  std::map<std::string, std::pair<int, int>> per_master;
};

/// @brief Counts the tasks of `all` and those of them in `scanned`, in total and per owner
/// master (a scanned task that is in no task list does not count).
TaskTally tallyTasks(const std::set<TaskKey>& all, const std::set<TaskKey>& scanned);

/// @brief sum of per-robot covered cells / union of covered cells - 1 (0 = no overlap).
double overlapRatio(const std::vector<std::vector<uint8_t>>& per_robot_masks);

/// @brief exploration.png: the grid (grey unknown, white free, black occupied), trajectories
/// per robot (masters solid, slaves dashed colours), landmarks, scan places, frontiers.
cv::Mat renderExploration(const Grid2D& grid, const std::vector<Track>& tracks,
                          const std::vector<MapLandmark>& landmarks,
                          const std::vector<Eigen::Vector2d>& scan_places,
                          const std::vector<Eigen::Vector2d>& frontiers, int pixels_per_cell = 2);

template <typename TruthFree>
double coverageRatio(const Grid2D& explored, TruthFree truth_free, double free_threshold) {
  if (!explored.valid()) return 0.0;
  size_t truth = 0, seen = 0;
  for (int cy = 0; cy < explored.height; ++cy) {
    for (int cx = 0; cx < explored.width; ++cx) {
      const double x = explored.origin_x + (cx + 0.5) * explored.resolution;
      const double y = explored.origin_y + (cy + 0.5) * explored.resolution;
      if (!truth_free(x, y)) continue;
      ++truth;
      const int8_t v = explored.at(cx, cy);
      if (v >= 0 && v < free_threshold) ++seen;
    }
  }
  return truth == 0 ? 0.0 : double(seen) / double(truth);
}

}  // namespace scenario
}  // namespace coop_mapping
