#!/usr/bin/env bash
# Builds and runs every gtest and rostest; prints "N passed, M failed"; exits non-zero on any
# failure. (catkin's run_tests exits 0 even when tests fail: we gate on catkin_test_results.)
set -o pipefail
source "$(dirname "$0")/env.sh"
bash "$COOP_ROOT/scripts/build.sh" tests || { echo "0 passed, 1 failed"; echo "test: build failed" >&2; exit 1; }
source "$COOP_BUILD/devel/setup.bash"
export ROS_PACKAGE_PATH="$COOP_ROOT:${ROS_PACKAGE_PATH:-}"
rm -rf "$COOP_BUILD/test_results" "$ROS_HOME/test_results"
log="$COOP_BUILD/run_tests.log"
# -j1: rostests each start their own master; running them one at a time keeps ports free.
make -C "$COOP_BUILD" -j1 --no-print-directory run_tests >"$log" 2>&1
make_rc=$?
summary=$(catkin_test_results "$COOP_BUILD/test_results" 2>&1)
rc=$?
echo "$summary" | grep -v "^Skipping" | tail -n 30
line=$(echo "$summary" | grep -E "^Summary:" | tail -n 1)
total=$(echo "$line" | sed -nE 's/.*Summary: ([0-9]+) tests.*/\1/p')
errors=$(echo "$line" | sed -nE 's/.* ([0-9]+) errors.*/\1/p')
failures=$(echo "$line" | sed -nE 's/.* ([0-9]+) failures.*/\1/p')
skipped=$(echo "$line" | sed -nE 's/.* ([0-9]+) skipped.*/\1/p')
total=${total:-0}; errors=${errors:-0}; failures=${failures:-0}; skipped=${skipped:-0}
failed=$((errors + failures))
passed=$((total - failed - skipped))
if [ "$total" -eq 0 ]; then
  echo "test: no test results found (see $log)" >&2
  failed=$((failed + 1))
  rc=1
fi
if [ $make_rc -ne 0 ] && [ $rc -eq 0 ]; then
  echo "test: 'make run_tests' failed (see $log):" >&2
  tail -n 20 "$log" >&2
  failed=$((failed + 1))
  rc=1
fi
echo "$passed passed, $failed failed"
if [ $rc -ne 0 ]; then
  python3 "$COOP_ROOT/scripts/print_failures.py" "$COOP_BUILD/test_results" || true
  echo "test: failures above (full log: $log)" >&2
fi
exit $rc
