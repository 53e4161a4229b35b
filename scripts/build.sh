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
