// Centralized (Alg. 5.2) and distributed (Alg. 5.3) task allocation, their weak "version 1"
// variants (7.1.2), the idle-slave assignment of 4.3.3 and route ordering.
#include "coop_mapping/allocation/allocation.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>
#include <set>
#include <unordered_map>

namespace coop_mapping {
namespace allocation {

double euclidean(const Point2& a, const Point2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

std::optional<size_t> Assignment::ownerOf(uint32_t id) const {
  for (size_t i = 0; i < lists.size(); ++i)
    if (std::find(lists[i].begin(), lists[i].end(), id) != lists[i].end()) return i;
  return std::nullopt;
}

size_t Assignment::totalTasks() const {
  size_t n = 0;
  for (const auto& l : lists) n += l.size();
  return n;
}

std::string strategyName(Strategy s) {
  switch (s) {
    case Strategy::CENTRALIZED:
      return "centralized";
    case Strategy::DISTRIBUTED:
      return "distributed";
    case Strategy::CENTRALIZED_V1:
      return "centralized_v1";
    case Strategy::DISTRIBUTED_V1:
      return "distributed_v1";
  }
  return "unknown";
}

std::optional<Strategy> parseStrategy(const std::string& name) {
  for (Strategy s : {Strategy::CENTRALIZED, Strategy::DISTRIBUTED, Strategy::CENTRALIZED_V1,
                     Strategy::DISTRIBUTED_V1})
    if (strategyName(s) == name) return s;
  return std::nullopt;
}

namespace {

bool finite(const Point2& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

/// Travel cost with a per-instance cache (the node's callback may run a planner).
class CostTable {
 public:
  CostTable(const std::vector<AllocTask>& tasks, const TravelCost& cost)
      : tasks_(tasks),
        cost_(cost ? cost : TravelCost(euclidean)),
        n_(tasks.size()),
        cache_(n_ * n_, -1.0) {}

  double tt(size_t a, size_t b) {
    if (a == b) return 0.0;
    double& c = cache_[a * n_ + b];
    if (c < 0.0) c = sanitize(cost_(tasks_[a].place, tasks_[b].place));
    return c;
  }
  double pt(const Point2& p, size_t b) { return sanitize(cost_(p, tasks_[b].place)); }
  double pp(const Point2& a, const Point2& b) { return sanitize(cost_(a, b)); }

 private:
  static double sanitize(double c) {
    return (std::isnan(c) || c < 0.0) ? std::numeric_limits<double>::infinity() : c;
  }
  const std::vector<AllocTask>& tasks_;
  TravelCost cost_;
  size_t n_;
  std::vector<double> cache_;
};

Assignment prepare(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& slaves) {
  Assignment a;
  if (auto err = validateInstance(tasks, slaves)) {
    a.error = *err;
    return a;
  }
  a.lists.resize(slaves.size());
  a.seeds.resize(slaves.size());
  return a;
}

/// Task indices by (detection time, id): Alg. 5.2 step 1.
std::vector<size_t> byDetectionTime(const std::vector<AllocTask>& tasks) {
  std::vector<size_t> order(tasks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (tasks[a].detection_time != tasks[b].detection_time)
      return tasks[a].detection_time < tasks[b].detection_time;
    return tasks[a].id < tasks[b].id;
  });
  return order;
}

/// Slave indices by (travel cost from `from`, name): Alg. 5.2 step 2 / 5.5.2 step 3.
std::vector<size_t> slavesByCost(const std::vector<AllocSlave>& slaves, const Point2& from,
                                 CostTable& cost) {
  std::vector<double> c(slaves.size());
  for (size_t i = 0; i < slaves.size(); ++i) c[i] = cost.pp(from, slaves[i].position);
  std::vector<size_t> order(slaves.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (c[a] != c[b]) return c[a] < c[b];
    return slaves[a].name < slaves[b].name;
  });
  return order;
}

/// TaskNo of Alg. 5.2 lines 11-14 / Alg. 5.3 lines 8-11. With fewer tasks than slaves
/// ThresholdTask is 0 and the thesis would still hand the seed to every served slave (TaskNo
/// becoming -1); we give one task to each served slave until the tasks run out instead.
size_t taskNumber(size_t threshold, size_t rest, size_t slaves_in_list) {
  size_t n = threshold + (slaves_in_list <= rest ? 1 : 0);
  return n == 0 ? 1 : n;
}

/// Index of the best candidate: nearest by travel cost from `from_task` (or from `from_point`
/// when from_task is npos), restricted to `preferred` candidates when any exists.
constexpr size_t kNone = std::numeric_limits<size_t>::max();

size_t nearestCandidate(const std::vector<size_t>& candidates, const std::vector<char>& preferred,
                        size_t from_task, const Point2& from_point,
                        const std::vector<AllocTask>& tasks, CostTable& cost) {
  size_t best = kNone;
  bool best_pref = false;
  double best_c = 0.0;
  for (size_t t : candidates) {
    const bool pref = !preferred.empty() && preferred[t];
    const double c = from_task == kNone ? cost.pt(from_point, t) : cost.tt(from_task, t);
    bool better = false;
    if (best == kNone) {
      better = true;
    } else if (pref != best_pref) {
      better = pref;
    } else if (c != best_c) {
      better = c < best_c;
    } else {
      better = tasks[t].id < tasks[best].id;
    }
    if (better) {
      best = t;
      best_pref = pref;
      best_c = c;
    }
  }
  return best;
}

void eraseValue(std::vector<size_t>* v, size_t x) {
  v->erase(std::remove(v->begin(), v->end(), x), v->end());
}

}  // namespace

std::optional<std::string> validateInstance(const std::vector<AllocTask>& tasks,
                                            const std::vector<AllocSlave>& slaves) {
  if (slaves.empty()) return std::string("no slaves to allocate tasks to");
  std::set<uint32_t> ids;
  for (const auto& t : tasks) {
    if (!ids.insert(t.id).second) return "duplicate task id " + std::to_string(t.id);
    if (!finite(t.place) || !std::isfinite(t.detection_time))
      return "task " + std::to_string(t.id) + " has a non-finite place or detection time";
  }
  std::set<std::string> names;
  for (const auto& s : slaves) {
    if (s.name.empty()) return std::string("a slave has an empty name");
    if (!names.insert(s.name).second) return "duplicate slave name " + s.name;
    if (!finite(s.position)) return "slave " + s.name + " has a non-finite position";
    if (!(s.speed > 0.0) || !std::isfinite(s.speed))
      return "slave " + s.name + " has a non-positive speed";
  }
  return std::nullopt;
}

void thresholdAndRest(size_t n_tasks, size_t n_slaves, size_t* threshold, size_t* rest) {
  *threshold = n_slaves == 0 ? 0 : n_tasks / n_slaves;
  *rest = n_slaves == 0 ? 0 : n_tasks % n_slaves;
}

// ---------------------------------------------------------------------------------------------
// Alg. 5.2
// ---------------------------------------------------------------------------------------------
Assignment allocateCentralized(const std::vector<AllocTask>& tasks,
                               const std::vector<AllocSlave>& slaves,
                               const AllocationParams& params) {
  Assignment a = prepare(tasks, slaves);
  if (!a.ok()) return a;
  CostTable cost(tasks, params.cost);
  const double range = params.sensor_range;

  std::vector<size_t> remaining = byDetectionTime(tasks);                                 // step 1
  std::vector<size_t> slave_list = slavesByCost(slaves, params.exploration_start, cost);  // 2
  size_t threshold = 0, rest = 0;
  thresholdAndRest(tasks.size(), slaves.size(), &threshold, &rest);  // lines 1-2

  while (!slave_list.empty() && !remaining.empty()) {  // line 3
    // Lines 5-9, the coordination tool: the left (first) and right (last) slave of the list
    // take the left (earliest) and right (latest) task of the list.
    std::vector<size_t> pair{slave_list.front()};
    if (slave_list.size() > 1) pair.push_back(slave_list.back());
    for (size_t side = 0; side < pair.size() && !remaining.empty(); ++side) {  // line 10
      const size_t s = pair[side];
      size_t task_no = taskNumber(threshold, rest, slave_list.size());  // lines 11-14
      std::vector<char> near_own(tasks.size(), 0);
      auto take = [&](size_t t) {
        a.lists[s].push_back(tasks[t].id);
        eraseValue(&remaining, t);
        if (task_no > 0) --task_no;
        for (size_t u : remaining)
          if (euclidean(tasks[t].place, tasks[u].place) <= range) near_own[u] = 1;
      };
      const size_t seed = side == 0 ? remaining.front() : remaining.back();
      a.seeds[s].push_back(tasks[seed].id);
      take(seed);  // lines 15-17
      // Lines 18-28, CheckCoordination: every task within sensor range of the seed goes to this
      // slave too (the thesis' loop does not stop at TaskNo: avoiding sensor interference has
      // priority over balance), nearest first.
      std::vector<size_t> neigh;
      for (size_t u : remaining)
        if (euclidean(tasks[seed].place, tasks[u].place) <= range) neigh.push_back(u);
      std::sort(neigh.begin(), neigh.end(), [&](size_t x, size_t y) {
        const double dx = euclidean(tasks[seed].place, tasks[x].place);
        const double dy = euclidean(tasks[seed].place, tasks[y].place);
        return dx != dy ? dx < dy : tasks[x].id < tasks[y].id;
      });
      size_t last = seed;
      for (size_t u : neigh) {
        take(u);
        last = u;
      }
      // Lines 29-33: fill up with the nearest task (travel cost from the last one added);
      // step 4 of 5.5.1 (check the sensor range for every assignment) makes tasks within
      // sensor range of this slave's tasks preferred.
      while (task_no > 0 && !remaining.empty()) {
        const size_t t = nearestCandidate(remaining, near_own, last, {}, tasks, cost);
        take(t);
        last = t;
      }
      eraseValue(&slave_list, s);  // line 34
      a.service_order.push_back(s);
    }
  }
  return a;
}

Assignment allocateCentralizedV1(const std::vector<AllocTask>& tasks,
                                 const std::vector<AllocSlave>& slaves,
                                 const AllocationParams& params) {
  Assignment a = prepare(tasks, slaves);
  if (!a.ok()) return a;
  CostTable cost(tasks, params.cost);
  const std::vector<size_t> order = byDetectionTime(tasks);
  const std::vector<size_t> slave_list = slavesByCost(slaves, params.exploration_start, cost);
  for (size_t k = 0; k < order.size(); ++k) {
    const size_t s = slave_list[k % slave_list.size()];
    if (a.lists[s].empty()) a.seeds[s].push_back(tasks[order[k]].id);
    a.lists[s].push_back(tasks[order[k]].id);
  }
  a.service_order = slave_list;
  return a;
}

// ---------------------------------------------------------------------------------------------
// Alg. 5.3
// ---------------------------------------------------------------------------------------------
std::vector<TaskGroup> formGroups(const std::vector<AllocTask>& tasks) {
  std::unordered_map<uint32_t, size_t> index;
  std::vector<TaskGroup> groups;
  for (size_t t : byDetectionTime(tasks)) {
    auto it = index.find(tasks[t].group);
    if (it == index.end()) {
      index[tasks[t].group] = groups.size();
      TaskGroup g;
      g.group = tasks[t].group;
      g.time = tasks[t].detection_time;
      groups.push_back(g);
      it = index.find(tasks[t].group);
    }
    groups[it->second].task_ids.push_back(tasks[t].id);
  }
  std::stable_sort(groups.begin(), groups.end(), [](const TaskGroup& a, const TaskGroup& b) {
    return a.time != b.time ? a.time < b.time : a.group < b.group;
  });
  return groups;
}

Assignment allocateDistributed(const std::vector<AllocTask>& tasks,
                               const std::vector<AllocSlave>& slaves,
                               const AllocationParams& params) {
  Assignment a = prepare(tasks, slaves);
  if (!a.ok() || tasks.empty()) return a;
  CostTable cost(tasks, params.cost);
  const double range = params.sensor_range;
  std::unordered_map<uint32_t, size_t> index;
  for (size_t i = 0; i < tasks.size(); ++i) index[tasks[i].id] = i;

  // Preliminary steps 1-3 (done by the master; every slave can redo them identically).
  std::deque<std::vector<size_t>> groups;
  for (const TaskGroup& g : formGroups(tasks)) {
    std::vector<size_t> members;
    for (uint32_t id : g.task_ids) members.push_back(index[id]);
    groups.push_back(members);
  }
  const Point2 first_point = tasks[groups.front().front()].place;
  const std::vector<size_t> order = slavesByCost(slaves, first_point, cost);
  std::deque<size_t> slave_queue(order.begin(), order.end());  // line 3
  size_t threshold = 0, rest = 0;
  thresholdAndRest(tasks.size(), slaves.size(), &threshold, &rest);  // line 1
  size_t n_slave = slaves.size();                                    // line 2

  while (!slave_queue.empty() && !groups.empty()) {  // line 5
    // Line 6, the coordination tool: left/right slave with the left/right group.
    const size_t n_sides = slave_queue.size() > 1 ? 2 : 1;
    for (size_t side = 0; side < n_sides && !groups.empty(); ++side) {  // line 7
      const bool left = side == 0;
      const size_t s = left ? slave_queue.front() : slave_queue.back();
      size_t task_no = taskNumber(threshold, rest, n_slave);  // lines 8-11
      std::vector<char> near_own(tasks.size(), 0);
      size_t last = kNone;
      while (task_no > 0 && !groups.empty()) {  // lines 12-34 (repeat ... until mTask = 0)
        std::vector<size_t>& g = left ? groups.front() : groups.back();
        const size_t group_task = std::min(g.size(), task_no);  // lines 13-17
        // Lines 18-24: which tasks of the group. The thesis takes them in list order; step 2
        // of 5.5.2 asks for the sensor-range check, so the slave takes the group's task
        // nearest to it (its seed), then tasks within sensor range of its tasks, then the
        // nearest remaining ones.
        for (size_t k = 0; k < group_task; ++k) {
          const size_t t = nearestCandidate(g, near_own, last, slaves[s].position, tasks, cost);
          if (k == 0) a.seeds[s].push_back(tasks[t].id);
          a.lists[s].push_back(tasks[t].id);
          eraseValue(&g, t);
          for (size_t u : g)
            if (euclidean(tasks[t].place, tasks[u].place) <= range) near_own[u] = 1;
          last = t;
        }
        task_no -= group_task;
        // Lines 25-27: a group with tasks left stays at its end of the queue as a new group;
        // lines 28-33: otherwise pop the next group at this end.
        if (g.empty()) {
          if (left)
            groups.pop_front();
          else
            groups.pop_back();
        }
      }
      if (left)
        slave_queue.pop_front();
      else
        slave_queue.pop_back();
      a.service_order.push_back(s);
      --n_slave;  // line 38
    }
  }
  return a;
}

std::vector<uint32_t> distributedListFor(const std::string& self,
                                         const std::vector<AllocTask>& tasks,
                                         const std::vector<AllocSlave>& slaves,
                                         const AllocationParams& params, std::string* error) {
  const Assignment a = allocateDistributed(tasks, slaves, params);
  if (!a.ok()) {
    if (error) *error = a.error;
    return {};
  }
  for (size_t i = 0; i < slaves.size(); ++i)
    if (slaves[i].name == self) return a.lists[i];  // lines 35-37
  if (error) *error = "slave " + self + " is not in the slave list";
  return {};
}

Assignment allocateDistributedV1(const std::vector<AllocTask>& tasks,
                                 const std::vector<AllocSlave>& slaves,
                                 const AllocationParams& params) {
  Assignment a = prepare(tasks, slaves);
  if (!a.ok() || tasks.empty()) return a;
  CostTable cost(tasks, params.cost);
  std::vector<size_t> remaining = byDetectionTime(tasks);
  const Point2 first_point = tasks[remaining.front()].place;
  const std::vector<size_t> order = slavesByCost(slaves, first_point, cost);
  size_t threshold = 0, rest = 0;
  thresholdAndRest(tasks.size(), slaves.size(), &threshold, &rest);
  size_t n_slave = slaves.size();
  for (size_t s : order) {
    size_t task_no = taskNumber(threshold, rest, n_slave--);
    while (task_no-- > 0 && !remaining.empty()) {
      const size_t t = nearestCandidate(remaining, {}, kNone, slaves[s].position, tasks, cost);
      if (a.lists[s].empty()) a.seeds[s].push_back(tasks[t].id);
      a.lists[s].push_back(tasks[t].id);
      eraseValue(&remaining, t);
    }
    a.service_order.push_back(s);
  }
  return a;
}

Assignment allocate(Strategy strategy, const std::vector<AllocTask>& tasks,
                    const std::vector<AllocSlave>& slaves, const AllocationParams& params) {
  switch (strategy) {
    case Strategy::CENTRALIZED:
      return allocateCentralized(tasks, slaves, params);
    case Strategy::DISTRIBUTED:
      return allocateDistributed(tasks, slaves, params);
    case Strategy::CENTRALIZED_V1:
      return allocateCentralizedV1(tasks, slaves, params);
    case Strategy::DISTRIBUTED_V1:
      return allocateDistributedV1(tasks, slaves, params);
  }
  Assignment a;
  a.error = "unknown strategy";
  return a;
}

// ---------------------------------------------------------------------------------------------
// 4.3.3: idle slave, down slave
// ---------------------------------------------------------------------------------------------
std::optional<uint32_t> assignIdleSlave(const AllocSlave& idle,
                                        const std::vector<AllocTask>& candidates,
                                        const std::vector<AllocSlave>& others,
                                        const std::vector<Point2>& others_targets,
                                        const AllocationParams& params) {
  if (candidates.empty() || !finite(idle.position)) return std::nullopt;
  CostTable cost(candidates, params.cost);
  std::optional<uint32_t> best_free, best_any;
  double best_free_c = 0.0, best_any_c = 0.0;
  for (size_t t = 0; t < candidates.size(); ++t) {
    const AllocTask& task = candidates[t];
    if (!finite(task.place)) continue;
    // eq. 4.4: 0 if chosen by any robot or in the sensor range of any robot.
    bool coord = true;
    for (const auto& o : others)
      if (euclidean(o.position, task.place) <= params.sensor_range) coord = false;
    for (const auto& p : others_targets)
      if (euclidean(p, task.place) <= params.sensor_range) coord = false;
    const double c = cost.pt(idle.position, t);  // eq. 4.2
    if (!std::isfinite(c)) continue;
    auto better = [&](const std::optional<uint32_t>& b, double bc) {
      return !b || c < bc || (c == bc && task.id < *b);
    };
    if (better(best_any, best_any_c)) {
      best_any = task.id;
      best_any_c = c;
    }
    if (coord && better(best_free, best_free_c)) {
      best_free = task.id;
      best_free_c = c;
    }
  }
  return best_free ? best_free : best_any;
}

Assignment reassignOpenTasks(const std::vector<AllocTask>& open_tasks,
                             const std::vector<AllocSlave>& live, const AllocationParams& params) {
  return allocateDistributed(open_tasks, live, params);
}

// ---------------------------------------------------------------------------------------------
// Route order
// ---------------------------------------------------------------------------------------------
std::vector<uint32_t> orderRoute(const Point2& start, const std::vector<AllocTask>& tasks,
                                 const std::vector<uint32_t>& ids, const TravelCost& travel) {
  std::unordered_map<uint32_t, size_t> index;
  for (size_t i = 0; i < tasks.size(); ++i) index[tasks[i].id] = i;
  std::vector<AllocTask> sub;
  for (uint32_t id : ids) {
    auto it = index.find(id);
    if (it != index.end()) sub.push_back(tasks[it->second]);
  }
  const size_t n = sub.size();
  if (n <= 1) {
    std::vector<uint32_t> out;
    for (const auto& t : sub) out.push_back(t.id);
    return out;
  }
  CostTable cost(sub, travel);
  std::vector<size_t> route;
  const double inf = std::numeric_limits<double>::infinity();
  if (n <= 10) {
    // Held-Karp over open paths starting at `start`.
    const size_t full = (size_t{1} << n) - 1;
    std::vector<double> dp((full + 1) * n, inf);
    std::vector<uint8_t> parent((full + 1) * n, 255);
    for (size_t j = 0; j < n; ++j) dp[(size_t{1} << j) * n + j] = cost.pt(start, j);
    for (size_t mask = 1; mask <= full; ++mask)
      for (size_t j = 0; j < n; ++j) {
        if (!(mask & (size_t{1} << j))) continue;
        const double d = dp[mask * n + j];
        if (!(d < inf)) continue;
        for (size_t k = 0; k < n; ++k) {
          if (mask & (size_t{1} << k)) continue;
          const size_t m2 = mask | (size_t{1} << k);
          const double nd = d + cost.tt(j, k);
          if (nd < dp[m2 * n + k]) {
            dp[m2 * n + k] = nd;
            parent[m2 * n + k] = static_cast<uint8_t>(j);
          }
        }
      }
    size_t last = 0;
    for (size_t j = 1; j < n; ++j)
      if (dp[full * n + j] < dp[full * n + last]) last = j;
    if (!(dp[full * n + last] < inf)) {
      for (size_t j = 0; j < n; ++j) route.push_back(j);  // unreachable: keep list order
    } else {
      size_t mask = full;
      while (last != 255 && mask) {
        route.push_back(last);
        const size_t p = parent[mask * n + last];
        mask &= ~(size_t{1} << last);
        last = p;
      }
      std::reverse(route.begin(), route.end());
    }
  } else {
    // Nearest neighbour, then 2-opt on the open path.
    std::vector<size_t> left(n);
    std::iota(left.begin(), left.end(), 0);
    size_t cur = kNone;
    while (!left.empty()) {
      const size_t t = nearestCandidate(left, {}, cur, start, sub, cost);
      route.push_back(t);
      eraseValue(&left, t);
      cur = t;
    }
    auto edge = [&](size_t i) {  // cost of reaching route[i]
      return i == 0 ? cost.pt(start, route[0]) : cost.tt(route[i - 1], route[i]);
    };
    for (int pass = 0; pass < 50; ++pass) {
      bool improved = false;
      for (size_t i = 0; i + 1 < n; ++i)
        for (size_t j = i + 1; j < n; ++j) {
          // Reverse route[i..j].
          const double before = edge(i) + (j + 1 < n ? cost.tt(route[j], route[j + 1]) : 0.0);
          const double into = i == 0 ? cost.pt(start, route[j]) : cost.tt(route[i - 1], route[j]);
          const double after = into + (j + 1 < n ? cost.tt(route[i], route[j + 1]) : 0.0);
          if (after + 1e-9 < before) {
            std::reverse(route.begin() + static_cast<long>(i),
                         route.begin() + static_cast<long>(j) + 1);
            improved = true;
          }
        }
      if (!improved) break;
    }
  }
  std::vector<uint32_t> out;
  for (size_t r : route) out.push_back(sub[r].id);
  return out;
}

}  // namespace allocation
}  // namespace coop_mapping
