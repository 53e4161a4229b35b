// The two simulation models of coop_sim (simulator.h) and what they share: the grid layout of
// the world with its ground truth for the coverage figure, the masters' start poses, the slave
// phase of the "steps" model. Internal to coop_strategy_sim (the CLI and the tests use
// simulator.h).
#pragma once

#include <string>
#include <vector>

#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/strategy.h"
#include "coop_mapping/sim/world.h"
#include "coop_mapping/strategy_sim/simulator.h"

namespace coop_mapping {
namespace strategy_sim {

/// The world on the simulator's grid (cfg.resolution, the world's extent) with its truth.
struct GroundTruth {
  exploration::GridParams grid;
  int width = 0, height = 0, cells = 0;
  std::vector<uint8_t> free;     ///< free floor (world.isFree at the cell centre)
  std::vector<uint8_t> blocked;  ///< no room for the robot's disc there
  /// Free cells within 0.6 m of a cell the robot can reach from master1's start: the cells
  /// the coverage figure counts.
  std::vector<uint8_t> reachable_free;
  size_t reachable_count = 0;
  exploration::Area area;                ///< bounds of reachable_free
  exploration::DistanceTransform reach;  ///< from master1's start on `blocked`
};

/// @brief The grid layout of `world` at cfg.resolution; false with *error when too small.
bool makeLayout(const sim::World& world, const SimConfig& cfg, exploration::GridParams* gp,
                std::string* error);

/// @brief The masters' start poses of the world file (free ones); false with *error.
bool worldStarts(const sim::World& world, int masters, std::vector<exploration::Pose2D>* starts,
                 std::string* error);

/// @brief Fills *truth for `starts[0]` and a robot of `robot_radius`; false with *error when
/// master1's start reaches no free space.
bool makeGroundTruth(const sim::World& world, const exploration::GridParams& gp,
                     const exploration::Pose2D& start, double robot_radius, GroundTruth* truth,
                     std::string* error);

/// @brief 5.4.3 "the robots start from opposite corners": master2's start moved to the far end
/// of the long axis (cfg.starts == "opposite" and two masters; else unchanged).
void applyOppositeStart(const sim::World& world, const SimConfig& cfg, const GroundTruth& truth,
                        std::vector<exploration::Pose2D>* starts);

/// @brief The discrete-event model of 5.4.1 (model "steps"), master phase + slave phase.
bool simulateSteps(const sim::World& world, const SimConfig& cfg, SimResult* out,
                   std::string* error);

/// @brief The slave phase (5.5) of the "steps" model on the masters' final maps.
bool runSlavePhase(const sim::World& world, const SimConfig& cfg,
                   const exploration::OccupancyGrid& layout,
                   const std::vector<const exploration::OccupancyGrid*>& maps,
                   const std::vector<exploration::Pose2D>& starts, double robot_radius,
                   SimResult* out, double* makespan, std::string* error);

/// @brief The time-stepped model of the robots' own classes (model "robots", robots_model.h).
bool simulateRobots(const sim::World& world, const SimConfig& cfg, SimResult* out,
                    std::string* error);

/// @brief The speed of robot `index` (masters first): cfg.speeds, else 0.2 m/s (Table 4.1).
double speedOf(const SimConfig& c, size_t index);

}  // namespace strategy_sim
}  // namespace coop_mapping
