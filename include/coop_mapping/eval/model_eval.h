// The independent evaluator (issues 17, 18, 19): figures of a run measured against the true
// floor plan only, never against the robots' own maps. ROS-free; used by the CLI model_eval,
// by scenario_monitor's summary.json and by `make eval-worlds` (doc/eval.md).
//
// Inputs: the world's floor plan (sim::World, unknown = solid), its wall height, the start
// poses, the landmark primitives; a run's outputs: the fused cloud and the robots' grids
// (map frame, placed in the world by the pose of the map frame = master1's start pose).
//
// Figures:
//  - reachable free area: true free cells covered by the master's footprint (a disc, Odete2
//    0.8 m diameter) at some centre position with clearance >= the radius that is
//    8-connected to a start's centre position;
//  - coverage of that area by robot grids (a cell counts when the robot grid classifies it
//    free; occupied and unknown do not), and overlap = sum of per-master explored / union - 1;
//  - wall_completeness: wall-face samples every 10 cm along every cell face between a solid
//    cell and a free cell within one footprint radius of the reachable area, at heights 0.1 m ..
//    min(2.0 m, wall height) every 10 cm; the fraction with a model point within 10 cm;
//  - model error: distance of every model point except floor and ceiling points to the true
//    surfaces (the boundary of the free volume = free cells x [0, wall height], landmark
//    primitives, door leaves), mean and 95th percentile;
//  - points per m^2 of wall: model points within 10 cm of a wall face / reachable wall area.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/fusion/grid.h"
#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace eval {

struct EvalParams {
  double footprint_radius = 0.4;  ///< m; Odete2's 0.8 m diameter
  double sample_spacing = 0.10;   ///< m, wall-face samples along the face and in height
  double sample_z_min = 0.10;     ///< m, lowest sample
  double sample_z_max = 2.0;      ///< m, highest sample (capped at the wall height)
  double match_radius = 0.10;     ///< m, a sample is covered by a model point this close
  /// Points within this height of the floor (z = 0) or of the ceiling (z = wall height)
  /// are floor / ceiling points: not part of the model error nor of the wall points.
  double floor_band = 0.05;
};

/// Model figures of one cloud.
struct ModelStats {
  size_t points = 0;            ///< finite input points
  size_t nonfinite_points = 0;  ///< NaN / inf points skipped
  size_t error_points = 0;      ///< points the model error counts (not floor / ceiling)
  double error_mean_m = 0.0;
  double error_p95_m = 0.0;
  double error_max_m = 0.0;
  size_t wall_samples = 0;
  size_t wall_samples_covered = 0;
  double wall_completeness = 0.0;  ///< covered / samples (0 when there is no sample)
  size_t wall_points = 0;          ///< points within match_radius of a wall face
  double wall_area_m2 = 0.0;       ///< reachable wall-face length x wall height
  double wall_points_per_m2 = 0.0;
  /// per wallSamples2d() entry: the fraction of its heights covered (empty without samples)
  std::vector<float> sample_covered_fraction;
};

/// Coverage of the reachable area by robot grids.
struct CoverageStats {
  size_t reachable_cells = 0;
  size_t explored_cells = 0;  ///< reachable cells some grid explored (exploredMask, union)
  double coverage = 0.0;      ///< explored / reachable
  /// The same with free grid cells only (an Occupied cell a wall passes through not counted).
  size_t explored_free_cells = 0;
  double coverage_free_only = 0.0;
  std::vector<size_t> per_grid;  ///< reachable cells each grid classifies free
  double overlap = 0.0;          ///< sum per_grid / union - 1 (0 with fewer than 2 grids)
};

/// @brief Composes two planar poses (a then b in a's frame).
sim::Pose2 compose(const sim::Pose2& a, const sim::Pose2& b);
/// @brief Inverse of a planar pose.
sim::Pose2 inverse(const sim::Pose2& a);

/// @brief The start poses of a world: every pose the world file lists plus master1, master2
/// and slave1..slave4 (the auto layout when the file says `starts: auto`).
std::vector<sim::Pose2> worldStarts(const sim::World& world);

/// @brief True free cells 4-connected to a start's cell (CV_8U, 1 = connected; the
/// scenario's `coverage_ratio` denominator: every free cell a laser can see from the
/// corridors, no footprint).
cv::Mat connectedFreeCells(const sim::FloorPlan& plan, const std::vector<sim::Pose2>& starts);

/// @brief sum of per-robot covered cells / union of covered cells - 1 (0 = no overlap;
/// 0 with fewer than two masks or an empty union). Masks are CV_8U of one size.
double overlapRatio(const std::vector<cv::Mat>& masks);

class ModelEvaluator {
 public:
  /// @brief Truth from a floor plan (plan.solid: 1 = solid), its wall height, the starts,
  /// and the landmarks (their primitives and door leaves are true surfaces too).
  /// Check valid() / error() afterwards.
  ModelEvaluator(const sim::FloorPlan& plan, double wall_height,
                 const std::vector<sim::Pose2>& starts,
                 const std::vector<sim::Landmark>& landmarks = {}, const EvalParams& params = {});
  /// @brief The same from a world (its plan, wall height, landmarks and worldStarts()).
  explicit ModelEvaluator(const sim::World& world, const EvalParams& params = {});
  ~ModelEvaluator();
  ModelEvaluator(ModelEvaluator&&) noexcept;
  ModelEvaluator& operator=(ModelEvaluator&&) noexcept;

  /// @brief False when the plan is empty, the wall height not positive or no start lies in
  /// the free space with room for the footprint; error() says which.
  bool valid() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  const EvalParams& params() const { return params_; }
  const sim::FloorPlan& plan() const { return plan_; }
  double wallHeight() const { return wall_height_; }

