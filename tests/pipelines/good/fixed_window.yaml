# A window given as numbers (no steady-state detection), for runs whose window is known.
# Needs cut_size_mm when the manifest has no deck.
inputs:
  events: {}
  manifest: {}
params:
  start_s: {type: float, default: 0.0}
  end_s: {type: float, default: 4.0}
  batches: {type: int, default: 4}
  cut_size_mm: {type: float, default: null}
steps:
  fates:
    fates:
      window: {fixed: {start_s: $start_s, end_s: $end_s, batches: $batches}}
  partition:
    partition: {fates: fates}
  efficiency:
    efficiency:
      window: {fixed: {start_s: $start_s, end_s: $end_s, batches: $batches}}
      cut_size_mm: $cut_size_mm
  cut_points:
    cut_points: {partition: partition}
  residence:
    residence_time:
      window: {fixed: {start_s: $start_s, end_s: $end_s, batches: $batches}}
      histogram_bin_s: 0.1
  # SQL over a SQL step over a built-in step.
  fine_classes:
    sql:
      query: SELECT size_class, size_mm, passed_mass_kg FROM fates WHERE size_mm < ${cut_size_mm}
  fine_total:
    sql:
      query: SELECT SUM(passed_mass_kg) AS passed_fine_kg, COUNT(*) AS classes FROM fine_classes
outputs:
  fine_total: {formats: [parquet, csv, json]}
summary:
  fates: fates
  efficiency: efficiency
  partition: partition
  cut_points: cut_points
  residence_time: residence
  target_rel_se: 0.01
