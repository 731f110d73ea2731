# expect: steps.fates
# expect: unknown variant `fatez`
# expect: expected one of `steady_state`
inputs: {events: {}, manifest: {}}
steps:
  fates:
    fatez:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