  /// @brief CV_8U on the plan (row iy = plan row): 1 = reachable free cell.
  const cv::Mat& reachable() const { return reachable_; }
  size_t reachableCells() const { return reachable_cells_; }
  double reachableAreaM2() const;
  /// @brief Length (m) of the sampled wall faces (solid next to the reachable area grown by
  /// one footprint radius through free cells).
  double wallFaceLengthM() const { return wall_length_; }
  /// @brief The 2D wall-face sample positions (world frame, on the face).
  const std::vector<Eigen::Vector2d>& wallSamples2d() const { return samples_; }
  /// @brief Sample heights (m).
  const std::vector<double>& sampleHeights() const { return heights_; }

  /// @brief Distance (m) of a world point to the true surfaces (free-volume boundary,
  /// landmark primitives, door leaves).
  double surfaceDistance(const Eigen::Vector3d& p) const;
  /// @brief Distance (m) of a world point to the nearest wall face (2D, ignoring z).
  double wallDistance2d(double x, double y) const;
  /// @brief True when a point at height z is a floor or ceiling point.
  bool isFloorOrCeiling(double z) const;

  /// @brief CV_8U on the plan: 1 = reachable cell whose centre the grid classifies free
  /// (0 <= value <= 20: map_server's free_thresh 0.196, as the saved grid.pgm reads) or, with
  /// `mixed_cells`, Occupied (>= 65) where a true wall passes through that grid cell's square
  /// (the grid's resolution cannot say more of the free part of it). `map_in_world` is the
  /// pose of the grid's frame in the world.
  cv::Mat exploredMask(const fusion::OccupancyGrid2D& grid, const sim::Pose2& map_in_world,
                       bool mixed_cells = true) const;
  /// @brief True when a solid plan cell (or the outside of the plan) lies in the grid-frame
  /// square [x0, x0 + size)^2 (sampled at half a plan cell, border excluded).
  bool cellHoldsSolid(double x0, double y0, double size, const sim::Pose2& map_in_world) const;

 private:
  /// 1 = free in the grid, 2 = Occupied where a wall passes (only with mixed_cells), 0 = not.
  cv::Mat exploredLabels(const fusion::OccupancyGrid2D& grid, const sim::Pose2& map_in_world,
                         bool mixed_cells) const;

 public:
  /// @brief Coverage of the reachable area by `grids` (union) and, when `per_master` is
  /// given, each master grid's share and the overlap between them. The union counts the
  /// cells of every grid of both lists.
  CoverageStats coverage(const std::vector<fusion::OccupancyGrid2D>& grids,
                         const std::vector<fusion::OccupancyGrid2D>& per_master,
                         const sim::Pose2& map_in_world) const;

  /// @brief Model figures of a cloud given in the world frame (NaN / inf points skipped
  /// and counted).
  ModelStats evaluateCloud(const std::vector<Eigen::Vector3f>& points_world) const;

 private:
  void build(const std::vector<sim::Pose2>& starts, const std::vector<sim::Landmark>& landmarks);
  // Steps of build(): the first bad input ("" when none); the nearest solid / free cell label
  // maps; the centre positions with room for the footprint (1); those connected to a start
  // (2), returning the number of starts used; the reachable area; the wall-face samples.
  std::string inputError() const;
  void buildLabelMaps(const cv::Mat& padded_free);
  cv::Mat centrePositions(const cv::Mat& padded_free) const;
  int seedCentres(const std::vector<sim::Pose2>& starts, cv::Mat* centres) const;
  void buildReachable(const cv::Mat& centres);
  void sampleWallFaces();
  // Nearest cell (x, y) of the other class (solid for a free cell, free for a solid cell)
  // from the label maps, refined over the 3x3 neighbourhood: exact point-to-square distance.
  double distanceToClass(double x, double y, bool to_solid) const;

  sim::FloorPlan plan_;
  double wall_height_ = 2.5;
  EvalParams params_;
  std::string error_;
  cv::Mat free_;       ///< CV_8U 1 = free
  cv::Mat reachable_;  ///< CV_8U 1 = reachable free
  size_t reachable_cells_ = 0;
  double wall_length_ = 0.0;
  cv::Mat label_solid_, label_free_;  ///< CV_32S nearest solid / free cell labels
  std::vector<cv::Point> solid_of_label_, free_of_label_;
  std::vector<sim::Primitive> prims_;
  std::vector<std::array<Eigen::Vector3d, 4>> leaves_;  ///< door leaves (true surfaces)
  std::vector<Eigen::Vector2d> samples_;
  std::vector<double> heights_;
};

/// A landmark of a robot's map in the world frame, by family.
struct MappedLandmark {
  enum Family { DOOR, EXTINGUISHER, OTHER };
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Family family = OTHER;
};

struct LandmarkMatch {
  size_t true_landmarks = 0;  ///< true doors and extinguishers (distractors not counted)
  size_t matched = 0;
  double rmse_m = 0.0;  ///< over the matched ones
};

/// @brief True landmarks (not distractors) matched by a mapped one of the same family
/// within `radius` of a reference point (the face centre, its corners, the base point at
/// half height: the features pipeline maps doors by centre or by corner).
LandmarkMatch matchLandmarks(const std::vector<sim::Landmark>& truth,
                             const std::vector<MappedLandmark>& mapped, double radius = 0.5);

/// @brief CV_8U on the plan: true free cells a planar laser of `range` sees from the path
/// (positions 0.5 m apart, 180 rays each, ray cast on the true plan): the per-master
/// coverage by ray casting of the scenario's overlap_ratio.
cv::Mat rayCastCoverage(const sim::World& world, const std::vector<Eigen::Vector2d>& path_world,
                        double range);

}  // namespace eval
}  // namespace coop_mapping
