# expect: steps.steady.steady_state.batches
# expect: at least 2 batches
inputs: {events: {}, manifest: {}}
steps:
  steady:
    steady_state: {bin_s: 0.25, tolerance: 0.05, holdup_tolerance: 0.05, batches: 1}
