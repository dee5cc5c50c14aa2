#!/usr/bin/env bash
# The library as a dependency: installs the build into a prefix, builds samples/ as a project of its
# own against it (find_package(quadparam)), and runs each numbered sample on the bundled spot; every
# sample checks its own result and exits non-zero when it is wrong. Also runs the installed
# quadparam executable once. Prints PASS or FAIL; exits non-zero on failure.
#   bash samples/run_samples.sh [BUILD_DIR]      (default build)
# The prefix is a fresh temporary folder (removed at the end), or QUADPARAM_PREFIX (installed into,
# never removed).
set -uo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
build="$(realpath "${1:-$repo/build}")"
work="$(mktemp -d /tmp/qp-samples.XXXXXX)"
prefix="${QUADPARAM_PREFIX:-$work/prefix}"
trap 'rm -rf "$work"' EXIT
fail() { echo "samples: FAIL: $*"; exit 1; }
t0=$SECONDS

cmake --install "$build" --prefix "$prefix" > "$work/install.log" 2>&1 || { tail -n 20 "$work/install.log"; fail "cmake --install"; }
[ -f "$prefix/lib/cmake/quadparam/quadparamConfig.cmake" ] || fail "no package config installed"
generator=()
command -v ninja > /dev/null && generator=(-G Ninja)
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# A separate project: only the installed prefix, nothing of the source tree but samples/.
cmake -S "$repo/samples" -B "$work/build" "${generator[@]}" "${launcher[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" > "$work/configure.log" 2>&1 || { tail -n 30 "$work/configure.log"; fail "configure samples against $prefix"; }
cmake --build "$work/build" -j"$(nproc)" > "$work/build.log" 2>&1 || { tail -n 30 "$work/build.log"; fail "build samples"; }
grep -q "$prefix/lib/cmake/quadparam" "$work/build/CMakeCache.txt" || fail "the samples did not use the installed package"

spot="$repo/samples/spot_textured/spot.obj"
mkdir -p "$work/out"
n=0
for sample in "$work"/build/sample_[0-9]*; do
  name="$(basename "$sample")"
  echo "samples: $name $spot"
  "$sample" "$spot" "$work/out/$name" || fail "$name exited $?"
  n=$((n + 1))
done
[ "$n" -ge 2 ] || fail "only $n samples built"
"$prefix/bin/quadparam" --version > /dev/null || fail "the installed quadparam does not run"
echo "samples: PASS: $n samples built against the installed package in $prefix and checked on spot ($((SECONDS - t0)) s)"
