// ROS-free task allocation for the slaves of one master (thesis 4.3.3, 5.5, 7.1.2).
//
// A *task* is a place to be 3D-scanned (Task.msg). The library splits a task list among n
// slaves with
//   - the centralized strategy of Alg. 5.2 (computed by the master),
//   - the distributed strategy of Alg. 5.3 (the same deterministic procedure run by every
//     slave, so each predicts the whole assignment and keeps its own share; see
//     negotiation.h for the reservation/acknowledgement messages that resolve races),
//   - the "version 1" weak-coordination variants of 7.1.2 (for comparison),
//   - the idle-slave assignment by prospect values of 4.3.3 and the reassignment of a down
//     slave's open tasks.
// Baselines (optimal, Hungarian, auction) and the makespan evaluator live in baselines.h.
//
// Travel cost is a callback (TravelCost): Euclidean by default, the node plugs in the path
// cost of its grid planner / distance transform. Sensor-range checks (CheckCoordination,
// eq. 4.4 "in the sensor range of any robot") are geometric and always Euclidean.
//
// All functions are deterministic: ties are broken by task id and slave name.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace coop_mapping {
namespace allocation {

/// A point in the map frame (metres).
struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

/// @brief Travel cost between two places (metres of path); must be >= 0, may be +inf when
/// unreachable.
using TravelCost = std::function<double(const Point2&, const Point2&)>;

/// @brief Straight-line distance; the default TravelCost.
double euclidean(const Point2& a, const Point2& b);

/// One place to scan (thesis 3.2, 5.5).
struct AllocTask {
  uint32_t id = 0;
  Point2 place;
  uint32_t group = 0;           ///< exploration step in which it was found (Alg. 5.3 groups)
  double detection_time = 0.0;  ///< time of the task detector (s); orders the list (Alg. 5.2)
};

/// One slave as the allocator sees it.
struct AllocSlave {
  std::string name;
  Point2 position;     ///< current (or start) position
  double speed = 0.5;  ///< m/s, used by the makespan evaluator only
};

/// Parameters shared by every strategy.
struct AllocationParams {
  double sensor_range = 3.0;  ///< RoSi range used by CheckCoordination (m, Euclidean)
  Point2 exploration_start;   ///< starting point of the master's exploration (Alg. 5.2 step 2)
  TravelCost cost;            ///< empty = euclidean
};

/// Result of an allocation. lists[i] belongs to slaves[i] of the input (input order), in the
/// order the algorithm added the tasks.
struct Assignment {
  std::vector<std::vector<uint32_t>> lists;
  /// Diagnostics: for each slave, the "seed" tasks from which CheckCoordination looked for
  /// neighbours (the left/right task of Alg. 5.2, the first task of each group of Alg. 5.3).
  std::vector<std::vector<uint32_t>> seeds;
  /// Diagnostics: slave indices in the order the algorithm served them.
  std::vector<size_t> service_order;
  std::string error;  ///< non-empty when the input was rejected (lists are then empty)

