// Seeded simulation of a master driving once around the corridor loop of the
// computer_center_60x20 world (thesis 7.3/7.4): differential-drive motion with wheel-speed
// noise (eq. A.4, A.8), and range/bearing/elevation observations (corrected eq. A.11) of 3D
// point landmarks along the corridor walls, with field of view, range limit and occlusion by
// the walls. Used by the gtests (consistency), the benchmark, the rostest publisher and
// `ekf_offline --simulate`. ROS-free.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "coop_mapping/slam/ekf_slam.h"

namespace coop_mapping {
namespace slam {

struct LoopSimConfig {
  uint32_t seed = 1;
  // World: outer rectangle length x width (lower-left corner at origin) with a central block;
  // corridors corridor_width wide. computer_center_60x20: origin (3, 3), 54 x 14, 2.5 m.
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double length = 60.0;
  double width = 20.0;
  double corridor_width = 2.5;
  double landmark_spacing = 2.5;  ///< mean spacing of generated landmarks along each wall
  /// With given landmarks (e.g. a world's doors): also generate wall point features (class
  /// POINT, Sojka corners of 6.4.3) at landmark_spacing.
  bool add_point_features = false;
  // Motion
  double speed = 0.5;       ///< m/s along the corridors
  double turn_rate = 0.5;   ///< rad/s, turning in place at the corners
  double odom_rate = 20.0;  ///< Hz
  double obs_rate = 5.0;    ///< Hz (stereo landmark frames)
  double wheel_distance = 0.50;
  double sigma_v = 0.002;  ///< wheel speed noise, eq. A.8
  // Sensor (stereo_left_optical mount of odete2_master.urdf by default)
  Eigen::Vector3d sensor_offset = Eigen::Vector3d(0.20, 0.06, 1.10);
  double sigma_range = 0.02;
  double sigma_bearing = 0.001;  ///< ~0.5 px of the Bumblebee's 640 px / 66 deg
  double sigma_elevation = 0.001;
  double max_range = 8.0;
  double max_bearing = 0.57;  ///< half the Bumblebee's 66 deg field of view (Table B.1)
  double max_elevation = 0.4;
  bool with_ids = false;  ///< observations carry the true landmark id
  /// Start pose (world frame); default: 5 m along the lower corridor, heading +x. When it is
  /// outside the loop (e.g. a start hall), the robot first drives to the nearest corridor.
  bool has_start = false;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
};

struct SimStep {
  double t = 0;                       ///< seconds since start
  Eigen::Vector3d true_pose;          ///< in the map (= world) frame
  Eigen::Vector3d odom_pose;          ///< integrated measured odometry (odom frame = start)
  double ds = 0, dtheta = 0, dt = 0;  ///< measured increment since the previous step
  bool has_frame = false;             ///< a landmark frame was taken at this step
  std::vector<Observation> observations;
  std::vector<uint32_t> true_ids;  ///< truth id of each observation
};

class LoopSimulation {
 public:
  /// @brief Builds the world; landmarks are generated from the seed unless given.
  explicit LoopSimulation(const LoopSimConfig& config,
                          const std::vector<MapLandmark>& landmarks = {});

  /// @brief Runs the loop once: steps[0] is the start (no motion).
  std::vector<SimStep> run() const;

  const std::vector<MapLandmark>& landmarks() const { return landmarks_; }
  Eigen::Vector3d startPose() const;
  const LoopSimConfig& config() const { return config_; }

  /// @brief Uses a map_server floor plan (YAML + PGM/PNG; unknown counts as solid) for the
  /// occlusion test instead of the rectangle walls. False with *error naming the file.
  bool setFloorPlan(const std::string& map_yaml, std::string* error);

  /// @brief True when the straight segment a-b (xy) crosses no wall.
  bool lineOfSight(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;

 private:
  LoopSimConfig config_;
  std::vector<MapLandmark> landmarks_;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> walls_;
  // Floor plan (row 0 = lowest y), 1 = solid.
  std::vector<uint8_t> grid_;
  int grid_w_ = 0, grid_h_ = 0;
  double grid_res_ = 0;
  Eigen::Vector2d grid_origin_ = Eigen::Vector2d::Zero();
};

/// @brief Doors and fire extinguishers of a world YAML (config/worlds/*.world.yaml) as point
/// landmarks (door: centre of the leaf at door_z, plus its two top corners as DOOR_CORNER when
/// door_corners; extinguisher: its centre), ids 1..n in file order; distractors skipped; the
/// start pose of `robot` when given. False with *error naming the file.
bool loadWorldLandmarks(const std::string& path, const std::string& robot,
                        std::vector<MapLandmark>* landmarks, Eigen::Vector3d* start,
                        std::string* error, double door_z = 1.0, bool door_corners = true);

/// Landmark / pose accuracy of an estimated map against ground truth.
struct MapErrors {
  double landmark_rmse = 0;   ///< RMS 3D error of matched landmarks (m)
  size_t matched = 0;         ///< estimated landmarks matched to a true one
  size_t unmatched = 0;       ///< estimated landmarks with no true one within max_dist
  size_t duplicates = 0;      ///< true landmarks matched by more than one estimate
  double mean_trace_cov = 0;  ///< mean trace of the matched landmarks' covariance (m^2)
};

/// @brief Matches estimates to truth (by id when use_ids, else nearest of the same class
/// within max_dist) and returns the errors.
MapErrors compareMaps(const std::vector<MapLandmark>& estimate,
                      const std::vector<MapLandmark>& truth, bool use_ids, double max_dist = 0.5);

}  // namespace slam
}  // namespace coop_mapping
