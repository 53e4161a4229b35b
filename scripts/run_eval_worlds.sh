#!/usr/bin/env bash
# make eval-worlds (issue 18, doc/eval.md): the scenario (2 masters x 2 slaves, perception
# off, make demo's speed settings) on every built-in world and every world of the real-map
# folder, or on WORLDS="a.yaml b.yaml" (paths or built-in names), one at a time; model_eval
# on each run's outputs against the true floor plan; coop_sim with the single / nearest /
# dynamic master strategies on the same worlds. Writes out/eval_worlds/:
#   table.md, table.csv               one row per world (scenario + model_eval)
#   table_coop_sim.md, .csv           one row per world and strategy (coop_sim's own figures)
#   <world>/                          the run's outputs (summary.json, exploration.png,
#                                     model_eval.json, coop_sim_<strategy>.json, roslaunch.log)
# Environment: WORLDS, EVAL_BUILD=0 (skip the build), EVAL_OUT (output folder), EVAL_REAL_DIR
# (real-map folder, default ../shared/worlds/real next to the repository), EVAL_ARGS (extra
# roslaunch args for every run), EVAL_TIMEOUT (wall s per run, default 1800), EVAL_SIM=0
# (skip coop_sim), EVAL_SCENARIO=0 (skip the ROS runs: model_eval and the tables from the
# runs already in the output folder).
set -eo pipefail
source "$(dirname "$0")/env.sh"
if [ "${EVAL_BUILD:-1}" != 0 ]; then bash "$COOP_ROOT/scripts/build.sh"; fi
source "$COOP_BUILD/devel/setup.bash"
bin="$COOP_BUILD/devel/lib/coop_mapping"
out="${EVAL_OUT:-$COOP_ROOT/out/eval_worlds}"
mkdir -p "$out"
for b in model_eval coop_sim; do
  [ -x "$bin/$b" ] || { echo "eval-worlds: $bin/$b is not built" >&2; exit 1; }
done

# The real-map folder: ../shared/worlds/real next to the repository (for a git worktree, next
# to the main checkout).
real_dir="${EVAL_REAL_DIR:-}"
if [ -z "$real_dir" ]; then
  real_dir="$COOP_ROOT/../shared/worlds/real"
  if [ ! -d "$real_dir" ]; then
    common="$(git -C "$COOP_ROOT" rev-parse --path-format=absolute --git-common-dir 2>/dev/null || true)"
    [ -n "$common" ] && real_dir="$(dirname "$common")/../shared/worlds/real"
  fi
fi
if [ -n "${WORLDS:-}" ]; then
  read -r -a worlds <<<"$WORLDS"
