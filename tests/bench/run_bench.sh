#!/usr/bin/env bash
# Benchmark: `quadparam convert` with default options on the scans in ../shared/data (and a 1M-face
# copy of igea_large.ply), printing per-stage times from report.json and peak RSS from
# /usr/bin/time -v. Usage: run_bench.sh BUILD_DIR [SCAN ...]
set -euo pipefail
build="$(cd "${1:?usage: run_bench.sh BUILD_DIR [SCAN ...]}" && pwd)"
shift || true
here="$(cd "$(dirname "$0")/../.." && pwd)"
data="${QUADPARAM_SHARED_DATA:-$here/../shared/data}"
exe="$build/bin/quadparam"
work="${QUADPARAM_BENCH_DIR:-$build/bench-out}"
mkdir -p "$work"
if [ $# -eq 0 ]; then
  set -- bunny_closed.obj armadillo.obj fertility.obj rocker_arm.obj camelhead.obj mountain_terrain.obj \
         fandisk.obj gargoyle_vcolor.ply igea_large.ply spot_textured/spot.obj ycb_banana/textured_simple_reoriented.obj \
         igea_1m.ply
fi
if [[ " $* " == *" igea_1m.ply "* ]] && [ ! -f "$work/igea_1m.ply" ]; then
  "$build/tests/bench/bench_make_dense" "$data/igea_large.ply" "$work/igea_1m.ply" 1 >/dev/null
fi
# metrics: the distance measures and level files, which run beside the bake (not part of the sum).
printf "%-34s %9s %7s %7s %7s %7s %7s %7s %7s %8s\n" scan faces load domain hier bake metrics export total rss_mb
for scan in "$@"; do
  input="$data/$scan"
  [ "$scan" = igea_1m.ply ] && input="$work/igea_1m.ply"
  name="$(basename "$scan")"
  out="$work/${name%.*}"
  if ! /usr/bin/time -v "$exe" convert "$input" -o "$out" --force --quiet 2> "$work/${name%.*}.time"; then
    printf "%-34s failed: %s\n" "$scan" "$(grep -m1 Error "$work/${name%.*}.time" || true)"
    continue
  fi
  rss=$(awk -F: '/Maximum resident set size/ {printf "%.0f", $2/1024}' "$work/${name%.*}.time")
  python3 - "$out/report.json" "$scan" "$rss" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); t = r.get("timings_s", {})
g = lambda k: "%.2f" % t[k] if k in t else "-"
print("%-34s %9d %7s %7s %7s %7s %7s %7s %7s %8s" % (sys.argv[2], r["input"]["triangles"], g("load"), g("domain"),
      g("hierarchy"), g("bake"), g("metrics"), g("export"), g("total"), sys.argv[3]))
PY
done
