// Makespan evaluator and the benchmark baselines: exhaustive optimum, Hungarian, greedy
// auction. Hand-written: no Debian package offers a min-max multi-robot routing solver, and
// the Hungarian method is 40 lines.
#include "coop_mapping/allocation/baselines.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace coop_mapping {
namespace allocation {

namespace {

const double kInf = std::numeric_limits<double>::infinity();

TravelCost costOrDefault(const TravelCost& c) { return c ? c : TravelCost(euclidean); }

std::unordered_map<uint32_t, size_t> indexOf(const std::vector<AllocTask>& tasks) {
  std::unordered_map<uint32_t, size_t> index;
  for (size_t i = 0; i < tasks.size(); ++i) index[tasks[i].id] = i;
  return index;
}

double sane(double c) { return (std::isnan(c) || c < 0.0) ? kInf : c; }

/// Path length from `start` through `ids` in order.
double routeLength(const Point2& start, const std::vector<uint32_t>& ids,
                   const std::vector<AllocTask>& tasks,
                   const std::unordered_map<uint32_t, size_t>& index, const TravelCost& cost) {
  double len = 0.0;
  Point2 cur = start;
  for (uint32_t id : ids) {
    auto it = index.find(id);
    if (it == index.end()) continue;
    len += sane(cost(cur, tasks[it->second].place));
    cur = tasks[it->second].place;
  }
  return len;
}

}  // namespace

MakespanResult evaluateMakespan(const Assignment& assignment, const std::vector<AllocTask>& tasks,
                                const std::vector<AllocSlave>& slaves,
                                const MakespanParams& params) {
  MakespanResult r;
  const TravelCost cost = costOrDefault(params.cost);
  const auto index = indexOf(tasks);
  for (size_t i = 0; i < slaves.size() && i < assignment.lists.size(); ++i) {
    const std::vector<uint32_t> route =
        params.reorder ? orderRoute(slaves[i].position, tasks, assignment.lists[i], cost)
                       : assignment.lists[i];
    const double len = routeLength(slaves[i].position, route, tasks, index, cost);
    const double time =
        len / slaves[i].speed + params.scan_time * static_cast<double>(route.size());
    r.slave_travel.push_back(len);
    r.slave_time.push_back(time);
    r.total_travel += len;
    r.makespan = std::max(r.makespan, time);
  }
  return r;
}

Assignment optimalAssignment(const std::vector<AllocTask>& tasks,
                             const std::vector<AllocSlave>& slaves, const MakespanParams& params,
                             double* makespan) {
  Assignment a;
  if (auto err = validateInstance(tasks, slaves)) {
    a.error = *err;
    return a;
  }
  const size_t n = tasks.size(), m = slaves.size();
  if (n > 12 || m > 6) {
    a.error = "optimalAssignment: instance too large for exhaustive search (" + std::to_string(n) +
              " tasks, " + std::to_string(m) + " slaves; max 12 and 6)";
    return a;
  }
  a.lists.resize(m);
  a.seeds.resize(m);
  const TravelCost cost = costOrDefault(params.cost);
  std::vector<double> tt(n * n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j)
      tt[i * n + j] = i == j ? 0.0 : sane(cost(tasks[i].place, tasks[j].place));
  const size_t full = (size_t{1} << n) - 1;
  // time[s][mask]: best time of slave s doing exactly `mask` (Held-Karp over open paths).
  std::vector<std::vector<double>> time(m, std::vector<double>(full + 1, kInf));
  std::vector<double> dp((full + 1) * std::max<size_t>(n, 1));
  for (size_t s = 0; s < m; ++s) {
    std::fill(dp.begin(), dp.end(), kInf);
    for (size_t j = 0; j < n; ++j)
      dp[(size_t{1} << j) * n + j] = sane(cost(slaves[s].position, tasks[j].place));
    time[s][0] = 0.0;
    for (size_t mask = 1; mask <= full; ++mask) {
      double best = kInf;
      for (size_t j = 0; j < n; ++j) {
        if (!(mask & (size_t{1} << j))) continue;
        const double d = dp[mask * n + j];
        if (!(d < kInf)) continue;
        best = std::min(best, d);
        for (size_t k = 0; k < n; ++k) {
          if (mask & (size_t{1} << k)) continue;
          const size_t m2 = mask | (size_t{1} << k);
          dp[m2 * n + k] = std::min(dp[m2 * n + k], d + tt[j * n + k]);
        }
      }
      time[s][mask] = best / slaves[s].speed +
                      params.scan_time * static_cast<double>(__builtin_popcountll(mask));
    }
  }
  // F[s][mask]: min makespan of slaves 0..s doing `mask` (exhaustive over all partitions).
  std::vector<std::vector<double>> f(m, std::vector<double>(full + 1, kInf));
  std::vector<std::vector<uint32_t>> choice(m, std::vector<uint32_t>(full + 1, 0));
  f[0] = time[0];
  for (size_t mask = 0; mask <= full; ++mask) choice[0][mask] = static_cast<uint32_t>(mask);
  for (size_t s = 1; s < m; ++s)
    for (size_t mask = 0; mask <= full; ++mask) {
      // Enumerate every submask (including 0 and mask itself).
      size_t sub = mask;
      while (true) {
        const double v = std::max(f[s - 1][mask ^ sub], time[s][sub]);
        if (v < f[s][mask]) {
          f[s][mask] = v;
          choice[s][mask] = static_cast<uint32_t>(sub);
        }
        if (sub == 0) break;
        sub = (sub - 1) & mask;
      }
    }
  if (makespan) *makespan = f[m - 1][full];
  size_t mask = full;
  for (size_t s = m; s-- > 0;) {
    const size_t sub = choice[s][mask];
    std::vector<uint32_t> ids;
    for (size_t j = 0; j < n; ++j)
      if (sub & (size_t{1} << j)) ids.push_back(tasks[j].id);
    a.lists[s] = orderRoute(slaves[s].position, tasks, ids, cost);
    mask ^= sub;
  }
  return a;
}

std::vector<size_t> hungarian(const std::vector<std::vector<double>>& cost) {
  // Kuhn-Munkres with potentials, O(n^2 m), rows n <= columns m (1-based internally).
  const size_t n = cost.size();
  if (n == 0) return {};
  const size_t m = cost[0].size();
  const double big = 1e18;
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<size_t> p(m + 1, 0), way(m + 1, 0);
  for (size_t i = 1; i <= n; ++i) {
    p[0] = i;
    size_t j0 = 0;
    std::vector<double> minv(m + 1, kInf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const size_t i0 = p[j0];
      double delta = kInf;
      size_t j1 = 0;
      for (size_t j = 1; j <= m; ++j) {
        if (used[j]) continue;
        double c = cost[i0 - 1][j - 1];
        if (!std::isfinite(c)) c = big;
        const double cur = c - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (size_t j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  std::vector<size_t> row_to_col(n, 0);
  for (size_t j = 1; j <= m; ++j)
    if (p[j] != 0) row_to_col[p[j] - 1] = j - 1;
  return row_to_col;
}

Assignment hungarianAssignment(const std::vector<AllocTask>& tasks,
                               const std::vector<AllocSlave>& slaves,
                               const AllocationParams& params) {
  Assignment a;
  if (auto err = validateInstance(tasks, slaves)) {
    a.error = *err;
    return a;
  }
  const size_t n = tasks.size(), m = slaves.size();
  a.lists.resize(m);
  a.seeds.resize(m);
  if (n == 0) return a;
  const TravelCost cost = costOrDefault(params.cost);
  const size_t slots = (n + m - 1) / m;
  std::vector<std::vector<double>> c(n, std::vector<double>(m * slots));
  for (size_t t = 0; t < n; ++t)
    for (size_t s = 0; s < m; ++s) {
      const double d = sane(cost(slaves[s].position, tasks[t].place));
      for (size_t k = 0; k < slots; ++k) c[t][s * slots + k] = d;
    }
  const std::vector<size_t> col = hungarian(c);
  std::vector<std::vector<std::pair<double, uint32_t>>> per(m);
  for (size_t t = 0; t < n; ++t) per[col[t] / slots].push_back({c[t][col[t]], tasks[t].id});
  for (size_t s = 0; s < m; ++s) {
    std::sort(per[s].begin(), per[s].end());
    for (const auto& e : per[s]) a.lists[s].push_back(e.second);
  }
  return a;
}

Assignment greedyAuction(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& slaves,
                         const MakespanParams& params) {
  Assignment a;
  if (auto err = validateInstance(tasks, slaves)) {
    a.error = *err;
    return a;
  }
  const size_t n = tasks.size(), m = slaves.size();
  a.lists.resize(m);
  a.seeds.resize(m);
  const TravelCost cost = costOrDefault(params.cost);
  std::vector<std::vector<size_t>> route(m);  // task indices in driving order
  std::vector<double> length(m, 0.0);
  std::vector<char> sold(n, 0);
  auto place = [&](size_t s, size_t k) {
    return k == 0 ? slaves[s].position : tasks[route[s][k - 1]].place;
  };
  for (size_t round = 0; round < n; ++round) {
    double best_bid = kInf;
    size_t best_s = 0, best_t = n, best_pos = 0;
    double best_len = 0.0;
    for (size_t t = 0; t < n; ++t) {
      if (sold[t]) continue;
      for (size_t s = 0; s < m; ++s) {
        // Cheapest insertion of t into slave s's open path.
        double ins = kInf;
        size_t pos = 0;
        for (size_t k = 0; k <= route[s].size(); ++k) {
          const Point2 from = place(s, k);
          double delta = sane(cost(from, tasks[t].place));
          if (k < route[s].size()) {
            const Point2& next = tasks[route[s][k]].place;
            delta += sane(cost(tasks[t].place, next)) - sane(cost(from, next));
          }
          if (delta < ins) {
            ins = delta;
            pos = k;
          }
        }
        const double len = length[s] + ins;
        // Min-max bid: the slave's route time after winning the task.
        const double bid =
            len / slaves[s].speed + params.scan_time * static_cast<double>(route[s].size() + 1);
        if (bid < best_bid || (bid == best_bid && best_t < n && tasks[t].id < tasks[best_t].id)) {
          best_bid = bid;
          best_s = s;
          best_t = t;
          best_pos = pos;
          best_len = len;
        }
      }
    }
    if (best_t == n) {  // only unreachable tasks left: give them to the first slave
      for (size_t t = 0; t < n; ++t)
        if (!sold[t]) {
          route[0].push_back(t);
          sold[t] = 1;
        }
      break;
    }
    route[best_s].insert(route[best_s].begin() + static_cast<long>(best_pos), best_t);
    length[best_s] = best_len;
    sold[best_t] = 1;
  }
  for (size_t s = 0; s < m; ++s)
    for (size_t t : route[s]) a.lists[s].push_back(tasks[t].id);
  return a;
}

}  // namespace allocation
}  // namespace coop_mapping
