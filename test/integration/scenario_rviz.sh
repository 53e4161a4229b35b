#!/usr/bin/env bash
# rviz render check (issue 10: "config/rviz/two_masters.rviz ... check it renders"): the small
# scenario (lab_20x20, 2 masters x 1 slave, perception off) with rviz:=true on a virtual X
# display (xvfb-run, Mesa llvmpipe), a screenshot every few seconds (ImageMagick `import`).
# Checks: rviz lives to the end of the run; the run ends with its summary; the last frame before the end
# differs from the first (empty) frame over a large part of the 3D view (grids, robots, plans
# and the fused cloud were drawn), shows the explored free space of the fused grid and many
# colours; a complete run ends quietly (no "has died" in roslaunch's log). The frames are kept
# as scenario_rviz_{first,last}.png beside the JUnit file ($1).
# Needs rviz, xvfb, xauth, imagemagick, libgl1-mesa-dri, python3-pil (scripts/install_deps.sh).
set -u
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
XML="${1:-${COOP_BUILD:-$ROOT/build}/test_results/coop_mapping/scenario_rviz.xml}"
# shellcheck source=netns_lib.sh
source "$ROOT/test/integration/netns_lib.sh"  # JUnit helpers (check, report, wait_for)
netns_init scenario_rviz "$XML"
WORK=$(mktemp -d /tmp/scenario_rviz.XXXXXX)
abort() { check "${1}" "${2}"; report; echo "scenario_rviz: logs kept in $WORK" >&2; exit 1; }
WALL_LIMIT=${SCENARIO_RVIZ_WALL:-420}
for c in xvfb-run import rviz /usr/bin/python3; do
  command -v "$c" >/dev/null || abort setup "$c not installed (run scripts/install_deps.sh)"
done
/usr/bin/python3 -c 'import PIL' 2>/dev/null || abort setup "python3-pil not installed"
: "${COOP_BUILD:=$ROOT/build}"
[ -f "$COOP_BUILD/devel/setup.bash" ] || abort setup "no devel space in $COOP_BUILD"

# rviz writes to HOME and the XDG dirs: keep them in the test's temp dir.
mkdir -p "$WORK/home" "$WORK/cache" "$WORK/run" "$WORK/shots" && chmod 700 "$WORK/run"
# A ROS master of its own on a free port (not 11311: another run may be using it).
PORT=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
cat >"$WORK/run.sh" <<RUN
export HOME="$WORK/home" XDG_CACHE_HOME="$WORK/cache" XDG_RUNTIME_DIR="$WORK/run"
export ROS_MASTER_URI="http://localhost:$PORT"
source "$ROOT/scripts/env.sh"
export ROS_HOME="$WORK/ros_home" ROS_LOG_DIR="$WORK/ros_home/log"
roslaunch -p $PORT coop_mapping two_masters.launch world:=lab_20x20 slaves_per_master:=1 perception:=false \\
  nodelets:=true clock_step:=0.1 lock_step_drivers:=true \\
  rviz:=true rviz_fps:=5 real_time_factor:=5.0 timeout:=900 out_dir:="$WORK/out" >"$WORK/roslaunch.log" 2>&1 &
L=\$!
n=0
start=\$(date +%s)
while kill -0 \$L 2>/dev/null && [ \$(( \$(date +%s) - start )) -lt $WALL_LIMIT ]; do
  sleep 4
  import -window root "$WORK/shots/\$(printf %04d \$n).png" 2>/dev/null
  n=\$((n + 1))
done
kill -INT \$L 2>/dev/null
wait \$L
RUN
# A free display number of its own (-a), a screen as large as the config's window.
COOP_BUILD="$COOP_BUILD" PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH" \
  timeout $((WALL_LIMIT + 60)) xvfb-run -a -s "-screen 0 1280x800x24" bash "$WORK/run.sh" >"$WORK/xvfb.log" 2>&1

if grep -q "\[rviz-[0-9]*\] process has died" "$WORK/roslaunch.log"; then
  check rviz_runs_to_the_end "rviz died: $(grep -m1 'rviz-[0-9]*\] process has died' "$WORK/roslaunch.log" | cut -c1-200)"
elif ! grep -q "process\[rviz-[0-9]*\]: started" "$WORK/roslaunch.log"; then
  check rviz_runs_to_the_end "rviz never started (see $WORK/roslaunch.log)"
else
  check rviz_runs_to_the_end ""
