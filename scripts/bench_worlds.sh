#!/usr/bin/env bash
# make bench: the scenario (2 masters x 2 slaves, perception off, make demo's speed setting) on
# the real building maps of ../shared/worlds/real (issue 18/19) through scripts/run_eval_worlds.sh
# (model_eval from the true floor plan), as flat keys world_<name>_{coverage, exploration_s,
# overlap, wall_completeness, completed, wall_s}. BENCH_WORLDS=0 skips it; BENCH_WORLDS="a.yaml"
# picks the worlds. Several minutes of wall time per world.
set -eo pipefail
out="${1:?usage: bench_worlds.sh OUT.json}"
source "$(dirname "$0")/env.sh"
rm -f "$out"
real_dir="${EVAL_REAL_DIR:-$COOP_ROOT/../shared/worlds/real}"
if [ "${BENCH_WORLDS:-}" = 0 ]; then echo '{}' >"$out"; exit 0; fi
worlds="${BENCH_WORLDS:-$(ls "$real_dir"/*.world.yaml 2>/dev/null | tr '\n' ' ')}"
if [ -z "$worlds" ]; then
  echo "bench_worlds: no real maps in $real_dir (set EVAL_REAL_DIR)" >&2
  echo '{}' >"$out"
  exit 0
fi
eval_out="$COOP_ROOT/out/bench/worlds"
EVAL_BUILD=0 EVAL_SIM=0 EVAL_OUT="$eval_out" WORLDS="$worlds" EVAL_TIMEOUT="${EVAL_TIMEOUT:-600}" \
  bash "$COOP_ROOT/scripts/run_eval_worlds.sh" >"$COOP_BUILD/bench_worlds.log" 2>&1 || true
python3 - "$eval_out/table.csv" "$out" <<'PY'
import csv, json, sys
fig = {}
try:
    rows = list(csv.DictReader(open(sys.argv[1])))
except OSError:
    rows = []
def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None
for r in rows:
    n = r["world"]
    for key, col in (("coverage", "reachable_coverage"),
                     ("coverage_free_only", "reachable_coverage_free_only"),
                     ("exploration_s", "exploration_sim_s"),
                     ("overlap", "overlap"), ("wall_completeness", "wall_completeness"),
                     ("wall_s", "wall_time_s")):
        v = num(r.get(col))
        if v is not None:
            fig[f"world_{n}_{key}"] = v
    fig[f"world_{n}_completed"] = 1 if r.get("completed") in ("yes", "True", "true", "1") else 0
json.dump(fig, open(sys.argv[2], "w"), indent=1)
PY