  bool ok() const { return error.empty(); }
  /// @brief Index of the slave owning task `id`, or nullopt.
  std::optional<size_t> ownerOf(uint32_t id) const;
  /// @brief Number of tasks over all lists.
  size_t totalTasks() const;
};

/// The four slave strategies of 7.1.2.
enum class Strategy { CENTRALIZED, DISTRIBUTED, CENTRALIZED_V1, DISTRIBUTED_V1 };

/// @brief "centralized" | "distributed" | "centralized_v1" | "distributed_v1".
std::string strategyName(Strategy s);
/// @brief Parses strategyName(); nullopt for anything else.
std::optional<Strategy> parseStrategy(const std::string& name);

/// @brief Checks an instance: at least one slave, unique task ids, unique slave names, finite
/// coordinates and times. Returns the problem in one line, or nullopt.
std::optional<std::string> validateInstance(const std::vector<AllocTask>& tasks,
                                            const std::vector<AllocSlave>& slaves);

/// @brief ThresholdTask = floor(tasks / slaves) and RestTask = tasks mod slaves (Alg. 5.2
/// lines 1-2, Alg. 5.3 line 1).
void thresholdAndRest(size_t n_tasks, size_t n_slaves, size_t* threshold, size_t* rest);

/// @brief Centralized strategy, Alg. 5.2: tasks ordered by detection time, slaves by travel
/// cost from the exploration start; each round serves the left (first) and right (last) slave
/// of the list with the left/right task (the "coordination tool"); a slave gets ThresholdTask
/// (+1 once at most RestTask slaves remain in the list), all tasks within sensor range of its
/// seed task (CheckCoordination), then the nearest remaining tasks.
Assignment allocateCentralized(const std::vector<AllocTask>& tasks,
                               const std::vector<AllocSlave>& slaves,
                               const AllocationParams& params);

/// @brief "Centralized version 1" (7.1.2, weak coordination): tasks in detection order dealt
/// round-robin to the slaves in their list order; no left/right tool, no sensor-range check,
/// no nearest fill-up.
Assignment allocateCentralizedV1(const std::vector<AllocTask>& tasks,
                                 const std::vector<AllocSlave>& slaves,
                                 const AllocationParams& params);

/// A group of tasks found in the same exploration step (Alg. 5.3 preliminary step 1).
struct TaskGroup {
  uint32_t group = 0;
  double time = 0.0;               ///< earliest detection time in the group
  std::vector<uint32_t> task_ids;  ///< sorted by (detection time, id)
};

/// @brief Master's preliminary steps 1-2 of 5.5.2: groups by exploration step, sorted by time.
std::vector<TaskGroup> formGroups(const std::vector<AllocTask>& tasks);

/// @brief Distributed strategy, Alg. 5.3, computed for the whole team (what every slave
/// predicts): slaves sorted by travel cost from the first task of the first group; each round
/// serves the left/right slave with the left/right group, taking min(group size, TaskNo) tasks
/// from a group (the remainder is pushed back as a new group at the same end) and moving on to
/// the next group at that end until TaskNo is reached. Inside a group the slave takes first the
/// task nearest to it, then tasks within sensor range of its tasks, then the nearest ones.
Assignment allocateDistributed(const std::vector<AllocTask>& tasks,
                               const std::vector<AllocSlave>& slaves,
                               const AllocationParams& params);

/// @brief Alg. 5.3 as run by slave `self`: its own list L_Slave (empty when `self` is not in
/// `slaves` or the input is invalid, *error set then).
std::vector<uint32_t> distributedListFor(const std::string& self,
                                         const std::vector<AllocTask>& tasks,
                                         const std::vector<AllocSlave>& slaves,
                                         const AllocationParams& params,
                                         std::string* error = nullptr);

/// @brief "Distributed version 1" (7.1.2, weak coordination): in slave-list order each slave
/// reserves the ThresholdTask(+1) remaining tasks nearest to its own position; no groups, no
/// left/right tool, no sensor-range check.
Assignment allocateDistributedV1(const std::vector<AllocTask>& tasks,
                                 const std::vector<AllocSlave>& slaves,
                                 const AllocationParams& params);

/// @brief Runs the named strategy.
Assignment allocate(Strategy strategy, const std::vector<AllocTask>& tasks,
                    const std::vector<AllocSlave>& slaves, const AllocationParams& params);

/// @brief 4.3.3: a slave found no task because others reserved several; the master picks a
/// specific task for it by prospect values. Candidates are the open tasks reserved by other
/// slaves that are not the current target of anyone. Coordination prospect eq. 4.4: a
/// candidate within sensor range of another slave's position or current target gets 0 and is
/// skipped (the thesis multiplies by 0 in eq. 4.7 and takes argmin, which would *prefer* such
/// tasks; the text says they are excluded, which we follow). Among the rest the lowest
/// navigation cost prospect eq. 4.2 (travel cost from the idle slave) wins; if every candidate
/// is excluded, the lowest navigation cost overall. Returns the task id or nullopt.
std::optional<uint32_t> assignIdleSlave(const AllocSlave& idle,
                                        const std::vector<AllocTask>& candidates,
                                        const std::vector<AllocSlave>& others,
                                        const std::vector<Point2>& others_targets,
                                        const AllocationParams& params);

/// @brief A slave was declared down: its open tasks are split among the live slaves (at
/// their current positions) with Alg. 5.3 (deterministic, so every live slave computes the
/// same split). Returns lists parallel to `live`.
Assignment reassignOpenTasks(const std::vector<AllocTask>& open_tasks,
                             const std::vector<AllocSlave>& live, const AllocationParams& params);

/// @brief Orders a slave's tasks for execution from `start`: exact (Held-Karp) for up to 10
/// tasks, nearest neighbour + 2-opt above ("the slaves perform the tasks in an order taking
/// into account the navigation cost", 5.5.1). Returns the ids in driving order.
std::vector<uint32_t> orderRoute(const Point2& start, const std::vector<AllocTask>& tasks,
                                 const std::vector<uint32_t>& ids, const TravelCost& cost = {});

}  // namespace allocation
}  // namespace coop_mapping
