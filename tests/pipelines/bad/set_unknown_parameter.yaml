# set: cutsize=1
# expect: params
# expect: --set cutsize=1: the pipeline has no parameter `cutsize`
inputs: {events: {}, manifest: {}}
params:
  cut_size_mm: {type: float, default: null}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
