# expect: params.bin_s.default
# expect: expected a number (the parameter's type)
inputs: {events: {}, manifest: {}}
params:
  bin_s: {type: float, default: quarter}
steps:
  steady:
    steady_state: {bin_s: $bin_s, tolerance: 0.05, holdup_tolerance: 0.05, batches: 10}
