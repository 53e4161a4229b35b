#!/usr/bin/env bash
# make eval: builds coop_sim and runs the chapter-7 evaluation (issue 11) into out/eval/.
set -eo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
export COOP_BUILD="${COOP_BUILD:-$ROOT/build}"
COOP_TARGETS="coop_sim_cli" bash "$ROOT/scripts/build.sh"
export PATH=/usr/bin:$PATH
python3 "$ROOT/scripts/strategy_sim_eval.py" --bin "$COOP_BUILD/devel/lib/coop_mapping/coop_sim" \
  --out "$ROOT/out/eval" --jobs "${JOBS:-2}"
