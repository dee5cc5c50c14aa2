#!/usr/bin/env bash
# The Slurm example against a real single-node cluster: munged, slurmctld and slurmd started here on
# localhost (a munge key made on the spot, a minimal slurm.conf without cgroups), an array job of 3
# tasks of tools/slurm/quadparam_batch.sbatch over 6 small models; then every model's folder must
# be there, byte-identical to a plain `quadparam convert` of it (report.json without its timings),
# and the shards' batch-I-of-3.jsonl lines must add up to the 6. Prints PASS or FAIL and exits
# non-zero on failure, also when Slurm cannot be installed or started. Needs root (the daemons
# run as root) and Debian's slurm-wlm + munge (installed when missing). The daemons are stopped at
# the end whatever happens.
#   bash tests/slurm/run_slurm_test.sh [path/to/quadparam]     (default build/bin/quadparam)
set -uo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
exe="$(realpath "${1:-$repo/build/bin/quadparam}")"
shared="${QUADPARAM_SHARED_DATA:-$repo/../shared/data}"
work="$(mktemp -d /tmp/qp-slurm.XXXXXX)"
chmod 755 "$work"
t0=$SECONDS
say() { echo "slurm test: $*"; }
fail() {
  say "FAIL: $*"
  for log in "$work"/slurmctld.log "$work"/slurmd.log "$work"/munged.log "$work"/run/slurm-*.out; do
    [ -f "$log" ] && { echo "--- $log (last lines)"; tail -n 15 "$log"; }
  done
  exit 1
}
stop_daemons() {
  [ -n "${SLURM_CONF:-}" ] && command -v scancel > /dev/null && scancel --quiet --user=root 2> /dev/null
  for name in slurmd slurmctld munged; do
    pidfile="$work/$name.pid"
    [ -f "$pidfile" ] || continue
    pid="$(cat "$pidfile")"
    kill "$pid" 2> /dev/null || continue
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2> /dev/null || true
  done
  [ "${QP_SLURM_KEEP:-0}" = 1 ] || rm -rf "$work"
}
trap stop_daemons EXIT

[ -x "$exe" ] || fail "no quadparam executable at $exe (build first)"
[ "$(id -u)" = 0 ] || fail "needs root (slurmd and slurmctld run as root here)"
if ! command -v slurmctld > /dev/null || ! command -v slurmd > /dev/null || ! command -v munged > /dev/null; then
  say "installing slurm-wlm and munge"
  install() { DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurm-wlm munge >> "$work/apt.log" 2>&1; }
  install || { apt-get update >> "$work/apt.log" 2>&1 && install; } ||
    { tail -n 20 "$work/apt.log"; fail "cannot install slurm-wlm and munge"; }
fi

# --- munge: a fresh key, a private socket -----------------------------------------------------
mkdir -p "$work/munge" && chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$socket" --pid-file="$work/munged.pid" \
  --log-file="$work/munged.log" --seed-file="$work/munge/munge.seed" || fail "munged does not start"
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
munge --socket="$socket" -n | unmunge --socket="$socket" > /dev/null || fail "munge cannot encode and decode a credential"

# --- slurm.conf for one node on localhost, no cgroups (containers may lack them) -----------------
cpus="$(nproc)"
[ "$cpus" -gt 2 ] && cpus=2
mkdir -p "$work/state" "$work/spool" "$work/run"
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" << CONF
ClusterName=qptest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=10
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=qp Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -c -i || fail "slurmctld does not start"
slurmd -N localhost || fail "slurmd does not start"
ready=0
for _ in $(seq 120); do
  state="$(sinfo -h -N -o '%T' 2> /dev/null | head -n 1)"
  case "$state" in idle*|mixed*|allocated*) ready=1; break ;; esac
  sleep 0.5
done
[ "$ready" = 1 ] || fail "the node did not come up (state: ${state:-none})"
say "slurm up: $(sinfo -h -N -o '%N %T %c CPUs') after $((SECONDS - t0)) s"

