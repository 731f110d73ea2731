# expect: steps.fates.fates.window.fixed.end_s
# expect: must end after it starts
inputs: {events: {}, manifest: {}}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 5, end_s: 2, batches: 2}}
