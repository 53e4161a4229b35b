// main() for bench executables: runs Google Benchmark, then writes the figures as one flat
// JSON object to the file given by --figures=FILE (default: stdout).
#include "bench_main.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace coop_bench {
namespace {
std::map<std::string, double>& figures() {
  static std::map<std::string, double> f;
  return f;
}

bool endsWith(const std::string& s, const std::string& suf) {
  return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}

double unitScale(const std::string& name, bool* ok) {
  *ok = true;
  if (endsWith(name, "_ms")) return 1e3;
  if (endsWith(name, "_us")) return 1e6;
  if (endsWith(name, "_ns")) return 1e9;
  if (endsWith(name, "_s")) return 1.0;
  // Keys like "distance_transform_ms_1000x1000": the unit is a token inside the name.
  if (name.find("_ms_") != std::string::npos) return 1e3;
  if (name.find("_us_") != std::string::npos) return 1e6;
  if (name.find("_ns_") != std::string::npos) return 1e9;
  *ok = false;
  return 1.0;
}

class FigureReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& run : runs) {
      if (run.error_occurred) continue;
      std::string name = run.run_name.function_name;
      if (name.empty() || name[0] == '_') continue;
      // Keep only plain runs or the mean aggregate.
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name != "mean") continue;
      bool ok = false;
      const double scale = unitScale(name, &ok);
      if (ok && run.iterations > 0) {
        const double seconds = run.real_accumulated_time / static_cast<double>(run.iterations);
        figures()[name] = seconds * scale;
      }
      for (const auto& c : run.counters) {
        if (!c.first.empty() && c.first[0] != '_') figures()[c.first] = c.second.value;
      }
    }
  }
};
}  // namespace

void addFigure(const std::string& key, double value) { figures()[key] = value; }

}  // namespace coop_bench

int main(int argc, char** argv) {
  std::string out;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--figures=", 10) == 0) {
      out = argv[i] + 10;
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  coop_bench::FigureReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  std::string json = "{";
  bool first = true;
  for (const auto& kv : coop_bench::figures()) {
    if (!std::isfinite(kv.second)) continue;
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.6g", kv.second);
    json += (first ? "\n  \"" : ",\n  \"") + kv.first + "\": " + buf;
    first = false;
  }
  json += "\n}\n";
  if (out.empty()) {
    std::cout << json;
  } else {
    std::ofstream f(out);
    if (!f) {
      std::cerr << "bench: cannot write figures to " << out << "\n";
      return 1;
    }
    f << json;
  }
  return 0;
}
