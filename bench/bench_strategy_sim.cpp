// coop_sim speed (issue 11): the 60 x 20 m two-master case must run in <= 1 s wall.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

#include "bench_main.h"
#include "coop_mapping/strategy_sim/simulator.h"

namespace ss = coop_mapping::strategy_sim;

namespace {
const coop_mapping::sim::World& computerCenter() {
  static const std::unique_ptr<coop_mapping::sim::World> w = [] {
    std::string err;
    auto l = coop_mapping::sim::World::load("computer_center_60x20", &err);
    if (!l) {
      std::fprintf(stderr, "bench_strategy_sim: %s\n", err.c_str());
      std::exit(1);
    }
    return std::make_unique<coop_mapping::sim::World>(std::move(*l));
  }();
  return *w;
}

// Two masters (sub-areas) + three distributed slaves on computer_center_60x20, whole run.
void coop_sim_ms_60x20(benchmark::State& state) {
  ss::SimConfig c;
  c.world = "computer_center_60x20";
  c.master_strategy = "subareas";
  c.slaves = 3;
  double explo = 0.0;
  for (auto _ : state) {
    ss::SimResult r;
    std::string err;
    if (!ss::simulate(computerCenter(), c, &r, &err)) state.SkipWithError(err.c_str());
    explo = r.exploration_time_s;
    benchmark::DoNotOptimize(r);
  }
  coop_bench::addFigure("coop_sim_sim_time_s_60x20", explo);
}
BENCHMARK(coop_sim_ms_60x20)->Unit(benchmark::kMillisecond)->Iterations(5);
}  // namespace
