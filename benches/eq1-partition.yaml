# The quantities of docs/duckdb-query.sql as a pipeline: fates, the partition and Equation 1
# over a window you give (no detection), for benches/pipeline-large.sh to time against DuckDB.
#
#   screenflow pipeline benches/eq1-partition.yaml --run RUN_DIR --set window_start_s=3.5 --set window_end_s=8
description: fates, partition and Equation 1 over a given window (the DuckDB query's quantities)
inputs:
  events: {}
  manifest: {}
params:
  window_start_s: {type: float, default: 3.5, min: 0.0, doc: "the window's start (s)"}
  window_end_s: {type: float, default: 8.0, min: 0.0, doc: "the window's end (s)"}
steps:
  steady_state:
    steady_state:
      bin_s: 0.25
      tolerance: 0.05
      holdup_tolerance: 0.02
      window_start_s: $window_start_s
      window_end_s: $window_end_s
  fates:
    fates:
      window: {steady_state: steady_state}
  partition:
    partition:
      fates: fates
  efficiency:
    efficiency:
      window: {steady_state: steady_state}
outputs:
  partition: {formats: [parquet]}
  efficiency: {formats: [json]}
