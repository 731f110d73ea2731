# expect: steps.partition.partition.fates
# expect: `steady` is a steady_state step; a fates step is expected here
inputs: {events: {}, manifest: {}}
steps:
  steady:
    steady_state: {bin_s: 0.25, tolerance: 0.05, holdup_tolerance: 0.05, batches: 10}
  partition:
    partition: {fates: steady}
