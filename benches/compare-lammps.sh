#!/usr/bin/env bash
# screenflow against LAMMPS on the dense vibrated bed (../shared/bench/README.md): the same
# packing, the same steps, alternating runs in one sitting; prints both figures and the ratio.
#
#   benches/compare-lammps.sh [BED] [STEPS] [REPS] [THREADS]
#   BED = small | mono | psd (default psd), STEPS default 5000, REPS default 3, THREADS default 1
#
# screenflow runs `screenflow simulate scenes/bench-bed-BED.yaml` (with its duration set to STEPS
# steps) and reads particle_steps_per_s from the run's manifest.json; LAMMPS runs
# ../shared/bench/in.bench and its rate is atoms * steps / loop time. Installs LAMMPS (Debian
# package `lammps`) when `lmp` is missing.
set -euo pipefail
bed=${1:-psd}; steps=${2:-5000}; reps=${3:-3}; threads=${4:-1}
root=$(cd "$(dirname "$0")/.." && pwd)
bench=${BENCH_DIR:-$root/../shared/bench}
[ -f "$bench/bed-$bed.data" ] || { echo "no $bench/bed-$bed.data (set BENCH_DIR)" >&2; exit 2; }
if ! command -v lmp >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps >/dev/null
fi
if [ "$threads" -gt 1 ] && ! command -v mpirun >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq openmpi-bin >/dev/null
fi
(cd "$root" && cargo build --quiet)
bin=$root/target/debug/screenflow
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp "$bench/in.bench" "$bench/bed-$bed.data" "$tmp/"
# the bench scene with STEPS steps and its packing by absolute path
dt=5e-6
sed -e "s|^  duration_s: .*|  duration_s: $(python3 -c "print($steps * $dt)")|" \
    -e "s|file: data/|file: $root/scenes/data/|" \
    "$root/scenes/bench-bed-$bed.yaml" > "$tmp/scene.yaml"
results=$tmp/results.txt
for r in $(seq "$reps"); do
  rm -rf "$tmp/run"
  "$bin" simulate "$tmp/scene.yaml" --out "$tmp/run" --threads "$threads" --quiet
  python3 -c "import json; m = json.load(open('$tmp/run/manifest.json')); print('screenflow', m['particle_steps_per_s'])" | tee -a "$results"
  if [ "$threads" = 1 ]; then
    (cd "$tmp" && lmp -in in.bench -var data "bed-$bed.data" -var nsteps "$steps" -screen none -log l.log >/dev/null)
  else
    (cd "$tmp" && mpirun --allow-run-as-root -np "$threads" lmp -in in.bench -var data "bed-$bed.data" -var nsteps "$steps" -screen none -log l.log >/dev/null)
  fi
  python3 - "$tmp/l.log" "$steps" <<'PY' | tee -a "$results"
import re, sys
text = open(sys.argv[1]).read()
m = re.search(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", text)
print("lammps", int(m.group(3)) * int(m.group(2)) / float(m.group(1)))
PY
done
python3 - "$results" "$bed" "$steps" "$threads" <<'PY'
import statistics, sys
rows = {}
for line in open(sys.argv[1]):
    code, rate = line.split()
    rows.setdefault(code, []).append(float(rate))
s, l = statistics.median(rows["screenflow"]), statistics.median(rows["lammps"])
print(f"bed-{sys.argv[2]}, {sys.argv[3]} steps, {sys.argv[4]} thread(s), medians of {len(rows['lammps'])} alternating runs:")
print(f"  screenflow {s:.3e} particle-steps/s, LAMMPS {l:.3e}, ratio {s / l:.2f}")
PY
