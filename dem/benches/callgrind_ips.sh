#!/usr/bin/env bash
# Instructions per particle-step (callgrind) for dem and LAMMPS on the same bed, as the difference
# of two runs of N1 and N2 steps (removes start-up and file reading).
# Usage (from dem/): benches/callgrind_ips.sh BED N1 N2     e.g. benches/callgrind_ips.sh small 500 2500
set -euo pipefail
bed=${1:-small}; n1=${2:-500}; n2=${3:-2500}
bench=${BENCH_DIR:-$(cd "$(dirname "$0")/../../.." && pwd)/shared/bench}
[ -f "$bench/bed-$bed.csv" ] || bench=/work/shared/bench
cargo build --release --example bed >/dev/null 2>&1
tmp=$(mktemp -d); cp "$bench/in.bench" "$bench/bed-$bed.data" "$tmp/"
np=$(($(wc -l < "$bench/bed-$bed.csv") - 1))
ir() { grep -oE 'Collected : [0-9]+' "$1" | awk '{print $3}'; }
for n in $n1 $n2; do
  valgrind --tool=callgrind --callgrind-out-file="$tmp/d.$n" ../target/release/examples/bed "$bench/bed-$bed.csv" --steps "$n" --threads 1 > /dev/null 2> "$tmp/d.$n.log"
  (cd "$tmp" && valgrind --tool=callgrind --callgrind-out-file="l.$n" lmp -in in.bench -var data "bed-$bed.data" -var nsteps "$n" -screen none -log none > /dev/null 2> "l.$n.log")
done
python3 -c "
np=$np; d=($(ir $tmp/d.$n2.log)-$(ir $tmp/d.$n1.log))/(np*($n2-$n1)); l=($(ir $tmp/l.$n2.log)-$(ir $tmp/l.$n1.log))/(np*($n2-$n1))
print(f'bed-$bed, steps $n1..$n2: dem {d:.0f} instructions/particle-step, lammps {l:.0f}, ratio {l/d:.2f}')"
rm -rf "$tmp"
