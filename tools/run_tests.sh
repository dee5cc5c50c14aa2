#!/usr/bin/env bash
# Set-up, build and the whole test suite: what CI runs (.ci/run) and the README's test command.
#   1. tools/setup.sh (Debian packages, npm readers)
#   2. Release build of everything
#   3. libFuzzer campaign over every reader and the pipeline (tools/run_fuzz.sh)
#   4. unit and end-to-end tests under ASan + UBSan (tools/run_sanitized_tests.sh: a second, sanitized
#      build, ~10 min, and ~7 min of tests on 2 cores; QUADPARAM_SANITIZED_TESTS=0 leaves it out)
#   5. the whole test suite (ctest), last, so its summary closes the output
# Steps 3 and 4 get a time budget so the run stays inside CI's 90 minutes on 2 cores; a step that
# does not run is reported as skipped, never as passed. QUADPARAM_EXTRA_CHECKS=0 leaves them out.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
start=$SECONDS
elapsed_min() { echo $(( (SECONDS - start) / 60 )); }

bash tools/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
echo "run_tests: set-up and build took $(elapsed_min) min"

extra_status=0
if [ "${QUADPARAM_EXTRA_CHECKS:-1}" != 0 ]; then
  if [ "$(elapsed_min)" -lt 30 ]; then
    QUADPARAM_FUZZ_REPRODUCIBLE="${QUADPARAM_FUZZ_REPRODUCIBLE:-1}" QUADPARAM_FUZZ_SECONDS="${QUADPARAM_FUZZ_SECONDS:-20}" \
      bash tools/run_fuzz.sh || extra_status=$?
  else
    echo "run_tests: SKIPPED fuzzing: $(elapsed_min) min already used of CI's budget"
  fi
  if [ "${QUADPARAM_SANITIZED_TESTS:-1}" = 1 ] && [ "$(elapsed_min)" -lt 45 ]; then
    QUADPARAM_ASAN_BUDGET="${QUADPARAM_ASAN_BUDGET:-1200}" bash tools/run_sanitized_tests.sh || extra_status=$?
  else
    echo "run_tests: SKIPPED sanitized tests (QUADPARAM_SANITIZED_TESTS=${QUADPARAM_SANITIZED_TESTS:-1}; $(elapsed_min) min used)"
  fi
  echo "run_tests: fuzzing and sanitized tests done after $(elapsed_min) min (status $extra_status)"
fi

status=0
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 1800 || status=$?
# The fuzz and sanitizer results again, so that the end of the output says why a run failed.
[ -f build-fuzz/fuzz/summary.txt ] && { echo "run_tests: fuzz summary"; cat build-fuzz/fuzz/summary.txt; }
[ -f build-asan/sanitized_summary.txt ] && { echo "run_tests: sanitized tests"; cat build-asan/sanitized_summary.txt; }
echo "run_tests: ctest status $status, fuzzing/sanitizer status $extra_status"
echo "run_tests: finished after $(elapsed_min) min"
[ "$status" -eq 0 ] && [ "$extra_status" -eq 0 ]
