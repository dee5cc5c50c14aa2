#!/usr/bin/env bash
# Short libFuzzer campaign over every reader and the pipeline (tests/fuzz), as CI runs it.
#   tools/run_fuzz.sh [TARGET...]     targets: obj ply off stl gltf glb features pipeline (default all)
# Environment: QUADPARAM_FUZZ_SECONDS  seconds per target (default 60)
#              QUADPARAM_FUZZ_BUILD    build folder (default <repo>/build-fuzz)
#              QUADPARAM_FUZZ_REPRODUCIBLE=1  CI mode: a fixed seed (QUADPARAM_FUZZ_SEED, default 1),
#                 an empty work corpus and a fixed number of executions per target, the time budget
#                 only a cap. The same commit then fuzzes the same inputs on every machine (a slower
#                 one runs a prefix of the same sequence), so a CI result is mostly reproducible
#                 locally: the pipeline target runs on one thread, fuzz builds fix Embree's
#                 instruction set and the corpus is not reloaded on a timer, but a few coverage
#                 edges still differ between runs (two runs here agree on their first ~150 inputs,
#                 and libFuzzer's compare tracing can pick up heap addresses), so a finding on CI
#                 may need a local campaign with other seeds to reproduce;
#                 open-ended campaigns (the default mode, a random seed) are for finding new bugs.
# Builds with clang-14 -fsanitize=fuzzer,address,undefined (QUADPARAM_FUZZ=ON), then per target:
#  1. replays the committed corpus tests/fuzz/corpus/<target>/ (seeds + every crash found so far,
#     i.e. the regression cases) and the generated seeds once;
#  2. fuzzes for the budget with -max_len, -rss_limit_mb / -malloc_limit_mb (an allocation of what a
#     header claims is a finding) and -timeout (a hang is a finding), new inputs kept in the build
#     folder's work corpus, crashes written to <build>/fuzz/artifacts/<target>/.
# Prints executions per target and exits non-zero when any target found a crash, leak, timeout or
# out-of-memory. Needs what tools/setup.sh installs (clang-14, libclang-rt-14-dev, cmake, ninja).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${QUADPARAM_FUZZ_BUILD:-$here/build-fuzz}"
seconds="${QUADPARAM_FUZZ_SECONDS:-60}"
all_targets=(obj ply off stl gltf glb features pipeline)
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all_targets[@]}")

for tool in clang-14 clang++-14 cmake ninja python3; do
  command -v "$tool" >/dev/null 2>&1 || { echo "run_fuzz: $tool not found (run tools/setup.sh)" >&2; exit 1; }
done

cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DQUADPARAM_FUZZ=ON \
  -DQUADPARAM_BUILD_TESTS=OFF -DQUADPARAM_BUILD_TOOLS=OFF -DQUADPARAM_BUILD_SAMPLES=OFF \
  -DQUADPARAM_BUILD_BENCH=OFF >"$build.configure.log" 2>&1 || { cat "$build.configure.log" >&2; exit 1; }
cmake --build "$build" -j"$(nproc)" --target quadparam_fuzz quadparam_fuzz_seeds

scratch="$(mktemp -d /dev/shm/quadparam-fuzz.XXXXXX 2>/dev/null || mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
export QUADPARAM_FUZZ_SCRATCH="$scratch"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1:allocator_may_return_null=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"

# Executions per target in reproducible mode: about 20-30 s each on one core of CI's machines.
runs_of() {
  case "$1" in
    pipeline) echo 800 ;;
    gltf|glb) echo 200000 ;;
    *) echo 300000 ;;
  esac
}
max_len_of() {
  case "$1" in
    features) echo 4096 ;;
    pipeline) echo 512 ;;
    *) echo 16384 ;;
  esac
}
binary_of() {
  case "$1" in
    features) echo "$build/fuzz/fuzz_read_features" ;;
    pipeline) echo "$build/fuzz/fuzz_pipeline" ;;
    *) echo "$build/fuzz/fuzz_read_$1" ;;
  esac
}

