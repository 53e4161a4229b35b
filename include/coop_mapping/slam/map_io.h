// Feature-based map files (YAML via yaml-cpp), shared by the ekf_slam node (save_map /
// load_map), the ekf_offline CLI and slaves that localize against a master's map.
//
//   frame_id: map
//   landmarks:
//     - {id: 1, class: 1, position: [x, y, z], covariance: [9 values, row-major],
//        times_observed: 12}
#pragma once

#include <string>
#include <vector>

#include "coop_mapping/slam/ekf_slam.h"

namespace coop_mapping {
namespace slam {

/// @brief Writes the map to `path`; false with *error on failure (names the file).
bool saveMapYaml(const std::string& path, const std::vector<MapLandmark>& map,
                 const std::string& frame_id, std::string* error);

/// @brief Reads a map written by saveMapYaml; false with *error naming the file and field.
bool loadMapYaml(const std::string& path, std::vector<MapLandmark>* map, std::string* frame_id,
                 std::string* error);

}  // namespace slam
}  // namespace coop_mapping
