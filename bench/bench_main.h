// Shared main() of every bench_<name> executable (see bench_main.cpp).
//
// Figures: a benchmark whose name is a bench.json key with a unit suffix (_ms, _us, _ns,
// _s, or _ms_/_us_ inside the name as in distance_transform_ms_1000x1000) reports its mean
// real time per iteration in that unit; user counters whose names are
// keys are reported as they are. Benchmarks whose names start with '_' are not reported.
// Extra figures computed outside Google Benchmark (accuracies, ratios) are added with
// coop_bench::addFigure().
#pragma once

#include <string>

namespace coop_bench {
/// @brief Adds (or overwrites) one figure of this executable's output.
void addFigure(const std::string& key, double value);
}  // namespace coop_bench
