#!/usr/bin/env bash
# A one-node Slurm cluster on this machine (Debian's slurm-wlm: munge, slurmctld and slurmd, run
# as root), and a study run on it through `screenflow study export --to slurm`: the job array,
# then the collect step that waits for it. The events of every run are compared with the same
# study run locally (`study run`): they must be the same (determinism).
#
#   sudo scripts/slurm-one-node.sh [STUDY] [SCREENFLOW]
#
# STUDY defaults to tests/studies/tiny.yaml, SCREENFLOW to target/debug/screenflow (built with
# `cargo build --locked`). It needs root (it installs packages and starts daemons) and leaves
# the daemons running; `scripts/slurm-one-node.sh --stop` stops them.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = "--stop" ]; then
  pkill -x slurmd || true; pkill -x slurmctld || true; pkill -x munged || true
  exit 0
fi
study="${1:-tests/studies/tiny.yaml}"
screenflow="$(realpath "${2:-target/debug/screenflow}")"
[ -x "$screenflow" ] || { echo "no screenflow at $screenflow: cargo build --locked first" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "run as root (it installs slurm-wlm and starts its daemons)" >&2; exit 2; }
started=$(date +%s)

if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge
fi

# munge: the key and the daemon
mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
[ -s /etc/munge/munge.key ] || dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
chmod 400 /etc/munge/munge.key
pgrep -x munged > /dev/null || runuser -u munge -- /usr/sbin/munged
munge -n | unmunge > /dev/null

# slurm: one node with this machine's CPUs and memory, one partition
host=$(hostname -s)
cpus=$(nproc)
memory_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat > /etc/slurm/slurm.conf <<EOF
ClusterName=screenflow
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SchedulerType=sched/backfill
NodeName=$host CPUs=$cpus RealMemory=$memory_mb State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
pgrep -x slurmctld > /dev/null || slurmctld
pgrep -x slurmd > /dev/null || slurmd
for _ in $(seq 60); do
  sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
  sleep 1
done
sinfo

# the study on the cluster, and the same study locally
work=$(mktemp -d /tmp/screenflow-slurm.XXXXXX)
"$screenflow" study export "$study" --out "$work/slurm" --to slurm --threads 1
submitted=$(bash "$work/slurm/export/slurm/submit.sh")
echo "$submitted"
array_job=$(echo "$submitted" | sed -E 's/array job ([0-9]+),.*/\1/')
collect_job=$(echo "$submitted" | sed -E 's/.*collect job ([0-9]+).*/\1/')
# requeue the first task once it has written a checkpoint, as a preemption would: Slurm stops it
# (SIGTERM, then SIGKILL) and runs it again, and the run resumes from its checkpoint
first="$work/slurm/$(sed -n 's/^  .\(variant=[^'"'"']*\).$/\1/p' "$work/slurm/export/slurm/study.sbatch" | head -1)"
requeued=no
for _ in $(seq 300); do
  if compgen -G "$first/checkpoint/*.ckpt" > /dev/null && ! grep -q '"status": *"complete"' "$first/manifest.json" 2>/dev/null; then
    scontrol requeue "${array_job}_0" && requeued=yes
    break
  fi
  grep -q '"status": *"complete"' "$first/manifest.json" 2>/dev/null && break
  sleep 0.1
done
echo "task 0 requeued while running: $requeued"
while squeue -h | grep -q .; do sleep 2; done
state=$(sacct -n -X -j "$collect_job" -o State 2>/dev/null | tr -d ' ' | head -1 || true)
[ -f "$work/slurm/study.parquet" ] || { echo "the collect job ($collect_job, $state) wrote no study.parquet; logs in $work/slurm/export/slurm/logs" >&2; exit 1; }
"$screenflow" study run "$study" --out "$work/local" --jobs "$cpus" --threads 1 --quiet

python=${SCREENFLOW_PYTHON:-.venv/bin/python}
"$python" - "$work" <<'EOF'
import duckdb, glob, os, sys
work = sys.argv[1]
runs = sorted(glob.glob(f"{work}/local/variant=*/seed=*"))
assert runs, "no local runs"
for local in runs:
    key = os.path.relpath(local, f"{work}/local")
    rows = lambda d: duckdb.sql(f"SELECT * FROM read_parquet('{d}/events/*.parquet') ORDER BY ALL").fetchall()
    a, b = rows(local), rows(f"{work}/slurm/{key}")
    assert a == b, f"{key}: the Slurm run's events differ from the local run's"
    print(f"{key}: {len(a)} events, the same on Slurm and locally")
table = duckdb.sql(f"SELECT count(*) FROM read_parquet('{work}/slurm/table/**/*.parquet', hive_partitioning = true) WHERE status = 'complete'").fetchall()[0][0]
assert table == len(runs), f"{table} complete runs collected of {len(runs)}"
print(f"collected by the Slurm collect job: {table} runs")
EOF
echo "slurm-one-node: the study ran as a job array on one node in $(( $(date +%s) - started )) s (work in $work)"