# --- the library: 6 small models, one an OBJ + MTL + texture folder ------------------------------
lib="$work/run/lib"
mkdir -p "$lib/spot_textured" "$lib/corpus"
cp "$repo"/samples/spot_textured/spot.{obj,mtl} "$repo"/samples/spot_textured/spot_texture.png "$lib/spot_textured/"
for m in eight.obj pipe.obj cube_quads.obj tube_open.obj corpus/narrow_triangles.obj; do
  [ -f "$shared/$m" ] || fail "$shared/$m missing (../shared/data)"
  cp "$shared/$m" "$lib/$m"
done
models=(spot_textured/spot.obj eight.obj pipe.obj cube_quads.obj tube_open.obj corpus/narrow_triangles.obj)
opts=(--levels 2 --atlas-size 256)

# --- the array job --------------------------------------------------------------------------------
cd "$work/run"
timeout 900 sbatch --wait --array=0-2 --cpus-per-task=1 --chdir="$work/run" --output="$work/run/slurm-%A_%a.out" \
  --export="ALL,QUADPARAM=$exe" "$repo/tools/slurm/quadparam_batch.sbatch" lib -o out "${opts[@]}" \
  > "$work/sbatch.log" 2>&1
rc=$?
cat "$work/sbatch.log"
[ "$rc" = 0 ] || fail "the array job failed or timed out (sbatch --wait exit $rc)"
say "array job of 3 tasks done after $((SECONDS - t0)) s"

# --- checks ---------------------------------------------------------------------------------------
lines=0
for i in 0 1 2; do
  f="out/batch-$i-of-3.jsonl"
  [ -f "$f" ] || fail "$f missing: shard $i did not run"
  n="$(wc -l < "$f")"
  say "shard $i: $n models: $(python3 -c 'import json,sys; print(" ".join(json.loads(l)["output"]+"="+json.loads(l)["status"] for l in open(sys.argv[1])))' "$f")"
  [ "$n" -ge 1 ] || fail "shard $i converted nothing"
  lines=$((lines + n))
done
[ "$lines" = 6 ] || fail "the shards' batch.jsonl lines add up to $lines, not 6"
python3 - out/batch-*-of-3.jsonl << 'PY' || fail "a status line is not a done model, or a model is missing or twice"
import json, sys
outputs = []
for path in sys.argv[1:]:
    for line in open(path):
        j = json.loads(line)
        assert j["status"] == "done" and j["exit_code"] == 0, j
        outputs.append(j["output"])
expected = ["corpus/narrow_triangles.obj", "cube_quads.obj", "eight.obj", "pipe.obj", "spot_textured/spot.obj", "tube_open.obj"]
assert sorted(outputs) == expected, outputs
PY
for m in "${models[@]}"; do
  [ -f "out/$m/report.json" ] || fail "out/$m/report.json missing"
  "$exe" convert "lib/$m" -o "ref/$m" "${opts[@]}" --threads 2 --quiet || fail "plain convert of $m failed"
  (cd "ref/$m" && find . -type f | sort) > "$work/ref.list"
  (cd "out/$m" && find . -type f | sort) > "$work/out.list"
  cmp -s "$work/ref.list" "$work/out.list" || fail "$m: the batch wrote other files than convert: $(diff "$work/ref.list" "$work/out.list" | tr '\n' ' ')"
  while read -r f; do
    if [ "$f" = ./report.json ]; then
      python3 -c 'import json,sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for j in (a, b): j.pop("timings_s", None); j.pop("peak_rss_mb", None)
sys.exit(a != b)' "ref/$m/$f" "out/$m/$f" || fail "$m: report.json differs from convert's beyond timings"
    else
      cmp -s "ref/$m/$f" "out/$m/$f" || fail "$m: $f differs from plain convert's"
    fi
  done < "$work/ref.list"
done
say "PASS: 3 array tasks converted the 6 models once each, byte-identical to convert ($((SECONDS - t0)) s)"
