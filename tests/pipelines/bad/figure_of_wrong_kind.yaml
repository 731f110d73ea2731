# expect: figures.curve.partition_curve.partition
# expect: `fates` is a fates step; a partition step is expected here
inputs: {events: {}, manifest: {}}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
figures:
  curve:
    partition_curve: {partition: fates}
