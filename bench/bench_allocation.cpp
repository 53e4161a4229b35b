// Allocation speed (Alg. 5.2 / 5.3 with 20 slaves and 200 tasks) and quality: mean makespan /
// exhaustive optimum on random small instances for both strategies, their v1 variants and
// the Hungarian and auction baselines (thesis 5.5, 7.1.2).
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "../test/unit/allocation_instances.h"
#include "bench_main.h"
#include "coop_mapping/allocation/allocation.h"
#include "coop_mapping/allocation/baselines.h"

namespace a = coop_mapping::allocation;

namespace {
struct Big {
  std::vector<a::AllocTask> tasks;
  std::vector<a::AllocSlave> slaves;
  a::AllocationParams params;
  Big() {
    std::mt19937 rng(20200);
    a::testing::randomInstance(&rng, 200, 20, 60.0, 20.0, &tasks, &slaves);
    params.sensor_range = 3.0;
    params.exploration_start = {0.5, 0.5};
  }
};
const Big& big() {
  static const Big b;
  return b;
}

// The keys end in "_20x200", not in a unit suffix, so the mean wall time per iteration is
// reported as a counter of that name (ms).
template <typename F>
void timed(benchmark::State& state, const char* key, F&& f) {
  double total_ms = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters[key] = total_ms / static_cast<double>(state.iterations());
}
}  // namespace

static void allocation_centralized_20x200(benchmark::State& state) {
  const Big& b = big();
  timed(state, "allocation_centralized_ms_20x200",
        [&] { benchmark::DoNotOptimize(a::allocateCentralized(b.tasks, b.slaves, b.params)); });
}
BENCHMARK(allocation_centralized_20x200)->Unit(benchmark::kMillisecond);

static void allocation_distributed_20x200(benchmark::State& state) {
  const Big& b = big();
  timed(state, "allocation_distributed_ms_20x200",
        [&] { benchmark::DoNotOptimize(a::allocateDistributed(b.tasks, b.slaves, b.params)); });
}
BENCHMARK(allocation_distributed_20x200)->Unit(benchmark::kMillisecond);

// Both strategies back to back: the single key (<= 10 ms).
static void allocation_both_20x200(benchmark::State& state) {
  const Big& b = big();
  timed(state, "allocation_ms_20x200", [&] {
    benchmark::DoNotOptimize(a::allocateCentralized(b.tasks, b.slaves, b.params));
    benchmark::DoNotOptimize(a::allocateDistributed(b.tasks, b.slaves, b.params));
  });
}
BENCHMARK(allocation_both_20x200)->Unit(benchmark::kMillisecond);

// Quality: 200 random instances of 6-10 tasks and 2-3 slaves in a 15 x 15 m room, slaves at
// 0.5 m/s, 30 s per scan; mean over instances of makespan / exhaustive optimum.
static void _allocation_makespan_ratios(benchmark::State& state) {
  for (auto _ : state) {
    std::mt19937 rng(4242);
    a::MakespanParams mp;
    mp.scan_time = 30.0;
    const int n = 200;
    double sums[6] = {0, 0, 0, 0, 0, 0};
    for (int k = 0; k < n; ++k) {
      std::vector<a::AllocTask> tasks;
      std::vector<a::AllocSlave> slaves;
      a::testing::randomInstance(&rng, 6 + k % 5, 2 + k % 2, 15.0, 15.0, &tasks, &slaves);
      a::AllocationParams p;
      p.sensor_range = 2.0;
      p.exploration_start = {0.5, 0.5};
      double opt = 0.0;
      a::optimalAssignment(tasks, slaves, mp, &opt);
      const a::Assignment as[6] = {
          a::allocateCentralized(tasks, slaves, p),   a::allocateDistributed(tasks, slaves, p),
          a::allocateCentralizedV1(tasks, slaves, p), a::allocateDistributedV1(tasks, slaves, p),
          a::hungarianAssignment(tasks, slaves, p),   a::greedyAuction(tasks, slaves, mp)};
      for (int i = 0; i < 6; ++i)
        sums[i] += a::evaluateMakespan(as[i], tasks, slaves, mp).makespan / opt;
    }
    const char* keys[6] = {
        "allocation_makespan_ratio_centralized",    "allocation_makespan_ratio_distributed",
        "allocation_makespan_ratio_centralized_v1", "allocation_makespan_ratio_distributed_v1",
        "allocation_makespan_ratio_hungarian",      "allocation_makespan_ratio_auction"};
    for (int i = 0; i < 6; ++i) coop_bench::addFigure(keys[i], sums[i] / n);
  }
}
BENCHMARK(_allocation_makespan_ratios)->Iterations(1)->Unit(benchmark::kMillisecond);
