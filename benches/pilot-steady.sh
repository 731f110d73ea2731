#!/usr/bin/env bash
# The study's pilot screen at steady state (scenes/bench-pilot-steady.yaml: 40,794 spheres on the
# open-area 7 x 7 deck, fed at 25 t/h, 0.1 s): wall time per simulated second, particle-steps/s
# and the split of a step, on 1 and 2 threads, REPS runs each (alternating), from the README's
# build. Prints one line per run and the medians.
#
#   benches/pilot-steady.sh [REPS] [SCENE]    (SCREENFLOW_BIN=... times another build)
set -euo pipefail
reps=${1:-2}
root=$(cd "$(dirname "$0")/.." && pwd)
scene=${2:-$root/scenes/bench-pilot-steady.yaml}
if [ -z "${SCREENFLOW_BIN:-}" ]; then (cd "$root" && cargo build --quiet); fi
bin=${SCREENFLOW_BIN:-$root/target/debug/screenflow}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$reps"); do
  for threads in 1 2; do
    rm -rf "$tmp/run"
    "$bin" simulate "$scene" --out "$tmp/run" --threads "$threads" --quiet
    python3 - "$tmp/run/manifest.json" "$threads" <<'PY' | tee -a "$tmp/rows.txt"
import json, sys
m = json.load(open(sys.argv[1]))
s = m["step_split"]
wall = s["wall_time_s"]
parts = ["integrate", "neighbour_rebuild", "pair_contacts", "walls_and_kick", "rigid_bodies", "feeder", "particle_changes", "fates", "output", "other"]
split = " ".join(f"{p} {100 * s[p + '_s'] / wall:.1f}%" for p in parts)
per_s = wall / m["simulated_time_s"]
print(f"threads {sys.argv[2]}: {per_s:.0f} s per simulated second, {m['particle_steps'] / wall:.3e} particle-steps/s, "
      f"{m['sphere_steps'] / wall:.3e} sphere-steps/s, {s['neighbour_rebuilds']} rebuilds ({s['forced_rebuilds']} forced) | {split}")
PY
  done
done
python3 - "$tmp/rows.txt" <<'PY'
import re, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    t, per_s = re.match(r"threads (\d): (\d+) s per simulated second", line).groups()
    rows.setdefault(t, []).append(float(per_s))
for t, v in sorted(rows.items()):
    print(f"median of {len(v)}, {t} thread(s): {statistics.median(v):.0f} s of wall time per simulated second")
PY
