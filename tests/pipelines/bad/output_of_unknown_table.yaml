# expect: outputs.fate
# expect: no step makes a table `fate`
inputs: {events: {}, manifest: {}}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
outputs:
  fate: {formats: [csv]}
