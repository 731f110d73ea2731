# expect: steps.steady.steady_state.bin_s
# expect: expected a number or a parameter reference
inputs: {events: {}, manifest: {}}
steps:
  steady:
    steady_state: {bin_s: fast, tolerance: 0.05, holdup_tolerance: 0.05, batches: 10}
