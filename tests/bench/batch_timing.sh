#!/usr/bin/env bash
# Batch timing: `quadparam batch INPUTS --jobs 2 --threads 1` against the same models converted one
# at a time. Prints the batch's wall time, the ideal (the sum of single `convert --threads 1` runs,
# divided by the jobs), the sum of plain `convert` runs (default threads) one after another, and
# whether every model's folder is byte-identical to its single run's (report.json's timings and
# memory aside: it is compared without the keys timings_s, memory and seconds). A single run's
# figure is its wall time and also its CPU time (user + system, /usr/bin/time): a --threads 1 run
# on a core of its own takes as long as it computes, and the CPU time stays that figure when other
# work shares the machine (the batch's wall time needs the machine to itself).
#
# Usage: batch_timing.sh BUILD_DIR [INPUT ...]   (default: ../shared/data, which holds the corpus)
# Environment: QUADPARAM_BATCH_TIMING_OUT (work folder, default BUILD_DIR/batch-timing),
# QUADPARAM_BATCH_TIMING_JOBS (default 2), QUADPARAM_BATCH_TIMING_PLAIN=0 (skip the plain runs),
# QUADPARAM_BATCH_TIMING_REUSE=1 (keep the batch of an earlier run of this script in the work folder
# and time the single runs only).
# Run it on a quiet machine: every figure is a wall time. Exit 0 when every folder matches, 1 when
# one differs, 2 on a usage error.
set -euo pipefail
if [ $# -lt 1 ] || [ ! -x "$1/bin/quadparam" ]; then
  echo "usage: batch_timing.sh BUILD_DIR [INPUT ...] (BUILD_DIR/bin/quadparam must exist)" >&2
  exit 2
fi
build="$(cd "$1" && pwd)"
shift
here="$(cd "$(dirname "$0")/../.." && pwd)"
data="${QUADPARAM_SHARED_DATA:-$here/../shared/data}"
exe="$build/bin/quadparam"
work="${QUADPARAM_BATCH_TIMING_OUT:-$build/batch-timing}"
jobs="${QUADPARAM_BATCH_TIMING_JOBS:-2}"
plain="${QUADPARAM_BATCH_TIMING_PLAIN:-1}"
[ $# -eq 0 ] && set -- "$data"
now() { date +%s.%N; }
if [ "${QUADPARAM_BATCH_TIMING_REUSE:-0}" = 1 ] && [ -f "$work/batch.seconds" ]; then
  batch_s=$(cat "$work/batch.seconds")
  rm -rf "$work/single" "$work/plain"
else
  rm -rf "$work"
  mkdir -p "$work"
  t0=$(now)
  "$exe" batch "$@" -o "$work/batch" --jobs "$jobs" --threads 1 > "$work/batch.out" 2> "$work/batch.err" || true
  t1=$(now)
  batch_s=$(echo "$t1 - $t0" | bc)
  echo "$batch_s" > "$work/batch.seconds"
fi
tail -n 1 "$work/batch.err" >&2

# The models and their folders, as the batch saw them.
/usr/bin/python3 - "$work/batch/batch.jsonl" > "$work/models.tsv" <<'PY'
import json, sys
for line in open(sys.argv[1]):
    r = json.loads(line)
    print(f"{r['input']}\t{r['output']}")
PY

rm -f "$work/single.tsv"
single_sum=0
single_cpu=0
plain_sum=0
n=0
while IFS=$'\t' read -r input output; do
  rel="${output#"$work/batch/"}"
  [ -n "$rel" ] || continue
  s0=$(now)
  /usr/bin/time -o "$work/time.txt" -f '%U %S' "$exe" convert "$input" -o "$work/single/$rel" --threads 1 --quiet \
    > /dev/null 2>&1 || true
  s1=$(now)
  single_sum=$(echo "$single_sum + $s1 - $s0" | bc)
  read -r user sys < <(tail -n 1 "$work/time.txt")
  single_cpu=$(echo "$single_cpu + $user + $sys" | bc)
  printf '%s\t%.2f\t%.2f\n' "$rel" "$(echo "$s1 - $s0" | bc)" "$(echo "$user + $sys" | bc)" >> "$work/single.tsv"
  if [ "$plain" = 1 ]; then
    p0=$(now)
    "$exe" convert "$input" -o "$work/plain/$rel" --quiet > /dev/null 2>&1 || true
    p1=$(now)
    plain_sum=$(echo "$plain_sum + $p1 - $p0" | bc)
    rm -rf "$work/plain/$rel"
  fi
  n=$((n + 1))
done < "$work/models.tsv"

# Byte-identity: every file of every model folder; report.json without its timing keys.
same=$(/usr/bin/python3 - "$work/batch" "$work/single" "$work/models.tsv" <<'PY'
import filecmp, json, os, sys
batch, single, models = sys.argv[1:4]
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in ("timings_s", "memory", "seconds", "peak_rss_mb")}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
bad = []
for line in open(models):
    _, out = line.rstrip("\n").split("\t")
    rel = os.path.relpath(out, batch)
    a, b = os.path.join(batch, rel), os.path.join(single, rel)
    fa = sorted(os.path.relpath(os.path.join(d, f), a) for d, _, fs in os.walk(a) for f in fs)
    fb = sorted(os.path.relpath(os.path.join(d, f), b) for d, _, fs in os.walk(b) for f in fs)
    if fa != fb:
        bad.append(rel + " (files)"); continue
    for f in fa:
        pa, pb = os.path.join(a, f), os.path.join(b, f)
        if f.endswith("report.json"):
            if strip(json.load(open(pa))) != strip(json.load(open(pb))): bad.append(rel + "/" + f)
        elif not filecmp.cmp(pa, pb, shallow=False):
            bad.append(rel + "/" + f)
for b in bad: print("differs:", b, file=sys.stderr)
print(len(bad))
PY
)
ideal=$(echo "scale=2; $single_sum / $jobs" | bc)
ideal_cpu=$(echo "scale=2; $single_cpu / $jobs" | bc)
printf 'models %d, batch --jobs %s --threads 1: %.1f s wall\n' "$n" "$jobs" "$batch_s"
printf 'single convert --threads 1: %.1f s wall summed, ideal %.1f s, batch / ideal %.3f\n' \
  "$single_sum" "$ideal" "$(echo "scale=4; $batch_s / $ideal" | bc)"
printf 'single convert --threads 1: %.1f s CPU summed, ideal %.1f s, batch / ideal %.3f\n' \
  "$single_cpu" "$ideal_cpu" "$(echo "scale=4; $batch_s / $ideal_cpu" | bc)"
[ "$plain" = 1 ] && printf 'plain convert one after another: %.1f s summed; batch / plain %.3f\n' \
  "$plain_sum" "$(echo "scale=4; $batch_s / $plain_sum" | bc)"
printf 'folders differing from the single runs: %s\n' "$same"
[ "$same" = 0 ]
