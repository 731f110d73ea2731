#!/usr/bin/env bash
# Dense vibrated bed (shared/bench/README.md): screenflow's dem core against LAMMPS, alternating
# runs in one sitting. Usage (from dem/): benches/bed_compare.sh BED STEPS REPS [THREADS...]
#   BED = small | mono | psd ; e.g. benches/bed_compare.sh psd 5000 3 1 2
# Needs `lmp` (Debian package lammps) and mpirun. Prints one line per run and the medians.
set -euo pipefail
bed=${1:-small}; steps=${2:-2000}; reps=${3:-3}; shift 3 || true
threads=("${@:-1}")
bench=${BENCH_DIR:-$(cd "$(dirname "$0")/../../.." && pwd)/shared/bench}
[ -f "$bench/bed-$bed.csv" ] || bench=/work/shared/bench
cargo build --release --example bed >/dev/null 2>&1
tmp=$(mktemp -d)
cp "$bench/in.bench" "$bench/bed-$bed.data" "$tmp/"
out=$tmp/results.txt
for r in $(seq "$reps"); do
  for t in "${threads[@]}"; do
    line=$(../target/release/examples/bed "$bench/bed-$bed.csv" --steps "$steps" --threads "$t" 2>/dev/null)
    rate=$(echo "$line" | grep -oE '[0-9.]+e[0-9]+ particle-steps/s' | cut -d' ' -f1)
    cpu=$(echo "$line" | grep -oE '[0-9.]+e[0-9]+ per cpu-second' | cut -d' ' -f1)
    echo "dem $t $rate $cpu $(cut -d' ' -f1 /proc/loadavg)" | tee -a "$out"
    if [ "$t" = 1 ]; then
      (cd "$tmp" && lmp -in in.bench -var data "bed-$bed.data" -var nsteps "$steps" -screen none -log l.log >/dev/null 2>&1)
    else
      (cd "$tmp" && mpirun --allow-run-as-root -np "$t" lmp -in in.bench -var data "bed-$bed.data" -var nsteps "$steps" -screen none -log l.log >/dev/null 2>&1)
    fi
    lt=$(grep "Loop time" "$tmp/l.log" | awk '{print $4}')
    n=$(grep "Loop time" "$tmp/l.log" | awk '{print $(NF-1)}')
    cu=$(grep "CPU use" "$tmp/l.log" | grep -oE '[0-9.]+% CPU' | tr -d '% CPU')
    echo "lammps $t $(python3 -c "print(f'{$n*$steps/$lt:.4e} {$n*$steps/($lt*$cu/100/$t):.4e}')") $(cut -d' ' -f1 /proc/loadavg)" | tee -a "$out"
  done
done
python3 - "$out" "$bed" "$steps" <<'PY'
import sys, statistics, collections
rows = collections.defaultdict(list)
cpu = collections.defaultdict(list)
for l in open(sys.argv[1]):
    c, t, v, u, load = l.split(); rows[(c, int(t))].append(float(v)); cpu[(c, int(t))].append(float(u))
print(f"bed-{sys.argv[2]}, {sys.argv[3]} steps, medians, particle-steps/s (wall clock; in brackets per CPU-second of each process):")
for t in sorted({t for _, t in rows}):
    d = statistics.median(rows[('dem', t)]); m = statistics.median(rows[('lammps', t)])
    dc = statistics.median(cpu[('dem', t)]); mc = statistics.median(cpu[('lammps', t)])
    print(f"  {t} thread(s): dem {d:.3e} [{dc:.3e}]  lammps {m:.3e} [{mc:.3e}]  ratio {d/m:.2f} [{dc/mc:.2f}]")
PY
rm -rf "$tmp"
