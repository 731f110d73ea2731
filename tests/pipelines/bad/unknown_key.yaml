# expect: steps.steady.steady_state.tolerence
# expect: unknown field `tolerence`
inputs: {events: {}, manifest: {}}
steps:
  steady:
    steady_state:
      bin_s: 0.25
      tolerence: 0.05
      holdup_tolerance: 0.05
      batches: 10
