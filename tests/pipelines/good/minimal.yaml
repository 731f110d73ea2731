# The smallest useful pipeline: fates in a fixed window, written as CSV too.
inputs:
  events: {}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 0.0, end_s: 1000.0, batches: 2}}
outputs:
  fates: {formats: [csv]}
