#!/usr/bin/env bash
# Quality sweep: `quadparam convert MODEL -o OUT --formats glb` with default options on every model of
# the given folders (default: ../shared/data and ../shared/data/corpus), one row per model from its
# report.json, and a summary line counting the models that meet every target of the quality issue:
#   finest level: 0 flipped faces, self-intersecting faces <= 0.05 % of its faces (not counting those
#   where the input crosses itself, shown as "+N"), its components,
#   boundary loops and genus those of the input, no non-manifold edge (the deepest level{k}.obj read
#   as it is, no repairs);
#   Hausdorff <= 0.0025 of the diagonal (<= 0.004 under 1,000 input triangles), RMS <= 0.0005,
#   |1 - volume ratio| <= 0.0005 on closed inputs; M_H0: max shape number <= 8, mean <= 1.25, regular
#   vertices >= 0.8; at most 30 s (QUADPARAM_SWEEP_TIME_LIMIT; seconds on a busy machine say little,
#   so the summary also counts the models meeting every other target). A model that exits 3 is
#   counted apart (refused, with its reason).
#
# Usage: quality_sweep.sh BUILD_DIR [DIR_OR_MODEL ...]
# Environment: QUADPARAM_SWEEP_JOBS (models run at once, default 1; with N > 1 each gets
# --threads 1 so the seconds compare with a quiet machine's single-thread run),
# QUADPARAM_SWEEP_TIMEOUT (seconds per model, default 300), QUADPARAM_SWEEP_OUT (work folder,
# default BUILD_DIR/sweep), QUADPARAM_SWEEP_ARGS (extra convert options, e.g. "--feature-angle 40"),
# QUADPARAM_SWEEP_REPORT_ONLY=1 (print the table of the models already run in the work folder).
# Writes OUT/sweep.tsv (machine-readable rows) and prints the table; exit 0 whatever the models
# give (a benchmark), 2 on a usage error.
set -euo pipefail
if [ $# -lt 1 ] || [ ! -x "$1/bin/quadparam" ]; then
  echo "usage: quality_sweep.sh BUILD_DIR [DIR_OR_MODEL ...] (BUILD_DIR/bin/quadparam must exist)" >&2
  exit 2
fi
build="$(cd "$1" && pwd)"
shift
here="$(cd "$(dirname "$0")/../.." && pwd)"
data="${QUADPARAM_SHARED_DATA:-$here/../shared/data}"
exe="$build/bin/quadparam"
work="${QUADPARAM_SWEEP_OUT:-$build/sweep}"
jobs="${QUADPARAM_SWEEP_JOBS:-1}"
timeout_s="${QUADPARAM_SWEEP_TIMEOUT:-300}"
extra="${QUADPARAM_SWEEP_ARGS:-}"
[ $# -eq 0 ] && set -- "$data" "$data/corpus"
mkdir -p "$work"

# Models: mesh files at the top of each folder, plus the one mesh file of each asset sub-folder
# (textured OBJ + MTL + image, glTF + bin); a path to a file is taken as it is.
models=()
for arg in "$@"; do
  if [ -f "$arg" ]; then models+=("$(cd "$(dirname "$arg")" && pwd)/$(basename "$arg")"); continue; fi
  [ -d "$arg" ] || { echo "quality_sweep: $arg: no such file or folder" >&2; exit 2; }
  dir="$(cd "$arg" && pwd)"
  while IFS= read -r f; do models+=("$f"); done < <(
    find "$dir" -maxdepth 1 -type f \( -iname '*.obj' -o -iname '*.ply' -o -iname '*.off' -o -iname '*.stl' \
      -o -iname '*.glb' -o -iname '*.gltf' \) | LC_ALL=C sort
    for sub in $(find "$dir" -mindepth 1 -maxdepth 1 -type d ! -name licenses ! -name corpus | LC_ALL=C sort); do
      find "$sub" -maxdepth 1 -type f \( -iname '*.obj' -o -iname '*.gltf' -o -iname '*.glb' -o -iname '*.ply' \) |
        LC_ALL=C sort | head -n 1
    done)
done

threads_arg=""
[ "$jobs" -gt 1 ] && threads_arg="--threads 1"
run_one() { # model -> OUT/<name>/ with exit code and seconds in OUT/<name>.status
  local model="$1" name
  name="$(basename "$(dirname "$model")")__$(basename "$model")"
  name="${name//[^A-Za-z0-9._-]/_}"
  local out="$work/$name"
  local t0 t1 rc=0
  t0=$(date +%s.%N)
  # shellcheck disable=SC2086
  timeout -k 10 "$timeout_s" "$exe" convert "$model" -o "$out" --force --quiet --formats glb $threads_arg $extra \
    > "$work/$name.log" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  printf '%s\t%s\t%s\t%s\n' "$model" "$out" "$rc" "$(echo "$t1 - $t0" | bc)" > "$work/$name.status"
}
export -f run_one
export exe work timeout_s extra threads_arg
if [ "${QUADPARAM_SWEEP_REPORT_ONLY:-0}" != 1 ]; then
  rm -f "$work"/*.status
  printf '%s\n' "${models[@]}" | xargs -d '\n' -P "$jobs" -I{} bash -c 'run_one "$@"' _ {}
fi

python3 - "$work" "$data" <<'PY'
import glob, json, os, sys
work, data = sys.argv[1], os.path.realpath(sys.argv[2])
rows = []
for status in sorted(glob.glob(os.path.join(work, "*.status"))):
    model, out, rc, secs = open(status).read().rstrip("\n").split("\t")
    rows.append((model, out, int(rc), float(secs), status[:-len(".status")]))
rows.sort(key=lambda r: r[0])

def level_topology(path):
    # the polygon mesh as written: components, boundary loops, genus (total), non-manifold edges
    faces, nv = [], 0
    with open(path) as f:
        for line in f:
            if line.startswith("v "): nv += 1
            elif line.startswith("f "):
                faces.append([int(tok.split("/")[0]) - 1 for tok in line.split()[1:]])
    parent = list(range(nv))
    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]; x = parent[x]
        return x
    edges = {}
    used = set()
    for fv in faces:
        for i, a in enumerate(fv):
            b = fv[(i + 1) % len(fv)]
            used.add(a)
            k = (a, b) if a < b else (b, a)
            edges[k] = edges.get(k, 0) + 1
            ra, rb = find(a), find(b)
            if ra != rb: parent[ra] = rb
    comps = len({find(v) for v in used})
    nonmanifold = sum(1 for c in edges.values() if c > 2)
    bparent = {}
    def bfind(x):
        while bparent[x] != x:
            bparent[x] = bparent[bparent[x]]; x = bparent[x]
        return x
    for (a, b), c in edges.items():
        if c == 1:
            bparent.setdefault(a, a); bparent.setdefault(b, b)
            ra, rb = bfind(a), bfind(b)
            if ra != rb: bparent[ra] = rb
    loops = len({bfind(v) for v in bparent})
    chi = len(used) - len(edges) + len(faces)
    return {"components": comps, "boundary_loops": loops, "genus": (2 * comps - loops - chi) // 2,
            "non_manifold_edges": nonmanifold}

def self_int_cell(h):
    # self-intersecting faces; "+N" those where the input crosses itself (not counted by the target)
    n, inh = h.get("self_intersections"), h.get("self_intersections_inherited", 0)
    if n is None: return "-"
    return "%d+%d" % (n - inh, inh) if inh else str(n)

def target_misses(r, fin):
    inp, dom, h = r["input"], r["domain"], r["hierarchy"]
    miss = []
    faces_fin = h["faces_per_level"][-1]
    if h["flipped_faces"] > 0: miss.append("flipped")
    own = h.get("self_intersections", 0) - h.get("self_intersections_inherited", 0)
    if own > 0.0005 * faces_fin: miss.append("selfint")
    hd_lim = 0.004 if inp["triangles"] < 1000 else 0.0025
    if h["hausdorff"] > hd_lim: miss.append("hausdorff")
    if h["rms"] > 0.0005: miss.append("rms")
    if inp.get("boundary_loops", 1) == 0 and h.get("volume_ratio") is not None and abs(1 - h["volume_ratio"]) > 0.0005:
        miss.append("volume")
    if dom["shape_number"]["max"] > 8: miss.append("shape_max")
    if dom["shape_number"]["mean"] > 1.25: miss.append("shape_mean")
    if dom["regular_fraction"] < 0.8: miss.append("regular")
    if fin is not None:
        for key in ("components", "boundary_loops", "genus"):
            if key in inp and fin[key] != inp[key]: miss.append("topo_" + key)
        if fin["non_manifold_edges"]: miss.append("nonmanifold")
    return miss

hdr = ("model", "faces", "coarse", "quads", "regular", "shp_mean", "shp_max", "hausdorff", "rms", "vol",
       "flip", "selfint", "atlas", "secs", "exit", "misses")
fmt = "%-44s %8s %6s %6s %7s %8s %9s %9s %8s %7s %6s %7s %6s %7s %4s  %s"
print(fmt % hdr)
tsv = open(os.path.join(work, "sweep.tsv"), "w")
tsv.write("\t".join(hdr) + "\n")
ok = refused = failed = quality_ok = 0
time_limit = float(os.environ.get("QUADPARAM_SWEEP_TIME_LIMIT", "30"))
for model, out, rc, secs, base in rows:
    name = os.path.relpath(os.path.realpath(model), data) if os.path.realpath(model).startswith(data) else model
    cells = [name] + ["-"] * 12 + ["%.1f" % secs, str(rc)]
    misses = []
    if rc == 0 and os.path.exists(os.path.join(out, "report.json")):
        r = json.load(open(os.path.join(out, "report.json")))
        fin = None
        levels = sorted(glob.glob(os.path.join(out, "level*.obj")), key=lambda p: int(p.rsplit("level", 1)[1][:-4]))
        if levels: fin = level_topology(levels[-1])
        inp, dom, h, a = r["input"], r["domain"], r["hierarchy"], r.get("atlas", {})
        vol = h.get("volume_ratio")
        cells[1:13] = [str(inp["triangles"]), str(dom["coarse_faces"]), str(dom["quads"]),
                       "%.3f" % dom["regular_fraction"], "%.3f" % dom["shape_number"]["mean"],
                       "%.4g" % dom["shape_number"]["max"], "%.5f" % h["hausdorff"], "%.5f" % h["rms"],
                       "%.4f" % vol if vol is not None else "-", str(h["flipped_faces"]),
                       self_int_cell(h), "%.3f" % a.get("utilization", 0)]
        misses = target_misses(r, fin)
        if not misses: quality_ok += 1
        if secs > time_limit: misses.append("time")
        if misses: failed += 1
        else: ok += 1
    elif rc == 3:
        refused += 1
        log = open(base + ".log").read().strip().splitlines()
        misses = ["refused: " + (log[-1][:90] if log else "?")]
    else:
        failed += 1
        log = open(base + ".log").read().strip().splitlines() if os.path.exists(base + ".log") else []
        misses = ["exit %d%s" % (rc, " (timeout)" if rc in (124, 137) else "") + (": " + log[-1][:80] if log else "")]
    cells.append(",".join(misses) if misses else "ok")
    print(fmt % tuple(cells))
    tsv.write("\t".join(cells) + "\n")
print("summary: %d models, %d meet every target, %d miss one or more, %d refused (exit 3); "
      "%d meet every quality target when time is left aside" % (len(rows), ok, failed, refused, quality_ok))
PY
