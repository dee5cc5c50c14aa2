#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer, as CI runs them.
#   tools/run_sanitized_tests.sh [extra ctest args]
# Environment: QUADPARAM_ASAN_BUILD  build folder (default <repo>/build-asan)
#              QUADPARAM_ASAN_BUDGET seconds allowed for the test run (default 900 = 15 min)
#
# Build: -DQUADPARAM_SANITIZE=ON (cmake/quadparam_warnings.cmake puts -fsanitize=address,undefined
# -fno-sanitize-recover=undefined on every project target: library, exporters, command line, tests),
# so the end-to-end tests also run a sanitized quadparam executable.
#
# Subset, chosen to stay well inside the budget on 2 cores (ASan + UBSan run the code ~3x slower):
#  - every unit test of every folder (mesh, segment, domain, hierarchy, metrics, exporters) and the
#    end-to-end contract, robustness (unkind meshes, failing runs, data safety, the fuzz corpus
#    through `quadparam info`) tests: the memory errors and UB these can reach are the point;
#  - NOT the [shared] tests on the large scans of ../shared/data (the folder is hidden from this
#    configure, so they are not registered): minutes each even without sanitizers, and the
#    readers / stages they reach are covered by the unit tests and the fuzzers;
#  - NOT the signal test (a 200k-triangle conversion run several times: it tests the interrupt
#    handling of the tool, which the normal build's run checks) and NOT the determinism tests
#    (three full conversions each; a sanitizer adds nothing to a byte comparison).
# Any ASan / LSan / UBSan report fails the test that triggered it (halt_on_error, exitcode).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${QUADPARAM_ASAN_BUILD:-$here/build-asan}"
budget="${QUADPARAM_ASAN_BUDGET:-900}"
for tool in cmake ninja g++; do
  command -v "$tool" >/dev/null 2>&1 || { echo "run_sanitized_tests: $tool not found (run tools/setup.sh)" >&2; exit 1; }
done

export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:exitcode=86:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:symbolize=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=87"
# Leaks inside uninstrumented system libraries (one-time allocations of their static state) are not
# ours; the project's own leaks are still reported.
supp="$build/lsan.supp"
mkdir -p "$build"
cat >"$supp" <<'SUPP'
leak:libtbb
leak:libembree3
leak:libOpenImageIO
leak:libOpenImageIO_Util
leak:libosdCPU
leak:libgomp
SUPP
export LSAN_OPTIONS="suppressions=$supp:print_suppressions=0"

# An empty folder stands in for ../shared/data: the [shared] tests are not registered.
no_shared="$build/no-shared-data"
mkdir -p "$no_shared"
QUADPARAM_SHARED_DATA="$no_shared" cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DQUADPARAM_SANITIZE=ON -DQUADPARAM_BUILD_TESTS=ON -DQUADPARAM_BUILD_BENCH=OFF -DQUADPARAM_FUZZ=OFF \
  >"$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; exit 1; }
cmake --build "$build" -j"$(nproc)"

start=$(date +%s)
status=0
log="$build/sanitized_tests.log"
set +e
# The same selection for the run and its retry: ctest numbers the selected tests, and
# --rerun-failed finds the failed ones by those numbers.
# batch runs convert children end to end (3-4 min under ASan on 2 cores); its own code is checked by
# the release suite, and the children it starts are the convert runs tested here already. The same
# for the browser and KTX2 tests: Chromium and the basisu encoder are the slow part there, the
# conversions they start are those tested here.
selection=(-E "SIGINT and SIGTERM during a run|byte-deterministic|shared_data_tests|^batch |^browser: |^ktx2: " "$@")
timeout --signal=TERM "$budget" ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 600 \
  "${selection[@]}" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
# LeakSanitizer's exit-time tracer itself sometimes crashes on a loaded machine ("Tracer caught
# signal 11 ... LeakSanitizer has encountered a fatal error"): no finding, but the test fails. When
# every failed test can be such a crash, the failed tests run once more and must pass in full
# (leak check included); any other failure stands.
if [ "$status" -ne 0 ] && [ "$status" -ne 124 ]; then
  failed=$(sed -n '/The following tests FAILED:/,$p' "$log" | grep -cE '^[[:space:]]+[0-9]+ - ' || true)
  tracer=$(grep -c "LeakSanitizer has encountered a fatal error" "$log" || true)
  if [ "$failed" -gt 0 ] && [ "$tracer" -ge "$failed" ]; then
    echo "run_sanitized_tests: $failed failed test(s) with $tracer LeakSanitizer tracer crash(es): running them once more"
    ctest --test-dir "$build" --output-on-failure --timeout 600 "${selection[@]}" --rerun-failed 2>&1 | tee -a "$log"
    status=${PIPESTATUS[0]}
  fi
fi
set -e
elapsed=$(( $(date +%s) - start ))
{
  grep -E "tests passed|\(Failed\)|\(SEGFAULT\)|\(Timeout\)|\(Subprocess aborted\)|\*\*\*Exception" "$log" || true
  echo "sanitized test run took ${elapsed} s (budget ${budget} s), status ${status}"
} >"$build/sanitized_summary.txt"
echo "run_sanitized_tests: sanitized test run took ${elapsed} s (budget ${budget} s), status ${status}"
if [ "$status" -eq 124 ]; then
  echo "run_sanitized_tests: over the time budget" >&2
fi
exit "$status"
