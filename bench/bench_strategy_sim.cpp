// coop_sim speed (issue 11): the 60 x 20 m two-master case must run in <= 1 s wall.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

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

// The issue-11 target ratios on computer_center_60x20 (as make eval computes them), common
// start: "thesis" = eq. 4.5/4.7 with E^l, "nav" = E^l neutral (the baseline's information).
ss::SimResult simulateOn(const std::string& strategy, bool localizability, int slaves = 0,
                         const std::string& slave_strategy = "distributed",
                         const std::string& handover = "balanced") {
  ss::SimConfig c;
  c.handover = handover;
  c.world = "computer_center_60x20";
  c.master_strategy = strategy;
  c.masters = strategy == "single" ? 1 : 2;
  c.localizability = localizability;
  c.slaves = slaves;
  c.slave_strategy = slave_strategy;
  ss::SimResult r;
  std::string err;
  if (!ss::simulate(computerCenter(), c, &r, &err)) {
    std::fprintf(stderr, "bench_strategy_sim: %s\n", err.c_str());
    r.exploration_time_s = r.slave_time_s = std::nan("");
  }
  return r;
}

double run(const std::string& strategy, bool localizability, int slaves = 0,
           const std::string& slave_strategy = "distributed",
           const std::string& handover = "balanced") {
  const ss::SimResult r = simulateOn(strategy, localizability, slaves, slave_strategy, handover);
  return slaves > 0 ? r.slave_time_s : r.exploration_time_s;
}

// 5.4.1 case 2 for a perfect split of the single robot's walk between two masters from the
// same start: (T_nav / 2 + t_task (N / 2 + 1)) / T_1 = 0.5 + t_task / (2 T_1).
double perfectSplitBound(bool localizability) {
  const ss::SimResult r = simulateOn("single", localizability);
  if (r.robots.empty()) return std::nan("");
  const ss::SimConfig c;
  const auto& m = r.robots[0];
  return (0.5 * m.navigation_time_s + c.t_task * (0.5 * m.steps + 1)) / r.exploration_time_s;
}

double overlapOf(const std::string& strategy, bool localizability) {
  ss::SimConfig c;
  c.world = "computer_center_60x20";
  c.master_strategy = strategy;
  c.localizability = localizability;
  ss::SimResult r;
  std::string err;
  return ss::simulate(computerCenter(), c, &r, &err) ? r.overlap_ratio : std::nan("");
}

void _coop_sim_target_ratios(benchmark::State& state) {
  for (auto _ : state) {
    for (bool loc : {true, false}) {
      const std::string p = loc ? "coop_sim_" : "coop_sim_nav_";
      const double single = run("single", loc), nearest = run("nearest", loc);
      std::string best;
      double best_t = 1e18;
      for (const char* s : {"frontier", "subareas", "dynamic"}) {
        const double t = run(s, loc);
        if (t < best_t) {
          best_t = t;
          best = s;
        }
      }
      coop_bench::addFigure(p + "two_masters_vs_one_ratio", best_t / single);
      coop_bench::addFigure(p + "two_masters_vs_nearest_ratio", best_t / nearest);
      coop_bench::addFigure(p + "overlap_ratio", overlapOf(best, loc));
    }
    coop_bench::addFigure("coop_sim_nav_perfect_split_bound", perfectSplitBound(false));
    const double one = run("single", false, 1);
    // balanced handover (ours, the negotiator's default) and the thesis' 4.3.3 rule alone
    coop_bench::addFigure("coop_sim_three_slaves_vs_one_ratio", run("single", false, 3) / one);
    coop_bench::addFigure("coop_sim_three_slaves_prospect_handover_vs_one_ratio",
                          run("single", false, 3, "distributed", "prospect") / one);
    coop_bench::addFigure(
        "coop_sim_three_centralized_slaves_vs_one_ratio",
        run("single", false, 3, "centralized") / run("single", false, 1, "centralized"));
  }
}
BENCHMARK(_coop_sim_target_ratios)->Unit(benchmark::kMillisecond)->Iterations(1);
}  // namespace
