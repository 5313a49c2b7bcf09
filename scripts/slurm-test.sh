#!/usr/bin/env bash
# A real Slurm run of scripts/slurm-sweep.sh: starts a one-node
# Slurm cluster on this machine (Debian's slurm-wlm with munge, installed if missing),
# submits a small sweep map as a job array of N shards plus the dependent merge job,
# waits for both, and checks that the merged map equals the same map run unsharded
# (every dataset under /sweep, bit for bit). Then stops the daemons.
#
#   bash scripts/slurm-test.sh [N_SHARDS]      (default 3; needs root for apt-get and munge)
#
# scripts/test.sh runs it when it runs as root (it starts system daemons); see
# docs/validation.md ("A real Slurm run") for its output. RUBSIM=path/to/rubsim skips
# the release build.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
shards=${1:-3}
say() { printf 'slurm-test: %s\n' "$*" >&2; }

if [ "$(id -u)" -ne 0 ]; then say "needs root (starts munged, slurmctld, slurmd)"; exit 2; fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge with apt-get"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

rubsim=${RUBSIM:-}
if [ -z "$rubsim" ]; then
    cargo build --release --locked -q -p rubsim
    rubsim=${CARGO_TARGET_DIR:-$repo/target}/release/rubsim
fi
rubsim=$(realpath "$rubsim")

work=$(mktemp -d /tmp/rubsim-slurm.XXXXXX)
chmod 755 "$work"
host=$(hostname -s)
cleanup() {
    [ -f "$work/slurmd.pid" ] && kill "$(cat "$work/slurmd.pid")" 2>/dev/null || true
    [ -f "$work/slurmctld.pid" ] && kill "$(cat "$work/slurmctld.pid")" 2>/dev/null || true
    [ -n "${munge_pid:-}" ] && kill "$munge_pid" 2>/dev/null || true
}
trap cleanup EXIT

# munge: a key of our own and a socket in the work folder.
mkdir -p "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$work/munge"; chmod 711 "$work/munge"; chmod 400 "$work/munge/munge.key"
runuser -u munge -- /usr/sbin/munged --key-file="$work/munge/munge.key" \
    --socket="$work/munge/munge.socket" --pid-file="$work/munge/munged.pid" \
    --log-file="$work/munge/munged.log" --seed-file="$work/munge/munged.seed"
munge_pid=$(cat "$work/munge/munged.pid")

mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=rubsim-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
/usr/sbin/slurmctld -f "$SLURM_CONF"
/usr/sbin/slurmd -f "$SLURM_CONF"
for _ in $(seq 60); do
    sinfo -h -o '%t' 2>/dev/null | grep -q idle && break
    sleep 1
done
sinfo -h -o '%t' | grep -q idle || { say "the node did not come up:"; tail -n 20 "$work"/slurm*.log >&2; exit 1; }
say "one-node cluster up ($(sinfo -h -o '%D node, %c cpus, state %t'))"

# A small map: black-case-a, 3 μ × up/down = 6 sweeps of 5 speeds each.
base=configs/black-case-a.toml
head=$(sed '/^\[sweep\]/,$d' "$base")
cat > "$work/map.toml" <<CFG
$head
[sweep]
spin_min_rad_per_s = 0.026
spin_max_rad_per_s = 0.034
spin_steps = 5
settle_min_s = 20.0
settle_max_s = 40.0
check_window_s = 10.0
record_window_s = 20.0
spectrum_bins = 32
spectrum_max_rad_per_s = 3.0

[sweep.grid]
"contacts[*].friction_coefficient" = [0.2, 0.3, 0.4]
CFG

start=$(date +%s)
RUBSIM=$rubsim bash scripts/slurm-sweep.sh "$work/map.toml" "$work/merged.h5" "$shards" 1 | tee "$work/submit.txt"
for _ in $(seq 600); do
    [ -z "$(squeue -h 2>/dev/null)" ] && break
    sleep 1
done
[ -z "$(squeue -h)" ] || { say "jobs still queued after 600 s:"; squeue >&2; exit 1; }
elapsed=$(( $(date +%s) - start ))
[ -f "$work/merged.h5" ] || { say "no merged map; job logs:"; cat "$work"/merged.shards/slurm-*.out >&2; exit 1; }
say "array of $shards shards and the merge finished in ${elapsed} s"
ls "$work/merged.shards"

"$rubsim" sweep "$work/map.toml" -o "$work/unsharded.h5" --threads 1 --quiet --no-figure
python=${RUBSIM_PYTHON:-python3}
"$python" - "$work/merged.h5" "$work/unsharded.h5" <<'PY'
import sys
import h5py
import numpy as np

merged, single = (h5py.File(p, "r") for p in sys.argv[1:3])
names = []
merged["sweep"].visit(names.append)
compared = 0
for name in names:
    a, b = merged["sweep"][name], single["sweep"].get(name)
    if b is None:
        sys.exit(f"/sweep/{name} is missing from the unsharded map")
    if isinstance(a, h5py.Dataset):
        x, y = a[()], b[()]
        same = np.array_equal(x, y, equal_nan=True) if np.asarray(x).dtype.kind == "f" else np.array_equal(x, y)
        if not same:
            sys.exit(f"/sweep/{name} differs between the merged and the unsharded map")
        compared += 1
print(f"merged map equals the unsharded one: {compared} datasets under /sweep, bit for bit")
PY
