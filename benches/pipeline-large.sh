#!/usr/bin/env bash
# The pipeline on a large run against DuckDB on the same events. Makes a run of COPIES times
# RUN_DIR's events (each copy's particle ids offset by 1e7, the same times: 11 copies of an 8 s
# strip run are about the events of a 30 s run of the full deck), then times, REPS times each:
# pipelines/metrics.yaml (window detected, every metric and figure), benches/eq1-partition.yaml
# (fates, partition, Equation 1 over a given window) and docs/duckdb-query.sql (the same
# quantities) in DuckDB on 2 threads and on 1. Needs the test venv (.venv, tests/requirements.txt)
# or python3 with pyarrow and duckdb. SCREENFLOW_BIN times another build (an A/B in one sitting).
#
#   benches/pipeline-large.sh RUN_DIR [COPIES] [REPS] [T0 T1]
set -euo pipefail
run=${1:?usage: benches/pipeline-large.sh RUN_DIR [COPIES] [REPS] [T0 T1]}
copies=${2:-11}
reps=${3:-3}
t0=${4:-3.5}
t1=${5:-8.0}
root=$(cd "$(dirname "$0")/.." && pwd)
py=${SCREENFLOW_PYTHON:-$root/.venv/bin/python}
[ -x "$py" ] || py=python3
if [ -z "${SCREENFLOW_BIN:-}" ]; then (cd "$root" && cargo build --quiet); fi
bin=${SCREENFLOW_BIN:-$root/target/debug/screenflow}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/big/events"
cp "$run/manifest.json" "$tmp/big/"
"$py" - "$run/events" "$tmp/big/events" "$copies" <<'PY'
import glob, sys
import pyarrow as pa, pyarrow.compute as pc, pyarrow.parquet as pq
src, dst, copies = sys.argv[1], sys.argv[2], int(sys.argv[3])
n = 0
for k in range(copies):
    for part in sorted(glob.glob(f"{src}/part-*.parquet")):
        t = pq.read_table(part)
        i = t.schema.get_field_index("particle_id")
        ids = pc.add(t.column(i), pa.scalar(k * 10_000_000, pa.uint64()))
        t = t.set_column(i, "particle_id", ids)
        pq.write_table(t, f"{dst}/part-{n:05d}.parquet", compression="zstd")
        n += 1
rows = pq.ParquetDataset(dst).read(columns=["time_s"]).num_rows
print(f"{rows} events in {n} parts")
PY
timed() { /usr/bin/time -f "%e s wall, %M kB" "$@" 2>&1 >/dev/null | tail -n 1; }
for r in $(seq "$reps"); do
  echo "rep $r: metrics.yaml:       $(timed "$bin" pipeline "$root/pipelines/metrics.yaml" --run "$tmp/big" --out "$tmp/m" --quiet)"
  echo "rep $r: eq1-partition.yaml: $(timed "$bin" pipeline "$root/benches/eq1-partition.yaml" --run "$tmp/big" --out "$tmp/e" --quiet --set window_start_s="$t0" --set window_end_s="$t1")"
  for threads in 2 1; do
    "$py" - "$root/docs/duckdb-query.sql" "$tmp/big" "$t0" "$t1" "$threads" "$tmp/e/efficiency.json" <<'PY'
import json, re, sys, time
import duckdb
sql, run, t0, t1, threads, eq1 = sys.argv[1:7]
cut = json.load(open(eq1))[0]["cut_size_mm"]  # the cut the pipeline used (the aperture width)
q = open(sql).read().replace("RUN/", run + "/")
q = re.sub(r"SELECT [0-9.]+ AS t0, [0-9.]+ AS t1", f"SELECT {t0} AS t0, {t1} AS t1", q)
q = re.sub(r"[0-9.]+ AS cut_mm", f"{cut} AS cut_mm", q)
con = duckdb.connect()
con.execute(f"SET threads = {threads}")
start = time.perf_counter()
con.execute(q).fetchall()
print(f"       DuckDB, {threads} thread(s): {time.perf_counter() - start:.2f} s wall")
PY
  done
done
