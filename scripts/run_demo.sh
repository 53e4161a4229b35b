#!/usr/bin/env bash
# make demo: builds, runs launch/two_masters.launch headless on the default world (2 masters x
# 2 slaves) until the scenario monitor ends it, and checks out/demo/summary.json.
# Extra roslaunch args may be given: make demo DEMO_ARGS="world:=lab_20x20 slaves_per_master:=1"
set -eo pipefail
source "$(dirname "$0")/env.sh"
# DEMO_BUILD=0 skips the build (repeated runs of an already built tree).
if [ "${DEMO_BUILD:-1}" != 0 ]; then bash "$COOP_ROOT/scripts/build.sh"; fi
source "$COOP_BUILD/devel/setup.bash"
export ROS_PACKAGE_PATH="$COOP_ROOT:${ROS_PACKAGE_PATH:-}"
out="${DEMO_OUT:-$COOP_ROOT/out/demo}"
rm -rf "$out"
mkdir -p "$out"
# Perception (stereo rendering + features + EKF on both masters) cannot keep 20x real time on
# two cores: the demo runs without it (true map -> odom, exact odometry; doc/scenario.md).
# The fast setting: 0.1 s steps (every node wakes for each /clock message: 400 a second at 40x instead
# of 800 with 0.05 s; the drivers, the masters' control and the laser all run at 10 Hz sim) and
# lock-step (two_masters.launch lock_step:=true): real_time_factor 40 is a maximum, sim_clock
# holds while a robot's cmd_vel is late, so a loaded machine slows the run instead of the
# drivers stopping on stale commands (at a fixed 20x the masters got "stuck": doc/scenario.md).
# DEMO_ARGS come later and override, e.g. DEMO_ARGS="perception:=true real_time_factor:=5".
# The fast setting (0.1 s steps, at most 40x) is the default since the drivers are in the
# lock-step too (two_masters.launch lock_step_drivers: every odete_sim's odom and the slaves'
# rosi/lines hold the clock): with only the controllers' cmd_vel watched, starved drivers let
# their robots fall behind the clock, the masters failed "stuck", blacklisted the last corridor
# ends and ended at coverage 0.57-0.71 (doc/scenario.md, session 5).
# nodelets:=true: the 29 C++ nodes run as nodelets of one manager process (src/ros/nodelets.cpp):
# with ~31 processes the machine spent half its time in the kernel delivering /clock and the
# drivers' messages between processes and the factor stayed at 8-11x; as nodelets it is 30-38x
# (doc/scenario.md "Nodelets"). DEMO_DEFAULT_ARGS replaces these defaults.
demo_defaults="${DEMO_DEFAULT_ARGS-perception:=false clock_step:=0.1 real_time_factor:=40 lock_step_drivers:=true nodelets:=true view_planning:=true}"
echo "demo: roslaunch coop_mapping two_masters.launch $demo_defaults ${DEMO_ARGS:-} (log: $out/roslaunch.log)"
echo "demo: load average at the start $(cut -d' ' -f1-3 /proc/loadavg) (2 cores shared: figures depend on it)"
demo_start=$(date +%s)
set +e
# A free port so a demo does not collide with another ROS master on 11311.
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://${ROS_HOSTNAME:-localhost}:$port"
# shellcheck disable=SC2086
timeout --signal=INT --kill-after=20 "${DEMO_TIMEOUT:-900}" \
  roslaunch -p "$port" coop_mapping two_masters.launch out_dir:="$out" $demo_defaults ${DEMO_ARGS:-} "$@" \
  >"$out/roslaunch.log" 2>&1 &
pid=$!
# Progress lines of the scenario monitor while it runs.
tail -n +1 -F "$out/roslaunch.log" 2>/dev/null | grep --line-buffered -E "scenario_monitor|FATAL|REQUIRED" &
tailpid=$!
wait $pid
rc=$?
kill $tailpid 2>/dev/null
set -e
echo "demo: roslaunch exit $rc after $(( $(date +%s) - demo_start )) s wall (start-up included), load average $(cut -d' ' -f1-3 /proc/loadavg)"
if [ ! -f "$out/summary.json" ]; then
  echo "demo: no summary.json written (roslaunch exit $rc; see $out/roslaunch.log)" >&2
  exit 1
fi
python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
keys = ["world", "coverage_ratio", "reachable_coverage", "tasks_done", "tasks_total",
        "landmarks_mapped", "landmarks_true", "fused_points", "wall_completeness",
        "model_error_mean_m", "model_error_p95_m", "sim_time_total_s", "wall_time_s",
        "sim_speed_factor"]
print("demo: " + ", ".join(f"{k}={s.get(k)}" for k in keys) + f", lost={s.get('protocol', {}).get('lost')}")
if not s.get("completed"):
    print("demo: run incomplete: " + str(s.get("reason")), file=sys.stderr)
    sys.exit(2)
PY
echo "demo: outputs in $out"
ls "$out"
