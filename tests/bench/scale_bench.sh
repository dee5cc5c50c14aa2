#!/usr/bin/env bash
# Scale benchmark: the same surface at several densities through `quadparam convert` (default
# options), printing per-stage seconds (report.json timings_s), peak RSS (/usr/bin/time -v), the
# domain's figures, and per surface the fitted exponents of time and peak RSS against input faces
# (least squares on log-log, over the runs of at least 300,000 faces).
# Usage: scale_bench.sh BUILD_DIR [SCAN:K,K,... ...]
#   K = rounds of 1-to-4 midpoint splits (bench_make_dense): 0 = the scan itself, 1 = x4, 2 = x16, 3 = x64.
#   Default: armadillo.obj:0,1,2,3 igea_large.ply:2,3 (86k .. 17M faces).
# Environment: QUADPARAM_SHARED_DATA (the scans, default ../shared/data), QUADPARAM_BENCH_DIR (work
# folder, default BUILD_DIR/scale-bench: the dense copies are kept there and reused),
# QUADPARAM_BENCH_ARGS (extra convert options).
set -euo pipefail
build="$(cd "${1:?usage: scale_bench.sh BUILD_DIR [SCAN:K,K,... ...]}" && pwd)"
shift || true
here="$(cd "$(dirname "$0")/../.." && pwd)"
data="${QUADPARAM_SHARED_DATA:-$here/../shared/data}"
exe="$build/bin/quadparam"
make_dense="$build/tests/bench/bench_make_dense"
work="${QUADPARAM_BENCH_DIR:-$build/scale-bench}"
mkdir -p "$work"
[ $# -eq 0 ] && set -- armadillo.obj:0,1,2,3 igea_large.ply:2,3
for tool in "$exe" "$make_dense" /usr/bin/time; do
  [ -x "$tool" ] || { echo "scale_bench: $tool missing (build quadparam_cli and bench_make_dense)" >&2; exit 1; }
done
results="$work/results.tsv"
: > "$results"
printf "%-24s %9s %6s %7s %7s %7s %7s %7s %7s %8s %6s %6s %6s %6s %5s %8s\n" run faces load decim domain hier bake \
  metrics export total rss_mb coarse shpmax shpmean flip hausdorff
for spec in "$@"; do
  scan="${spec%%:*}"
  ks="${spec#*:}"
  [ "$ks" = "$spec" ] && ks=0
  stem="$(basename "${scan%.*}")"
  for k in ${ks//,/ }; do
    input="$data/$scan"
    if [ "$k" -gt 0 ]; then
      input="$work/${stem}_x$((4 ** k)).ply"
      [ -f "$input" ] || "$make_dense" "$data/$scan" "$input" "$k" > /dev/null
    fi
    run="${stem}_x$((4 ** k))"
    out="$work/$run"
    # shellcheck disable=SC2086
    if ! /usr/bin/time -v "$exe" convert "$input" -o "$out" --force --quiet ${QUADPARAM_BENCH_ARGS:-} \
        2> "$work/$run.time"; then
      printf "%-24s failed: %s\n" "$run" "$(grep -m1 Error "$work/$run.time" || tail -n1 "$work/$run.time")"
      continue
    fi
    rss=$(awk -F: '/Maximum resident set size/ {printf "%.0f", $2/1024}' "$work/$run.time")
    python3 - "$out/report.json" "$run" "$rss" "$stem" "$results" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); t = r.get("timings_s", {}); ds = t.get("domain_stages", {})
g = lambda d, k: "%.2f" % d[k] if k in d else "-"
d = r.get("domain", {}); h = r.get("hierarchy", {}); s = d.get("shape_number", {})
faces = r["input"]["triangles"]
print("%-24s %9d %6s %7s %7s %7s %7s %7s %7s %8s %6s %6s %6.2f %6.3f %5s %8.5f" % (
    sys.argv[2], faces, g(t, "load"), g(ds, "decimation"), g(t, "domain"), g(t, "hierarchy"), g(t, "bake"),
    g(t, "metrics"), g(t, "export"), g(t, "total"), sys.argv[3], d.get("coarse_faces", "-"),
    s.get("max", float("nan")), s.get("mean", float("nan")), h.get("flipped_faces", "-"), h.get("hausdorff", float("nan"))))
with open(sys.argv[5], "a") as f:
    f.write("%s\t%d\t%s\t%s\n" % (sys.argv[4], faces, t.get("total", 0), sys.argv[3]))
PY
  done
done
# exponents: time ~ F^a, RSS ~ F^b per surface, from the runs of >= 300k faces
python3 - "$results" <<'PY'
import math, sys, collections
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    stem, faces, total, rss = line.split("\t")
    if int(faces) >= 300000:
        runs[stem].append((int(faces), float(total), float(rss)))
def slope(xs, ys):
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
for stem, rs in sorted(runs.items()):
    if len(rs) < 2:
        continue
    lf = [math.log(f) for f, _, _ in rs]
    print("%s: %d..%d faces: time ~ F^%.2f, peak RSS ~ F^%.2f" % (stem, min(f for f, _, _ in rs),
          max(f for f, _, _ in rs), slope(lf, [math.log(t) for _, t, _ in rs]), slope(lf, [math.log(m) for _, _, m in rs])))
PY
