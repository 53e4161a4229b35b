#!/usr/bin/env bash
# Static checks of the tree; exits non-zero when any fails (CI: .ci/run). `make lint` runs it (bash scripts/lint.sh),
# `make format` (scripts/lint.sh --fix) rewrites the C++ sources with clang-format instead.
#   1. catkin_lint -W1 --strict (a warning fails too)
#   2. clang-format --dry-run -Werror (style: .clang-format) over the C++ files of src/ include/
#      test/ bench/ that git tracks
#   3. no rostest with retry= (a test that needs a retry is a bug in the test or the code)
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# /usr/bin first: catkin_lint and clang-format are the Debian packages (scripts/install_deps.sh).
export PATH="/usr/bin:$PATH"
cpp_files() {
  git ls-files -- 'src/*.cpp' 'src/*.h' 'src/*.hpp' 'include/*.h' 'include/*.hpp' \
    'test/*.cpp' 'test/*.h' 'bench/*.cpp' 'bench/*.h'
}
if [ "${1:-}" = "--fix" ]; then
  cpp_files | xargs -r clang-format -i --style=file
  echo "lint: clang-format applied to $(cpp_files | wc -l) files"
  exit 0
fi
failed=()
for tool in catkin_lint clang-format; do
  command -v "$tool" >/dev/null || { echo "lint: $tool not installed (scripts/install_deps.sh)" >&2; exit 1; }
done

if ! catkin_lint -W1 --strict -q . ; then
  failed+=("catkin_lint -W1")
fi

# clang-format names each place "file:line:col: error: code should be clang-formatted".
files=$(cpp_files | xargs -r clang-format --dry-run -Werror --style=file 2>&1 |
  sed -nE 's/^([^:]+):[0-9]+:[0-9]+: error: .*/\1/p' | sort -u)
if [ -n "$files" ]; then
  echo "lint: clang-format: $(echo "$files" | wc -l) files differ from .clang-format" \
    "(make format rewrites them; clang-format --dry-run FILE shows where), e.g.:" >&2
  echo "$files" | head -n 10 | sed 's/^/  /' >&2
  failed+=("clang-format")
fi

retries=$(grep -rln --include='*.test' --include='*.launch' --include='*.cmake' --include=CMakeLists.txt \
  -E 'retry=|RETRY ' test/ launch/ cmake/ CMakeLists.txt 2>/dev/null)
if [ -n "$retries" ]; then
  echo "lint: rostests with a retry (fix the test or the code instead): $retries" >&2
  failed+=("retry")
fi

if [ ${#failed[@]} -gt 0 ]; then
  echo "lint: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "lint: catkin_lint, clang-format and the rostest checks passed"
