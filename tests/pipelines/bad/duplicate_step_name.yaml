# expect: steps
# expect: duplicate name `fates`
inputs: {events: {}, manifest: {}}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
  fates:
    partition: {fates: fates}
