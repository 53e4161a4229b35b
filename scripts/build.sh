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
# runs in) at configure time as the difference the devel setup makes to the environment. On a
# first build the devel space has no Python packages yet, so it records PYTHONPATH='' and
# rostest nodes that import coop_mapping.msg fail. Configure once more when it sets a
# PYTHONPATH without the devel space's (about 5 s).
cached="$COOP_BUILD/catkin_generated/setup_cached.sh"
bad_pythonpath() {
  grep -q "^export PYTHONPATH=" "$cached" &&
    ! grep -q "^export PYTHONPATH=.*$COOP_BUILD/devel/lib/python3/dist-packages" "$cached"
}
if [ -d "$COOP_BUILD/devel/lib/python3/dist-packages/coop_mapping" ] && [ -f "$cached" ] && bad_pythonpath; then
  cmake -S "$COOP_ROOT" -B "$COOP_BUILD" >>"$COOP_BUILD.cmake.log" 2>&1 \
    || { cat "$COOP_BUILD.cmake.log" >&2; echo "build: cmake re-configure failed" >&2; exit 1; }
  if bad_pythonpath; then
    echo "build: warning: $cached sets PYTHONPATH without the generated messages" >&2
  fi
fi