else
  worlds=()
  for f in "$COOP_ROOT"/config/worlds/*.world.yaml; do worlds+=("$(basename "$f" .world.yaml)"); done
  if [ -d "$real_dir" ]; then
    for f in "$real_dir"/*.world.yaml; do worlds+=("$f"); done
  else
    echo "eval-worlds: no real-map folder $real_dir (set EVAL_REAL_DIR); built-in worlds only" >&2
  fi
fi
[ "${#worlds[@]}" -gt 0 ] || { echo "eval-worlds: no world to run" >&2; exit 1; }

for w in "${worlds[@]}"; do
  # A built-in name stays a name (the launch file sizes the grid by name); a file is made
  # absolute (the nodes run in ROS_HOME).
  if [ -f "$w" ]; then
    arg="$(cd "$(dirname "$w")" && pwd)/$(basename "$w")"
    name="$(basename "$w" .yaml)"
    name="${name%.world}"
  elif [ -f "$COOP_ROOT/config/worlds/$w.world.yaml" ]; then
    arg="$w"
    name="$w"
  else
    echo "eval-worlds: no such world: $w" >&2
    exit 1
  fi
  run="$out/$name"
  echo "eval-worlds: === $name ($arg)"
  if [ "${EVAL_SCENARIO:-1}" != 0 ]; then
    start=$(date +%s)
    set +e
    DEMO_BUILD=0 DEMO_OUT="$run" DEMO_TIMEOUT="${EVAL_TIMEOUT:-1800}" \
      DEMO_ARGS="world:=$arg slaves_per_master:=2 ${EVAL_ARGS:-}" bash "$COOP_ROOT/scripts/run_demo.sh" \
      | grep -E "^demo: |scenario_monitor: (run |wrote)" || true
    set -e
    echo "eval-worlds: $name: scenario took $(( $(date +%s) - start )) s wall"
    # The masters' "done" lines (their INFO output goes to the ROS log, not roslaunch.log).
    grep -ahE "master_explorer [A-Za-z0-9_]+: .*done" "$ROS_LOG_DIR"/latest/rosout.log 2>/dev/null \
      >"$run/masters_done.log" || true
  fi
  # model_eval on the run's outputs (also with EVAL_SCENARIO=0: an earlier run's folder).
  if [ -f "$run/summary.json" ]; then
    margs=(--world "$arg" --json "$run/model_eval.json")
    [ -f "$run/global_map.pcd" ] && margs+=(--cloud "$run/global_map.pcd")
    [ -f "$run/grid.yaml" ] && margs+=(--grid "$run/grid.yaml")
    for g in "$run"/grid_master*.yaml; do [ -f "$g" ] && margs+=(--master-grid "$g"); done
    rm -f "$run/model_eval.json"
    "$bin/model_eval" "${margs[@]}" || echo "eval-worlds: $name: model_eval failed" >&2
  fi
  if [ "${EVAL_SIM:-1}" != 0 ]; then
    mkdir -p "$run"
    for s in single nearest dynamic; do
      if ! "$bin/coop_sim" --world "$arg" --master-strategy "$s" --slaves 4 >"$run/coop_sim_$s.json" 2>"$run/coop_sim_$s.err"; then
        echo "eval-worlds: $name: coop_sim $s failed: $(head -1 "$run/coop_sim_$s.err")" >&2
        rm -f "$run/coop_sim_$s.json"
      fi
    done
  fi
done

python3 - "$out" "${worlds[@]}" <<'PY'
import csv, json, os, re, sys

out, worlds = sys.argv[1], sys.argv[2:]

def name_of(w):
    b = os.path.basename(w)
    for suf in (".yaml", ".world"):
        if b.endswith(suf):
            b = b[: -len(suf)]
    return b

def load(p):
    try:
        with open(p) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}

def fmt(v, nd=3):
    if v is None or v == "":
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)

def done_reasons(log):
    # The masters' last "... done" line each (master_explorer <name>: <why>).
    last = {}
    try:
        with open(log, errors="replace") as f:
            for line in f:
                m = re.search(r"master_explorer (\w+): (.*done[^\x1b]*)", line)
                if m:
                    last[m.group(1)] = m.group(2).strip()
    except OSError:
        pass
    return "; ".join(f"{k}: {v}" for k, v in sorted(last.items()))

cols = ["world", "reachable_coverage", "reachable_coverage_free_only", "exploration_sim_s", "overlap", "tasks", "wall_completeness",
        "model_error_mean_m", "model_error_p95_m", "wall_points_per_m2", "wall_time_s", "completed",
        "done_reason"]
rows = []
for w in worlds:
    n = name_of(w)
    s = load(os.path.join(out, n, "summary.json"))
    e = load(os.path.join(out, n, "model_eval.json"))
    if not s and not e:
        continue
    reason = s.get("reason", "no summary.json")
    masters = done_reasons(os.path.join(out, n, "masters_done.log"))
    rows.append({
        "world": n,
        "reachable_coverage": e.get("reachable_coverage"),
        "reachable_coverage_free_only": e.get("reachable_coverage_free_only"),
        "exploration_sim_s": s.get("sim_time_exploration_s"),
        # Ray cast from each master's true path on the true plan (summary.json overlap_ratio):
        # the masters' own grids hold the peer's edge maps, so their overlap is close to 1.
        "overlap": s.get("overlap_ratio"),
        "tasks": f"{s.get('tasks_done')}/{s.get('tasks_total')}" if s else "",
        "wall_completeness": e.get("wall_completeness"),
        "model_error_mean_m": e.get("model_error_mean_m"),
        "model_error_p95_m": e.get("model_error_p95_m"),
        "wall_points_per_m2": e.get("wall_points_per_m2"),
        "wall_time_s": s.get("wall_time_s"),
        "completed": s.get("completed", False),
        "done_reason": reason + (f" ({masters})" if masters else ""),
    })

def write(base, cols, rows, nds):
    if not rows:
        return
    with open(base + ".csv", "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=cols)
        wr.writeheader()
        for r in rows:
            wr.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in cols})
    with open(base + ".md", "w") as f:
        f.write("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n")
        for r in rows:
            f.write("| " + " | ".join(fmt(r.get(k), nds.get(k, 3)).replace("|", "/") for k in cols) + " |\n")
    print(open(base + ".md").read())

write(os.path.join(out, "table"), cols, rows,
      {"exploration_sim_s": 0, "wall_time_s": 0, "wall_points_per_m2": 0})

scols = ["world", "strategy", "masters", "slaves", "coverage", "exploration_time_s", "total_time_s",
         "overlap_ratio", "tasks"]
srows = []
for w in worlds:
    n = name_of(w)
    for st in ("single", "nearest", "dynamic"):
        r = load(os.path.join(out, n, f"coop_sim_{st}.json"))
        if r:
            srows.append({"world": n, "strategy": st, **{k: r.get(k) for k in scols[2:]}})
write(os.path.join(out, "table_coop_sim"), scols, srows, {"exploration_time_s": 0, "total_time_s": 0})
PY
echo "eval-worlds: tables in $out"
