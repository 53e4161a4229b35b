#!/usr/bin/env bash
# make demo: builds, then runs the end-to-end pieces that exist so far and writes out/demo/.
# The full two-master / n-slave scenario arrives with its issue; until then this script says
# exactly what ran and what is missing, and exits non-zero (it does not pretend).
set -eo pipefail
source "$(dirname "$0")/env.sh"
bash "$COOP_ROOT/scripts/build.sh"
source "$COOP_BUILD/devel/setup.bash"
export ROS_PACKAGE_PATH="$COOP_ROOT:${ROS_PACKAGE_PATH:-}"
out="$COOP_ROOT/out/demo"
mkdir -p "$out"
if [ -f "$COOP_ROOT/launch/two_masters.launch" ]; then
  exec roslaunch coop_mapping two_masters.launch out_dir:="$out" "$@"
fi
echo "demo: bringing up the robot descriptions of master1 and slave1 (5 s)"
roslaunch coop_mapping robot_description.launch type:=master ns:=master1 >"$out/roslaunch.log" 2>&1 &
pid=$!
sleep 5
kill -INT $pid 2>/dev/null || true
wait $pid 2>/dev/null || true
echo "demo: the two-master scenario (launch/two_masters.launch) is not built yet" >&2
exit 3
