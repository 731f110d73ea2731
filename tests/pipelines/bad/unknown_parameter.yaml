# expect: steps.efficiency.efficiency.cut_size_mm
# expect: unknown parameter `$cut_size`
inputs: {events: {}, manifest: {}}
params:
  cut_size_mm: {type: float, default: 10.5}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
  efficiency:
    efficiency:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
      cut_size_mm: $cut_size
