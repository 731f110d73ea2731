# expect: steps.fates.fates.window.steady_state
# expect: unknown step `stedy`
inputs: {events: {}, manifest: {}}
steps:
  steady:
    steady_state: {bin_s: 0.25, tolerance: 0.05, holdup_tolerance: 0.05, batches: 10}
  fates:
    fates:
      window: {steady_state: stedy}
