# set: batches=ten
# expect: params.batches
# expect: --set batches=ten: expected an integer
inputs: {events: {}, manifest: {}}
params:
  batches: {type: int, default: 10}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 0, end_s: 1, batches: $batches}}
