#!/usr/bin/env bash
# ROS figures of the coordinator (issue 4) on loopback: writes a flat JSON file given as $1
# (coordinator_pos_msgs_per_s, coordinator_p50_latency_ms, raw_topic_msgs_per_s,
# coordinator_cloud48k_ms, ...). Run by scripts/run_bench.sh after the build.
set -eo pipefail
out="${1:?usage: bench_protocol.sh OUT.json}"
source "$(dirname "$0")/env.sh"
[ -x "$COOP_BUILD/devel/lib/coop_mapping/coordinator_bench" ] || { echo "bench_protocol: coordinator_bench not built" >&2; exit 1; }
# Own master on a port of our own so a running roscore is not disturbed.
port=$((12000 + RANDOM % 2000))
export ROS_MASTER_URI="http://localhost:$port"
mkdir -p "$(dirname "$out")"
rm -f "$out"
timeout 180 roslaunch -p "$port" coop_mapping coordinator_bench.launch out:="$(realpath -m "$out")" \
  >"$COOP_BUILD/bench_protocol.log" 2>&1 || true
if [ ! -s "$out" ]; then
  echo "bench_protocol: no figures written (see $COOP_BUILD/bench_protocol.log)" >&2
  tail -n 20 "$COOP_BUILD/bench_protocol.log" >&2
  exit 1
fi
cat "$out"
