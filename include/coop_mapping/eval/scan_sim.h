// Predicted model of a run's scan places (issue 19): the cloud a slave with a perfect pose
// would deliver at each place, from the simulated RoSi (sim::RosiScanner, half a turn), so
// that coop_sim's scan places can be measured with the same evaluator as the ROS run's fused
// cloud (model_eval --scan-poses). ROS-free.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "coop_mapping/sim/rosi_scanner.h"
#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace eval {

/// @brief World-frame points of one RoSi range image per base pose (x, y, theta of the
/// slave's base_link in the world), the scanner at `base_T_rosi` on the base. Returns with
/// no ray cast beyond `cfg.max_range`; misses are dropped.
std::vector<Eigen::Vector3f> simulatedScanCloud(const sim::World& world,
                                                const std::vector<sim::Pose2>& base_poses,
                                                const Eigen::Isometry3d& base_T_rosi,
                                                const sim::RosiConfig& cfg = {}, uint32_t seed = 1);

/// @brief Base poses from a file: coop_sim's JSON ("scans": [[x, y, theta, ...], ...]) or a
/// text file of "x y theta" / "x,y,theta" lines (# comments). False with *error on a missing
/// file, a malformed line or a non-finite value (the line is named).
bool loadScanPoses(const std::string& path, std::vector<sim::Pose2>* poses, std::string* error);

}  // namespace eval
}  // namespace coop_mapping
