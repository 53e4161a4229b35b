#!/usr/bin/env bash
# Configures (once) and builds the package into build/ (Release by default, -j2).
# Usage: scripts/build.sh [extra make targets...]   e.g. scripts/build.sh tests
set -eo pipefail
source "$(dirname "$0")/env.sh"
BUILD_TYPE="${BUILD_TYPE:-Release}"
JOBS="${JOBS:-2}"
# Configure every time (about 5 s): msg/, srv/ and domain fragments may have new files.
mkdir -p "$COOP_BUILD"
if true; then
  cmake -S "$COOP_ROOT" -B "$COOP_BUILD" -DCMAKE_BUILD_TYPE="$BUILD_TYPE" \
    -DCATKIN_ENABLE_TESTING=ON -DCATKIN_DEVEL_PREFIX="$COOP_BUILD/devel" >"$COOP_BUILD.cmake.log" 2>&1 \
    || { cat "$COOP_BUILD.cmake.log" >&2; echo "build: cmake configure failed" >&2; exit 1; }
fi
# COOP_TARGETS replaces "all" (helpers building one domain in their own COOP_BUILD dir).
# shellcheck disable=SC2086
make -C "$COOP_BUILD" -j"$JOBS" --no-print-directory ${COOP_TARGETS:-all} "$@"
# catkin writes the test environment (catkin_generated/setup_cached.sh, which every rostest
# runs in) at configure time, with the devel space's Python path only if that existed before
# the configure: after a first build its PYTHONPATH is empty, and rostest nodes that import
# coop_mapping.msg fail. Configure once more when the path is missing (about 5 s).
cached="$COOP_BUILD/catkin_generated/setup_cached.sh"
if [ -d "$COOP_BUILD/devel/lib/python3/dist-packages/coop_mapping" ] && [ -f "$cached" ] &&
   ! grep -q "^export PYTHONPATH=.*$COOP_BUILD/devel/lib/python3/dist-packages" "$cached"; then
  cmake -S "$COOP_ROOT" -B "$COOP_BUILD" >>"$COOP_BUILD.cmake.log" 2>&1 \
    || { cat "$COOP_BUILD.cmake.log" >&2; echo "build: cmake re-configure failed" >&2; exit 1; }
  grep -q "^export PYTHONPATH=.*$COOP_BUILD/devel/lib/python3/dist-packages" "$cached" ||
    echo "build: warning: $cached has no PYTHONPATH to the generated messages" >&2
fi
