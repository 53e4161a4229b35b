#!/usr/bin/env bash
# Builds Release and runs every bench_* executable, then merges all figures into
# out/bench/bench.json (one flat JSON object "name": number).
set -eo pipefail
source "$(dirname "$0")/env.sh"
BUILD_TYPE=Release bash "$COOP_ROOT/scripts/build.sh"
source "$COOP_BUILD/devel/setup.bash"
export ROS_PACKAGE_PATH="$COOP_ROOT:${ROS_PACKAGE_PATH:-}"
out="$COOP_ROOT/out/bench"
parts="$out/parts"
rm -rf "$parts"; mkdir -p "$parts"
bindir="$COOP_BUILD/devel/lib/coop_mapping/bench"
status=0
for b in "$bindir"/bench_*; do
  [ -x "$b" ] || continue
  name=$(basename "$b")
  echo "== $name"
  if ! "$b" --figures="$parts/$name.json" --benchmark_min_time=0.2 ${BENCH_ARGS:-}; then
    echo "bench: $name failed" >&2
    status=1
  fi
done
# Scripted figures (scenario, ROS throughput): any executable scripts/bench_*.sh writes JSON.
for s in "$COOP_ROOT"/scripts/bench_*.sh; do
  [ -f "$s" ] || continue
  name=$(basename "$s" .sh)
  echo "== $name"
  bash "$s" "$parts/$name.json" || { echo "bench: $name failed" >&2; status=1; }
done
python3 "$COOP_ROOT/scripts/merge_bench.py" "$parts" "$out/bench.json"
exit $status