fi
# The run has to complete (every task scanned) with its outputs, rviz or not. It runs with
# make demo's setting (nodelets, 0.1 s steps, the drivers in the lock-step) at <= 5x: rviz's
# software rendering takes most of a core, and with the clock watching only cmd_vel the
# starved drivers fell behind it (doc/scenario.md "Speed of the demo"): the fresh-clone runs
# ended on the 900 s sim timeout with tasks 1/2. Now a starved driver holds the clock.
msg=$(/usr/bin/python3 - "$WORK/out/summary.json" <<'PY'
import json, sys
try:
    s = json.load(open(sys.argv[1]))
except Exception as e:
    print("no summary.json: %s" % e); sys.exit(0)
sys.stderr.write("scenario_rviz: run completed %s (%s), tasks %s/%s\n" % (
    s.get("completed"), s.get("reason"), s.get("tasks_done"), s.get("tasks_total")))
bad = []
if "coverage_ratio" not in s: bad.append("summary without coverage_ratio")
if not s.get("completed"): bad.append("not completed (%s)" % s.get("reason"))
if s.get("tasks_done", 0) != s.get("tasks_total", -1) or s.get("tasks_total", 0) < 1:
    bad.append("tasks %s/%s" % (s.get("tasks_done"), s.get("tasks_total")))
print("; ".join(bad))
PY
)
check run_ends_with_outputs "$msg"

# A complete run ends the launch quietly (scenario_monitor ~end_launch): its INFO line, then
# roslaunch's own shutdown, no "has died" (the REQUIRED banner read as a crash).
if [ -z "$msg" ]; then
  died=$(grep -m1 "has died" "$WORK/roslaunch.log" | cut -c1-200)
  if [ -n "$died" ]; then
    check quiet_end "a complete run ended with: $died"
  elif ! grep -q "scenario_monitor: run complete, outputs in .*; ending the launch" "$WORK/roslaunch.log"; then
    check quiet_end "no 'run complete ... ending the launch' line from scenario_monitor"
  else
    check quiet_end ""
  fi
fi

# The 3D view of the config's 1280 x 800 window: right of the left dock, below the tool bar.
msg=$(/usr/bin/python3 - "$WORK/shots" "$(dirname "$XML")" <<'PY'
import glob, os, shutil, sys
from PIL import Image, ImageChops
shots = sorted(glob.glob(os.path.join(sys.argv[1], "*.png")))
def content(path):  # a frame where the rviz window is up: not one flat colour
    try:
        im = Image.open(path).convert("RGB")
    except Exception:
        return None
    return im if len(im.getcolors(1 << 24) or []) > 20 else None
frames = [(p, content(p)) for p in shots]
frames = [(p, im) for p, im in frames if im is not None]
if len(frames) < 2:
    print("fewer than two rviz frames in %d screenshots" % len(shots)); sys.exit(0)
(first_p, first), (last_p, last) = frames[0], frames[-1]
for name, p in (("first", first_p), ("last", last_p)):
    shutil.copy(p, os.path.join(sys.argv[2], "scenario_rviz_%s.png" % name))
box = (370, 70, 1260, 765)
a, b = first.crop(box), last.crop(box)
n = a.size[0] * a.size[1]
diff = ImageChops.difference(a, b).convert("L").point(lambda v: 255 if v > 24 else 0)
changed = diff.histogram()[255] / n
px = list(b.getdata())
# rviz's Map display: free cells light grey (value 0 -> ~(180..210) grey), occupied dark
free = sum(1 for r, g, bl in px if 150 <= r <= 230 and abs(r - g) < 8 and abs(g - bl) < 8) / n
colours = len(b.getcolors(1 << 24) or [])
bad = []
if changed < 0.10: bad.append("only %.1f %% of the 3D view changed from the first frame" % (100 * changed))
if free < 0.05: bad.append("the fused grid's free space covers %.1f %% of the view" % (100 * free))
if colours < 100: bad.append("%d colours in the view" % colours)
sys.stderr.write("scenario_rviz: %d frames, view changed %.1f %%, free grey %.1f %%, %d colours\n" % (
    len(frames), 100 * changed, 100 * free, colours))
print("; ".join(bad))
PY
)
check rviz_draws_the_maps "$msg"

if report; then
  rm -rf "$WORK"
else
  echo "scenario_rviz: logs kept in $WORK" >&2
  exit 1
fi
