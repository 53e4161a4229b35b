#!/usr/bin/env bash
# Scenario figures (issue 10): runs the demo (two_masters.launch on the default world, 2 masters
# x 2 slaves, headless) through scripts/run_demo.sh and writes a flat JSON file given as $1:
#   sim_speed_factor_demo   sim_time_total_s / wall_time_s of the run (summary.json)
#   demo_wall_time_s        wall seconds of the whole run
#   demo_sim_time_s         simulated seconds of the whole run
#   demo_coverage_ratio, demo_tasks_done, demo_tasks_total, demo_completed (1/0),
#   demo_model_error_mean_m, demo_protocol_lost
#   demo_load_avg_1min      the machine's 1-minute load average when the demo ended (2 cores
#                           shared: the factor follows the load)
# Run by scripts/run_bench.sh after the build. DEMO_ARGS / DEMO_TIMEOUT pass through.
set -eo pipefail
out="${1:?usage: bench_scenario.sh OUT.json}"
source "$(dirname "$0")/env.sh"
demo_out="$COOP_ROOT/out/bench/demo"
mkdir -p "$(dirname "$out")"
rm -f "$out"
DEMO_OUT="$demo_out" bash "$COOP_ROOT/scripts/run_demo.sh" >"$COOP_BUILD/bench_scenario.log" 2>&1 || true
if [ ! -s "$demo_out/summary.json" ]; then
  echo "bench_scenario: the demo wrote no summary.json (see $COOP_BUILD/bench_scenario.log)" >&2
  tail -n 20 "$COOP_BUILD/bench_scenario.log" >&2
  exit 1
fi
python3 - "$demo_out/summary.json" "$out" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
load = float(open("/proc/loadavg").read().split()[0])
fig = {
    "sim_speed_factor_demo": s.get("sim_speed_factor", 0.0),
    "demo_wall_time_s": s.get("wall_time_s", 0.0),
    "demo_sim_time_s": s.get("sim_time_total_s", 0.0),
    "demo_coverage_ratio": s.get("coverage_ratio", 0.0),
    "demo_tasks_done": s.get("tasks_done", 0),
    "demo_tasks_total": s.get("tasks_total", 0),
    "demo_completed": 1 if s.get("completed") else 0,
    "demo_model_error_mean_m": s.get("model_error_mean_m", 0.0),
    "demo_model_error_p95_m": s.get("model_error_p95_m", 0.0),
    "demo_wall_completeness": s.get("wall_completeness", 0.0),
    "demo_reachable_coverage": s.get("reachable_coverage", 0.0),
    "demo_reachable_coverage_free_only": s.get("reachable_coverage_free_only", 0.0),
    "demo_sim_time_exploration_s": s.get("sim_time_exploration_s", 0.0),
    "demo_fused_points": s.get("fused_points", 0),
    "demo_tasks_failed": s.get("tasks_failed", 0),
    "demo_protocol_lost": s.get("protocol", {}).get("lost", 0),
    "demo_load_avg_1min": load,
}
json.dump(fig, open(sys.argv[2], "w"), indent=1)
PY
cat "$out"