failed=()
summary="$build/fuzz/summary.txt"
printf "%-10s %12s %10s %10s %s\n" target executions exec/s corpus result >"$summary"
for t in "${targets[@]}"; do
  bin="$(binary_of "$t")"
  [ -x "$bin" ] || { echo "run_fuzz: no target '$t' ($bin)" >&2; exit 1; }
  work="$build/fuzz/work/$t"
  artifacts="$build/fuzz/artifacts/$t"
  [ "${QUADPARAM_FUZZ_REPRODUCIBLE:-0}" = 1 ] && rm -rf "$work"
  mkdir -p "$work" "$artifacts"
  dirs=("$work")
  [ -d "$here/tests/fuzz/corpus/$t" ] && dirs+=("$here/tests/fuzz/corpus/$t")
  [ -d "$build/fuzz/seeds/$t" ] && dirs+=("$build/fuzz/seeds/$t")
  max_len="$(max_len_of "$t")"
  log="$build/fuzz/$t.log"
  common=(-max_len="$max_len" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10
          -artifact_prefix="$artifacts/" -print_final_stats=1 -close_fd_mask=1)
  budget=(-max_total_time="$seconds")
  if [ "${QUADPARAM_FUZZ_REPRODUCIBLE:-0}" = 1 ]; then
    budget=(-seed="${QUADPARAM_FUZZ_SEED:-1}" -runs="$(runs_of "$t")" -max_total_time=$((seconds * 3)) -reload=0)
    echo "== fuzz $t: replay corpus, then ${budget[*]}"
  else
    echo "== fuzz $t: replay corpus, then ${seconds} s"
  fi
  result=ok
  if ! "$bin" "${common[@]}" -runs=0 "${dirs[@]}" >"$log.replay" 2>&1; then
    result="corpus-replay-failed"
    tail -40 "$log.replay" >&2
  elif ! "$bin" "${common[@]}" "${budget[@]}" "${dirs[@]}" >"$log" 2>&1; then
    # LeakSanitizer's exit-time tracer itself sometimes crashes on a loaded machine ("Tracer caught
    # signal 11 ... LeakSanitizer has encountered a fatal error", after every run has finished; the
    # artifact libFuzzer then writes is the empty input). Such a campaign runs once more (the same
    # inputs in reproducible mode) and must then pass; any other failure is a finding.
    retry=0
    if grep -q "LeakSanitizer has encountered a fatal error" "$log"; then
      retry=1
      if [ "${QUADPARAM_FUZZ_REPRODUCIBLE:-0}" = 1 ]; then rm -rf "$work"; mkdir -p "$work"; fi
    fi
    if [ "$retry" = 1 ] && "$bin" "${common[@]}" "${budget[@]}" "${dirs[@]}" >"$log.retry" 2>&1; then
      echo "run_fuzz: $t: LeakSanitizer's tracer crashed at exit; the campaign ran again and passed" >&2
      mv "$log.retry" "$log"
    else
      result="finding"
      grep -E "ERROR|SUMMARY|FUZZ FINDING|Test unit written" "$log" >&2 || tail -40 "$log" >&2
    fi
  fi
  execs="$(grep -h 'stat::number_of_executed_units' "$log" 2>/dev/null | awk '{print $2}' | tail -1)"
  rate="$(grep -h 'stat::average_exec_per_sec' "$log" 2>/dev/null | awk '{print $2}' | tail -1)"
  corpus_n="$(find "$work" -type f | wc -l)"
  printf "%-10s %12s %10s %10s %s\n" "$t" "${execs:-0}" "${rate:-0}" "$corpus_n" "$result" | tee -a "$summary"
  [ "$result" = ok ] || failed+=("$t")
done
echo "== fuzz summary ($summary)"
cat "$summary"
if [ ${#failed[@]} -gt 0 ]; then
  echo "run_fuzz: findings in: ${failed[*]} (inputs in $build/fuzz/artifacts/)" >&2
  exit 1
fi
