# set: tolerance=-0.1
# expect: params.tolerance
# expect: --set tolerance: must be at least 0
inputs: {events: {}, manifest: {}}
params:
  tolerance: {type: float, default: 0.05, min: 0.0}
steps:
  steady:
    steady_state: {bin_s: 0.25, tolerance: $tolerance, holdup_tolerance: 0.05, batches: 10}
