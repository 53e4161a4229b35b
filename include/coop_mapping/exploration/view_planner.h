// View planning: where the slaves take their RoSi scans so that the 3D model covers the walls
// the masters have mapped (thesis 4.3.3: the slaves "collect a 3D map of a certain place of
// interest"; 1.2 / 7.3: the product is the 3D model of the building). The thesis does not say
// how the places are chosen (its masters stop and hand out the places they stood at); we
// choose them as a set cover of the wall cells of the master's occupancy grid (4.2.1):
//
//   walls      Occupied cells with an Open 4-neighbour (the faces the free space sees).
//   candidates Open cells on a lattice of `candidate_spacing` with at least `min_clearance` to
//              every Occupied cell (traversabilityMask() with that radius) and reachable from
//              the given seeds (the slaves / the master) by the distance transform (eq. 4.1)
//              through cells `reach_clearance` (the slaves' inflation) from every obstacle.
//   view       The RoSi (6.5.1, doc/rosi.md) is an LMS200 rotating about its forward optical
//              axis: it sees a cone of half angle `half_cone` (50 deg) about the heading. A
//              wall column at horizontal distance d and bearing phi off the heading is inside
//              the cone at height offset dz from the scanner iff
//                   d cos(phi) / sqrt(d^2 + dz^2) >= cos(half_cone),
//              i.e. up to |dz| <= d sqrt(cos^2 phi / cos^2 half_cone - 1). A wall cell counts
//              as seen when that band covers `min_height_fraction` of the wall band
//              [wall_z_min, wall_z_max] (relative to `sensor_height`), it is within
//              [min_range, range], the first Occupied cell on the ray from the place (ray
//              casting on the grid; Unknown cells stop the ray: nothing is known behind them),
//              and the line of sight meets the wall's normal (from the Open cells around it)
//              at most at `max_incidence`.
//   cover      Greedy (lazy) weighted set cover over (candidate, heading) pairs: the pair that
//              sees the most wall cells not yet covered by an existing scan (done or planned,
//              own or the peer master's) or an already chosen pair, plus `landmark_bonus` for
//              every mapped landmark (places of interest, 4.3 / 5.1) 2-8 m inside its cone in
//              line of sight that no scan faces yet, until the gain falls below
//              max(min_new_cells, min_new_fraction * wall cells) or `max_scans` are chosen
//              (an unsettled pair, whose cone looks into Unknown space, needs
//              `min_new_cells_unsettled`). Greedy set cover is within ln(n) + 1 of the optimum.
// Re-planning with a grown grid keeps every existing scan (their cover is recomputed on the
// new grid) and adds scans only for the walls nobody covers: the plan grows incrementally.
// ROS-free; the master exploration loop uses it through exploration/master_scan_planning.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace exploration {

struct ViewPlannerParams {
  double range = 7.0;      ///< planning range, m (LMS200: 8 m; a margin for the pose)
  double min_range = 0.5;  ///< m: closer walls are not counted
  double half_cone = 50.0 * M_PI / 180.0;  ///< RoSi cone half angle (100 deg cone, 6.5.1)
  double sensor_height = 0.95;             ///< RoSi centre above the floor, m (odete2_slave.urdf)
  double wall_z_min = 0.1;                 ///< wall band to be seen, m above the floor
  double wall_z_max = 2.0;
  double min_height_fraction = 0.75;           ///< of the wall band inside the cone
  double max_incidence = 75.0 * M_PI / 180.0;  ///< line of sight vs. wall normal, rad
  double candidate_spacing = 1.0;              ///< m between candidate places
  int headings = 12;                           ///< headings tried per place (evenly spaced)
  double min_clearance = 0.45;                 ///< m from the place to every Occupied cell
  /// m: the places are reachable from the seeds through cells this far from every Occupied
  /// cell (the slaves' own inflation, slave_agent robot_radius; < 0: min_clearance). A door
  /// narrower than 2 x min_clearance does not hide the room behind it.
  double reach_clearance = -1.0;
  int min_new_cells = 25;         ///< a new scan must add at least this many wall cells ...
  double min_new_fraction = 0.0;  ///< ... and this fraction of all wall cells
  int max_scans = 40;             ///< new scans of one plan() call at most
  /// A (place, heading) whose cone still looks into Unknown space (more than
  /// `unsettled_fraction` of its rays within range end in Unknown cells) is unsettled: the
  /// walls there are not known yet, and a scan planned now sees fewer of them than one
  /// planned once they are. Such a scan must add at least this many wall cells (0 = off; the
  /// master sets it while it explores).
  int min_new_cells_unsettled = 0;
  double unsettled_fraction = 0.1;
  double landmark_bonus = 20.0;     ///< gain (wall cells) for facing an unfaced landmark
  double landmark_min_range = 2.0;  ///< Alg. 6.4 window for the features in a range image
  double landmark_max_range = 8.0;
};

