# run: missing
# expect: inputs
# expect: missing run
# expect: does not exist
inputs: {events: {}, manifest: {}}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
