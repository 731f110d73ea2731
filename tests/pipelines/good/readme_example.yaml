# The example of README.md (kept in step by the good-pipelines test).
inputs:
  events: {}
  manifest: {}
params:
  cut_size_mm: {type: float, default: null, doc: "cut of Equation 1, mm; null = the aperture width"}
  batches: {type: int, default: 10, min: 2}
steps:
  steady:
    steady_state: {bin_s: 0.25, tolerance: 0.05, holdup_tolerance: 0.05, batches: $batches}
  fates:
    fates: {window: {steady_state: steady}}
  partition:
    partition: {fates: fates}
  efficiency:
    efficiency: {window: {steady_state: steady}, cut_size_mm: $cut_size_mm}
  cut_points:
    cut_points: {partition: partition}
  residence_time:
    residence_time: {window: {steady_state: steady}, histogram_bin_s: 0.1}
  products:
    sql:
      query: SELECT size_class, 100.0 * passed_mass_kg / SUM(passed_mass_kg) OVER () AS undersize_mass_percent FROM fates
outputs:
  fates: {formats: [parquet, csv]}
figures:
  partition_curve:
    partition_curve: {partition: partition, cut_points: cut_points}
summary:
  steady_state: steady
  fates: fates
  efficiency: efficiency
  partition: partition
  cut_points: cut_points
  residence_time: residence_time
  target_rel_se: 0.01
