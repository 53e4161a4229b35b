// Cooperative master strategies of thesis 5.4, ROS-free so that the master_explorer node and
// the strategy simulator run the same code. Each robot owns one strategy instance (the masters
// decide independently, 5.4.4 "strongly coordinated distributed"); what one robot must tell the
// other (sub-area reservations, finished sub-areas, extracted features) comes out of decide()
// as StrategyEvents, which the caller delivers to the other robots' onEvent() (in the node:
// through the coordinator, see doc/exploration.md for the encoding).
//
//   frontier  (5.4.1): every robot applies the prospect function (eq. 4.7) on all frontier
//             regions; the others' acknowledged targets exclude regions via E^cor (eq. 4.4).
//   subareas  (5.4.2): the area is split into n strips along its longer axis; a robot reserves
//             one strip by message, explores only the frontiers inside it, and when the strip has
//             no frontier left it announces it finished and reserves the cheapest free strip
//             (navigation cost from its distance transform), so the faster robot ends up
//             exploring more strips and helps the slower one. With no free strip left, it helps
//             with whatever frontiers are not in a strip reserved by another robot.
//   dynamic   (5.4.3): two robots starting from opposite ends share the area along its longer
//             axis at a split line. On every event (a feature extracted or a robot's part
//             finished) the split is moved so that both remaining times are equal:
//               s = p_A + (p_B - p_A) * tpm_B / (tpm_A + tpm_B),
//             p = how far each robot got along the axis, tpm = time per metre of a robot =
//             1 / speed + t_task * features_found / progress (criteria 1 and 2 of 5.4.3: the
//             robots' positions and the other's last extracted features). A robot explores only
//             the frontiers on its side of the split.
// Frontier regions that lie outside the configured area belong to the nearest strip / side.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/frontier.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/prospect.h"
#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace exploration {

/// Axis-aligned area to explore (world frame, metres).
struct Area {
  double min_x = 0.0, min_y = 0.0, max_x = 0.0, max_y = 0.0;
  bool valid() const { return max_x > min_x && max_y > min_y; }
  bool contains(const Point2D& p) const {
    return p.x >= min_x && p.x <= max_x && p.y >= min_y && p.y <= max_y;
  }
  Point2D center() const { return Point2D{0.5 * (min_x + max_x), 0.5 * (min_y + max_y)}; }
  /// @brief 0 = x is the longer axis, 1 = y.
  int longAxis() const { return (max_x - min_x) >= (max_y - min_y) ? 0 : 1; }
};

/// What a robot knows about a team member (itself included).
struct TeamMember {
  std::string name;
  Pose2D pose;
  double speed = 0.2;  ///< nominal speed (m/s), Table 4.1
  bool up = true;
};

enum class StrategyEventType {
  SUBAREA_RESERVED = 0,   ///< robot reserved sub-area `subarea` (subareas strategy)
  SUBAREA_FINISHED = 1,   ///< robot finished sub-area `subarea` / its part (subareas, dynamic)
  FEATURE_EXTRACTED = 2,  ///< robot extracted a natural feature at `position` (dynamic)
  ROBOT_DOWN = 3,         ///< the coordinator declared `robot` down (3.2): release its share
};

struct StrategyEvent {
  StrategyEventType type = StrategyEventType::FEATURE_EXTRACTED;
  std::string robot;
  Point2D position;  ///< where the robot was (or the feature) when the event happened
  int subarea = -1;
  double time = 0.0;  ///< seconds (sim time)
};

struct StrategyParams {
  std::string name = "frontier";  ///< frontier | subareas | dynamic
  Area area;         ///< area to share out; invalid: the bounding box of the cells seen so far
  int subareas = 4;  ///< n of 5.4.2 (strips along the longer axis)
  /// Rows of sub-areas along the shorter axis: 1 = the thesis' n strips (default); k > 1 = an
  /// n x k layout; 0 = automatic, as many rows as make the cells closest to square. A strip
  /// across a ring-shaped building holds two corridors far apart by path (both sides of the
  /// ring), which makes the reserving robot drive round the ring for every strip; rows keep
  /// each sub-area on one corridor (the thesis does not fix the shape of its n sub-areas).
  int subarea_rows = 1;
  double t_task = 10.0;  ///< seconds per feature extraction (5.4.1 case 2, 5.4.3)
  ProspectParams prospect;
};

/// One decision step of one robot.
struct StrategyInput {
  std::string self;
  double time = 0.0;
  Pose2D pose;
  const OccupancyGrid* grid = nullptr;
  const DistanceTransform* dt = nullptr;  ///< from the robot's position
  const std::vector<FrontierRegion>* regions = nullptr;
  const std::vector<Landmark2D>* landmarks = nullptr;  ///< null: no feature map (E^l neutral)
  std::vector<Reservation> reservations;               ///< the other robots' acknowledged targets
  std::vector<uint8_t> blocked_regions;                ///< optional, 1 = blacklisted (per region)
};

struct StrategyDecision {
  std::vector<RegionEvaluation> evaluations;
  Selection selection;                ///< selection.index == -1: nothing left for this robot
  std::vector<StrategyEvent> events;  ///< to deliver to the other robots (and already applied here)
  std::vector<uint8_t> allowed;       ///< regions the strategy let this robot consider
};

