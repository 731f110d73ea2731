# expect: steps.fates.fates.events
# expect: unknown input or step `evnts`
inputs: {events: {}, manifest: {}}
steps:
  fates:
    fates:
      events: evnts
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
