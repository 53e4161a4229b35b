// Occupancy grid of thesis 4.2.1 (Yamauchi's frontier-based exploration): every cell holds the
// log-odds of occupancy relative to the prior, so a cell never touched by a sensor reading is
// exactly at the prior. Cells are classified by the prior threshold:
//   Open     : P(occ) <  prior   (log-odds < 0)
//   Unknown  : P(occ) == prior   (log-odds == 0)
//   Occupied : P(occ) >  prior   (log-odds > 0)
// Scans are inserted by ray casting (Bresenham) from the sensor pose: cells the beam crossed
// become more likely free, the end cell of a beam that hit something more likely occupied.
// ROS-free; conversion to nav_msgs/OccupancyGrid lives in the ROS glue (toInt8()).
#pragma once

#include <cstdint>
#include <vector>

#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace exploration {

enum class CellClass : uint8_t { OPEN = 0, UNKNOWN = 1, OCCUPIED = 2 };

/// Sensor model and layout of a grid.
struct GridParams {
  int width = 200;               ///< cells along x
  int height = 200;              ///< cells along y
  double resolution = 0.20;      ///< cell size in metres (Table 4.1: 0.20 m)
  double origin_x = -20.0;       ///< world x of the lower-left corner of cell (0,0)
  double origin_y = -20.0;       ///< world y of the lower-left corner of cell (0,0)
  double prior = 0.5;            ///< prior probability of occupancy
  float log_odds_hit = 0.85f;    ///< increment for the end cell of a beam that hit (p ~ 0.70)
  float log_odds_miss = -0.41f;  ///< increment for a cell a beam crossed (p ~ 0.40)
  float log_odds_min = -2.0f;    ///< clamping keeps the map able to change
  float log_odds_max = 3.5f;
};

class OccupancyGrid {
 public:
  OccupancyGrid() : OccupancyGrid(GridParams{}) {}
  explicit OccupancyGrid(const GridParams& params);

  const GridParams& params() const { return params_; }
  int width() const { return params_.width; }
  int height() const { return params_.height; }
  double resolution() const { return params_.resolution; }
  size_t size() const { return log_odds_.size(); }

  bool inBounds(int x, int y) const {
    return x >= 0 && y >= 0 && x < params_.width && y < params_.height;
  }
  bool inBounds(const Cell& c) const { return inBounds(c.x, c.y); }
  int index(int x, int y) const { return y * params_.width + x; }
  Cell cellOf(int index) const { return Cell{index % params_.width, index / params_.width}; }
  /// @brief Cell containing world point p (may be out of bounds; check inBounds()).
  Cell worldToCell(const Point2D& p) const;
  /// @brief World coordinates of a cell's centre.
  Point2D cellToWorld(const Cell& c) const;

  /// @brief Log-odds relative to the prior (0 = never observed).
  float logOdds(int x, int y) const { return log_odds_[index(x, y)]; }
  const std::vector<float>& logOdds() const { return log_odds_; }
  void setLogOdds(int x, int y, float l) { log_odds_[index(x, y)] = l; }
  /// @brief Occupancy probability of a cell.
  double probability(int x, int y) const;
  /// @brief Open / Unknown / Occupied by the prior threshold (4.2.1).
  CellClass classify(int x, int y) const { return classOf(log_odds_[index(x, y)]); }
  static CellClass classOf(float l) {
    return l < 0.0f ? CellClass::OPEN : (l > 0.0f ? CellClass::OCCUPIED : CellClass::UNKNOWN);
  }
  /// @brief All cells' classes, row-major.
  std::vector<CellClass> classes() const;

  /// @brief Inserts one beam from sensor origin `from` to `to`: every cell the segment crosses
  /// gets a miss, the end cell a hit when `hit` (otherwise a miss too). Returns cells touched.
  int insertRay(const Point2D& from, const Point2D& to, bool hit);
  /// @brief Inserts a planar scan taken from `sensor_pose` (the laser frame's pose in the grid
  /// frame). Beams with NaN / range < range_min are skipped; beams at or beyond range_max
  /// (or +inf) clear free space up to `free_range` (default range_max) without a hit. Cells hit
  /// by a beam are not cleared by the scan's other beams. Returns the number of beams used.
  int insertScan(const Pose2D& sensor_pose, const LaserScan2D& scan, double free_range = -1.0);
  /// @brief Reconstructs a received edge map (map ID 0, thesis 5.2.1): rays from the scanning
  /// position to every obstacle edge point (hit) and to every free ray end (no hit).
  void insertEdgeMap(const Point2D& scan_position, const std::vector<Point2D>& obstacles,
                     const std::vector<Point2D>& free_ends);

