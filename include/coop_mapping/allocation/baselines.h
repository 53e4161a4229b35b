// Makespan evaluator and comparison baselines for the allocation strategies (benchmarks and
// the strategy simulator only; the robots use allocation.h).
//
// Makespan model: slave i drives from its position through its tasks at slaves[i].speed
// along TravelCost, and spends scan_time at every task; its time is travel / speed +
// scan_time * |tasks|; the makespan is the largest time over the slaves (all start at t = 0).
#pragma once

#include <vector>

#include "coop_mapping/allocation/allocation.h"

namespace coop_mapping {
namespace allocation {

struct MakespanParams {
  double scan_time = 30.0;  ///< s per task (RoSi scan)
  bool reorder = true;      ///< route every list with orderRoute() first (else list order)
  TravelCost cost;          ///< empty = euclidean
};

struct MakespanResult {
  double makespan = 0.0;             ///< s
  double total_travel = 0.0;         ///< m over all slaves
  std::vector<double> slave_time;    ///< s per slave
  std::vector<double> slave_travel;  ///< m per slave
};

/// @brief Evaluates an assignment (lists parallel to slaves) under the makespan model above.
MakespanResult evaluateMakespan(const Assignment& assignment, const std::vector<AllocTask>& tasks,
                                const std::vector<AllocSlave>& slaves,
                                const MakespanParams& params);

/// @brief Optimal makespan by exhaustive search over all partitions of the tasks among the
/// slaves, each subset routed exactly (Held-Karp), for small instances (<= 12 tasks, <= 6
/// slaves; returns an Assignment with error otherwise). *makespan receives the optimum.
Assignment optimalAssignment(const std::vector<AllocTask>& tasks,
                             const std::vector<AllocSlave>& slaves, const MakespanParams& params,
                             double* makespan);

/// @brief Hungarian (Kuhn-Munkres) minimum-cost assignment of a rectangular cost matrix
/// (rows <= cols). Returns for every row the chosen column.
std::vector<size_t> hungarian(const std::vector<std::vector<double>>& cost);

/// @brief Baseline: each slave gets ceil(tasks/slaves) slots; slot-to-task cost = travel from
/// the slave's position; solved with hungarian(). Lists in ascending cost.
Assignment hungarianAssignment(const std::vector<AllocTask>& tasks,
                               const std::vector<AllocSlave>& slaves,
                               const AllocationParams& params);

/// @brief Baseline: sequential single-item greedy auction with min-max bids; every round each
/// slave bids its route time after the cheapest insertion of a task, the lowest bid wins.
Assignment greedyAuction(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& slaves,
                         const MakespanParams& params);

}  // namespace allocation
}  // namespace coop_mapping
