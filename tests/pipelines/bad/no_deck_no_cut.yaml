# run: no_deck
# expect: steps.efficiency.efficiency.cut_size_mm
# expect: has no deck
# expect: give cut_size_mm (--set cut_size_mm=...)
inputs: {events: {}, manifest: {}}
params:
  cut_size_mm: {type: float, default: null}
steps:
  efficiency:
    efficiency:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
      cut_size_mm: $cut_size_mm