  /// @brief The robot's own footprint is free space: one miss for every cell within `radius`
  /// of `center` (the laser never sees the cells under and behind itself).
  void clearDisc(const Point2D& center, double radius);
  /// @brief The floor a robot's body covered while it drove from `a` to `b` (a capsule of
  /// `radius` around the segment) holds no obstacle: every Occupied cell there is set to one
  /// miss (Open, weakly: a real obstacle seen again is Occupied after one hit). Unknown and Open
  /// cells stay as they are. Beyond the thesis: removes the "ghosts" a moving robot's body
  /// leaves in the other robots' grids (seen by their lasers or in their edge maps), which can
  /// close a corridor in the distance transform until someone looks there again.
  /// Cells within `keep_radius` of `b` (where the robot stands now: its body is an obstacle
  /// there) are left alone. Returns the number of cells changed.
  int clearTrail(const Point2D& a, const Point2D& b, double radius, double keep_radius = 0.0);

  /// @brief Grows the grid so that the box [lo, hi] (world metres) lies inside it, keeping every
  /// cell's value: the grid is extended on the sides that need it by whole `chunk`s (metres,
  /// so that growth is rare), never beyond `max_extent` metres per side (bounded memory: a side
  /// that would pass it grows only up to it, and `clipped` says so). Beyond the thesis (Table
  /// 4.1 has a fixed grid): the robots do not know the building's size. Cells keep their world
  /// position; their indices move by (shift_x, shift_y).
  struct Growth {
    bool grew = false;
    bool clipped = false;
    int shift_x = 0;  ///< new cell x = old cell x + shift_x
    int shift_y = 0;
  };
  Growth growToContain(const Point2D& lo, const Point2D& hi, double chunk, double max_extent);
  /// @brief nav_msgs/OccupancyGrid encoding: -1 unknown, else round(100 * P(occ)).
  std::vector<int8_t> toInt8() const;
  /// @brief Builds a grid from nav_msgs/OccupancyGrid data (-1 unknown, 0..100); values equal
  /// to round(100 * prior) stay unknown. Returns false if data.size() != width*height.
  bool fromInt8(const std::vector<int8_t>& data);
  /// @brief Fuses another grid of identical layout by adding its log-odds (clamped).
  bool fuse(const OccupancyGrid& other);

  /// @brief Fraction of the `reference` open cells (a ground-truth free mask, same layout)
  /// that this grid classifies Open. Evaluation only.
  double exploredFraction(const std::vector<uint8_t>& reference_free) const;
  /// @brief Number of cells in each class.
  size_t count(CellClass c) const;

 private:
  struct Beam {
    Point2D end;
    bool hit;
  };
  void update(int idx, float delta);
  int castRay(const Point2D& from, const Point2D& to, bool hit, bool skip_marked);
  void insertBeams(const Point2D& origin);
  GridParams params_;
  std::vector<float> log_odds_;
  std::vector<uint8_t> mark_;  ///< scratch: hit cells of the scan being inserted
  std::vector<Beam> ends_;     ///< scratch: beam ends of the scan being inserted
};

/// Edge map of one scanning position (map ID 0, thesis 5.2.1/4.3.2): the local map sent as
/// obstacle edges plus free ray ends, reconstructed by the receiver with insertEdgeMap().
struct EdgeMapData {
  Pose2D scan_pose;
  double sensor_range = 8.0;
  std::vector<Point2D> obstacles;
  std::vector<Point2D> free_ends;
};

/// @brief Builds (or extends) an edge map from a scan taken at `sensor_pose`: hit points are
/// de-duplicated to one per grid cell of size `resolution`; misses give free ends at range_max.
void appendScanToEdgeMap(const Pose2D& sensor_pose, const LaserScan2D& scan, double resolution,
                         EdgeMapData* edge_map);

}  // namespace exploration
}  // namespace coop_mapping