class MasterStrategy {
 public:
  explicit MasterStrategy(const StrategyParams& params) : params_(params) {}
  virtual ~MasterStrategy() = default;
  virtual const char* name() const = 0;

  /// @brief Starts a run: the whole team (self included, start poses) and who `self` is.
  virtual void reset(const std::vector<TeamMember>& team, const std::string& self);
  /// @brief Updates a member's pose / liveness (positions ID 0 received, or own pose).
  virtual void updateMember(const TeamMember& member);
  /// @brief Applies an event of another robot (or replays one's own).
  virtual void onEvent(const StrategyEvent& event) = 0;
  /// @brief Chooses the next target of `in.self` (eq. 4.6 over the regions the strategy allows).
  StrategyDecision decide(const StrategyInput& in);
  /// @brief The part of the area robot `robot` currently owns (empty when it owns nothing
  /// specific, e.g. frontier strategy). For display and tests.
  virtual std::vector<Area> ownedAreas(const std::string& robot) const { return {}; }

  const StrategyParams& params() const { return params_; }
  const std::map<std::string, TeamMember>& team() const { return team_; }

 protected:
  /// @brief Strategy-specific: flags (1 = allowed) per region, may emit events.
  virtual std::vector<uint8_t> allowedRegions(const StrategyInput& in,
                                              std::vector<StrategyEvent>* events) = 0;
  Area areaFor(const OccupancyGrid& grid) const;
  StrategyParams params_;
  std::map<std::string, TeamMember> team_;
  std::string self_;
  Area area_;  ///< set on first decide() when params_.area is invalid
};

class FrontierStrategy : public MasterStrategy {
 public:
  using MasterStrategy::MasterStrategy;
  const char* name() const override { return "frontier"; }
  void onEvent(const StrategyEvent& event) override {}

 protected:
  std::vector<uint8_t> allowedRegions(const StrategyInput& in,
                                      std::vector<StrategyEvent>* events) override;
};

class SubareasStrategy : public MasterStrategy {
 public:
  using MasterStrategy::MasterStrategy;
  const char* name() const override { return "subareas"; }
  void reset(const std::vector<TeamMember>& team, const std::string& self) override;
  void onEvent(const StrategyEvent& event) override;
  std::vector<Area> ownedAreas(const std::string& robot) const override;

  int subareaCount() const { return static_cast<int>(reserved_by_.size()); }
  /// @brief Rows of the layout (subarea_rows, resolved for 0 = automatic).
  int rows() const;
  /// @brief Strip index a point belongs to (clamped into the area).
  int subareaOf(const Point2D& p) const;
  Area subarea(int i) const;
  const std::string& reservedBy(int i) const { return reserved_by_[i]; }
  bool finished(int i) const { return finished_[i] != 0; }
  int current() const { return current_; }
  /// @brief Strips finished by each robot (for 5.4.2's "who explored how many").
  std::map<std::string, int> finishedCounts() const;

 protected:
  std::vector<uint8_t> allowedRegions(const StrategyInput& in,
                                      std::vector<StrategyEvent>* events) override;

 private:
  void ensureLayout(const OccupancyGrid& grid);
  bool touched(const OccupancyGrid& grid, int i) const;
  std::vector<std::string> reserved_by_;
  std::vector<uint8_t> finished_;
  std::vector<std::string> finished_by_;
  int current_ = -1;
};

class DynamicStrategy : public MasterStrategy {
 public:
  using MasterStrategy::MasterStrategy;
  const char* name() const override { return "dynamic"; }
  void reset(const std::vector<TeamMember>& team, const std::string& self) override;
  void updateMember(const TeamMember& member) override;
  void onEvent(const StrategyEvent& event) override;
  std::vector<Area> ownedAreas(const std::string& robot) const override;

  /// @brief Current split coordinate along the long axis.
  double split() const { return split_; }
  int axis() const { return axis_; }
  /// @brief The robot that owns the low side of the split ("" before reset()).
  const std::string& lowRobot() const { return low_; }
  const std::string& highRobot() const { return high_; }
  int updates() const { return updates_; }

 protected:
  std::vector<uint8_t> allowedRegions(const StrategyInput& in,
                                      std::vector<StrategyEvent>* events) override;

 private:
  struct Progress {
    double start = 0.0;    ///< coordinate along the axis at reset
    double reached = 0.0;  ///< furthest coordinate towards the other end
    int features = 0;
    bool finished = false;
  };
  double coord(const Point2D& p) const { return axis_ == 0 ? p.x : p.y; }
  void ensureLayout(const OccupancyGrid& grid);
  void recomputeSplit();
  double timePerMetre(const std::string& robot) const;
  void advance(const std::string& robot, const Point2D& p);
  int axis_ = 0;
  bool laid_out_ = false;
  double split_ = 0.0;
  std::string low_, high_;
  std::map<std::string, Progress> progress_;
  int updates_ = 0;
};

/// @brief Factory by params.name; nullptr and *error for an unknown name.
std::unique_ptr<MasterStrategy> makeStrategy(const StrategyParams& params, std::string* error);

}  // namespace exploration
}  // namespace coop_mapping
