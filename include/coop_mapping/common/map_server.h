// The one loader of map_server-format maps (a YAML with image, resolution, origin, negate,
// occupied_thresh, free_thresh) every domain uses: the simulator's floor plans, map fusion's
// truth and saved grids, the SLAM loop simulation (ROS-free: yaml-cpp + OpenCV).
//
// map_server semantics (trinary): a pixel's occupancy p = (255 - v) / 255 (negate: v / 255),
// v the grey value (colour channels averaged, alpha ignored, 16-bit scaled to 8); p >
// occupied_thresh is occupied, p < free_thresh free, anything between unknown.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace coop_mapping {

struct MapServerMap {
  enum Cell : int8_t { kUnknown = -1, kFree = 0, kOccupied = 100 };
  double resolution = 0.0;                           ///< m per cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< map position of cell (0, 0)'s corner
  int width = 0, height = 0;                         ///< cells
  double occupied_thresh = 0.65, free_thresh = 0.196;
  bool negate = false;
  std::string image_path;  ///< the image, resolved against the YAML's folder
  /// Row-major, row 0 = the image's bottom row (map y up): kFree, kOccupied or kUnknown.
  std::vector<int8_t> cells;

  int8_t at(int x, int y) const { return cells[static_cast<size_t>(y) * width + x]; }
};

/// @brief Loads a map_server YAML. On error returns false and *error says
/// "<yaml>: <field>: <what>" (missing or non-numeric field, resolution outside (0, 10] m,
/// origin not 2-3 numbers or rotated, thresholds outside 0 <= free < occupied <= 1, negate not
/// 0/1, image missing or undecodable).
bool loadMapServer(const std::string& yaml_path, MapServerMap* map, std::string* error);
/// @brief The same from an already parsed YAML root (a world file that is its own map).
bool loadMapServer(const std::string& yaml_path, const YAML::Node& root, MapServerMap* map,
                   std::string* error);

}  // namespace coop_mapping
