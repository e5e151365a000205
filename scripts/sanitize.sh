#!/usr/bin/env bash
# Builds kincal and its tests with AddressSanitizer and UndefinedBehaviorSanitizer
# (-DKINCAL_SANITIZE=ON) and runs the test suite (all but one statistical repeat, below); any
# finding fails the run.
#
#   scripts/sanitize.sh                 # build in build-sanitize, run every test
#   KINCAL_SANITIZE_BUILD_DIR=dir scripts/sanitize.sh
#
# The build is -O1 with line tables and with assertions on (no NDEBUG), so that Eigen's
# index checks run too. The benchmarks are not built, nor is the Python module (an extension built
# with ASan cannot be loaded by an interpreter built without it). ASan stops at the first error and reports
# leaks; UBSan stops at the first finding (the build uses -fno-sanitize-recover=undefined) and
# prints its stack. KINCAL_JOBS sets the parallelism (default: the number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${KINCAL_SANITIZE_BUILD_DIR:-build-sanitize}"
jobs="${KINCAL_JOBS:-$(nproc)}"

# The sanitizer flags go on every file, not only on the targets that KINCAL_SANITIZE reaches:
# Eigen chooses its allocator by whether ASan is on (__SANITIZE_ADDRESS__), so a matrix allocated
# in a file built without ASan and freed in one built with it (or the reverse) is a false
# heap-buffer-overflow. Line tables (-g1) are enough for the stacks, and cheaper than -g.
# Warnings are the normal build's business (scripts/test.sh builds with -Werror); here GCC's
# -Wmaybe-uninitialized gives false alarms in libstdc++'s <regex> under ASan, so it is off.
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
start=$SECONDS
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_CXX_FLAGS="$flags -Wno-maybe-uninitialized" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DKINCAL_SANITIZE=ON -DKINCAL_WERROR=OFF -DKINCAL_BUILD_BENCHMARKS=OFF \
  -DKINCAL_BUILD_PYTHON=OFF
cmake --build "$dir" -j"$jobs"
echo "sanitize: built in $((SECONDS - start)) s"

export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:check_initialization_order=1:detect_stack_use_after_return=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-}"
# Sanitizer reports go to stderr, which ctest shows for a failing test.
start=$SECONDS
status=0
# One test is left out: the planned-against-random comparison repeats, over 8 simulated robots
# and 3 pose counts, the planning and calibration code that its small sibling
# (PlanningComparison.TheSameSeedGivesTheSameRows) runs here in full; under ASan it alone took
# 5 of the stage's 6 minutes of tests. The Release build runs it (scripts/test.sh, stage 1).
# The plausibility tally over seeds (PlausibilityOverSeeds.*) repeats, 120 times, the workflow
# that Plausibility.* runs here in full; the joint error tally over seeds (JointErrorsOverSeeds.*)
# repeats, 750 times, the workflow that JointErrorSelection.* runs here in full.
skip='^(PlanningComparison\.PlannedPosesNeedFewerPosesThanRandomOnes|PlausibilityOverSeeds\..*|Robots/JointErrorsOverSeeds\..*)$'
ctest --test-dir "$dir" --output-on-failure -j"$jobs" --timeout 1500 -E "$skip" || status=$?
echo "sanitize: tests ran in $((SECONDS - start)) s"
exit $status