/// @brief Empty when `p` is usable, else the reason (one line).
std::string validateViewPlannerParams(const ViewPlannerParams& p);

/// A scan that exists already (done, or planned by us or the peer master).
struct ExistingScan {
  Pose2D pose;  ///< place and heading (theta) in the grid frame
  bool done = false;
};

/// A scan chosen by plan().
struct PlannedScan {
  Pose2D pose;         ///< place (cell centre) and heading
  int new_cells = 0;   ///< wall cells it adds to the cover
  int seen_cells = 0;  ///< wall cells in its cone that no existing scan covers
  int landmarks = 0;   ///< unfaced landmarks it faces (bonus)
};

struct ViewPlanResult {
  bool ok = false;
  std::string error;               ///< one line when !ok
  std::vector<PlannedScan> scans;  ///< new scans, in the order the greedy chose them
  /// Per ExistingScan (same order): the wall cells it sees that no done scan covers. A planned
  /// scan with fewer than the minimum gain here is redundant (the caller may skip it).
  std::vector<int> existing_remaining;
  int wall_cells = 0;      ///< wall cells of the grid
  int covered_before = 0;  ///< covered by the existing scans
  int covered_after = 0;   ///< ... plus the new ones
  int candidates = 0;      ///< reachable candidate places (with clearance)
};

class ViewPlanner {
 public:
  explicit ViewPlanner(const ViewPlannerParams& params = {});
  const ViewPlannerParams& params() const { return params_; }

  /// @brief Chooses new scans (see the file comment). `reach_from`: cells the slaves start
  /// from (world points; empty = every place with clearance counts as reachable).
  ViewPlanResult plan(const OccupancyGrid& grid, const std::vector<Point2D>& reach_from,
                      const std::vector<ExistingScan>& existing,
                      const std::vector<Landmark2D>& landmarks = {}) const;

  /// @brief Wall cells (grid indices, sorted) a scan from `pose` sees.
  std::vector<int> visibleWalls(const OccupancyGrid& grid, const Pose2D& pose) const;

  /// @brief The least number of wall cells a new scan must add on a grid with `wall_cells`.
  int minGain(int wall_cells) const;

 private:
  struct Seen {
    int cell;       ///< grid index
    float bearing;  ///< world bearing from the place
    float max_off;  ///< largest |heading - bearing| at which the cell counts
  };
  struct Context;
  // Wall cells seen from c; with `unknown`, the bearings of the rays that end in Unknown
  // cells within range.
  void castFrom(const Context& ctx, const Cell& c, std::vector<Seen>* out,
                std::vector<float>* unknown = nullptr) const;
  int raysPerCast(const OccupancyGrid& grid) const;
  double maxOffHeading(double d) const;
  // Steps of plan() (view_planner.cpp).
  bool faces(const Context& ctx, const Point2D& from, double theta, const Landmark2D& lm) const;
  void coverExisting(Context& ctx, const std::vector<ExistingScan>& existing,
                     ViewPlanResult* res) const;
  std::vector<uint8_t> reachableFrom(const OccupancyGrid& grid, const std::vector<uint8_t>& mask,
                                     const std::vector<Point2D>& reach_from) const;
  void collectCandidates(Context& ctx, const std::vector<uint8_t>& mask,
                         const std::vector<uint8_t>& reachable, ViewPlanResult* res) const;
  int cellsGain(const Context& ctx, size_t ci, int k) const;
  int landmarkCount(const Context& ctx, size_t ci, int k) const;
  void chooseScans(Context& ctx, ViewPlanResult* res) const;

  ViewPlannerParams params_;
  double band_half_ = 0.0;  ///< half height of the band about the scanner needed (see .cpp)
};

}  // namespace exploration
}  // namespace coop_mapping
