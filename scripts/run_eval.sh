#!/usr/bin/env bash
# make eval: builds coop_sim (+ features_eval, coop_feature_stability for Tables 7.1/7.2) and
# runs the chapter-7 evaluation (issue 11) into out/eval/.
set -eo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
export COOP_BUILD="${COOP_BUILD:-$ROOT/build}"
COOP_TARGETS="coop_sim_cli features_eval coop_feature_stability" bash "$ROOT/scripts/build.sh"
# The package on ROS_PACKAGE_PATH: the CLIs find the built-in worlds through it.
source "$ROOT/scripts/env.sh"
export PATH=/usr/bin:$PATH
BIN="$COOP_BUILD/devel/lib/coop_mapping"
python3 "$ROOT/scripts/strategy_sim_eval.py" --bin "$BIN/coop_sim" --out "$ROOT/out/eval" --jobs "${JOBS:-2}" \
  --features-eval "$BIN/features_eval" --stability "$BIN/coop_feature_stability"
