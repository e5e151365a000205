#!/usr/bin/env bash
# Runs the Python module's pytest suite (tests/python) on the module built in BUILD (default:
# build), with the interpreter it was built for, and the kincal program of the same build for
# the comparisons with its JSON:
#
#   scripts/test-python.sh                 # after cmake --build build
#   scripts/test-python.sh build-test -k calibrate
#
# Prints pytest's summary line last. Fails when a test fails, and when no test was collected
# (pytest's exit code 5): a suite that runs nothing must not pass.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
shift || true
python="$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$build/CMakeCache.txt" | head -1)"
[ -n "$python" ] || { echo "kincal: $build has no Python module configured" >&2; exit 2; }
log="$build/pytest.log"
status=0
PYTHONPATH="$PWD/$build/python" KINCAL_CLI="$PWD/$build/apps/kincal/kincal" MPLBACKEND=Agg \
  "$python" -m pytest tests/python -q -p no:cacheprovider "$@" 2>&1 | tee "$log" || status=${PIPESTATUS[0]}
summary="$(grep -E '(passed|failed|error|no tests ran)' "$log" | tail -1 || true)"
if [ "$status" -eq 5 ]; then
  echo "python tests: FAILED: no tests were collected from tests/python" >&2
  exit 1
fi
echo "python tests: ${summary:-no summary (pytest exit $status)}"
exit "$status"
