# The CI study: the smoke scene cut to a 3-pitch strip and 1 s, three plate profiles, two seeds
# (six runs of a few seconds each), analysed over a fixed window. It exercises the machinery
# (run, export, collect, findings), not the physics: at 1 s the verdicts are mostly unresolved.
description: plate profiles of the smoke scene, for the tests
pipeline: ../pipelines/good/fixed_window.yaml
pipeline_set: [start_s=0.4, end_s=1.0, batches=4, cut_size_mm=10.5]
set: [time.duration_s=1.0, fidelity.strip_pitches=3, outputs.checkpoint.interval_s=0.25]
seeds: [1, 2]
variants:
  sheet: {scene: ../../scenes/smoke.yaml, set: [deck.thickness_mm=0]}
  plate-3mm: {scene: ../../scenes/smoke.yaml, set: [deck.thickness_mm=3]}
  plate-10mm: {scene: ../../scenes/smoke.yaml}
series:
  thickness:
    variable: plate thickness (mm)
    points: {sheet: 0, plate-3mm: 3, plate-10mm: 10}
findings:
  thicker_plate_passes_less:
    text: a thicker plate passes fewer fines
    metric: undersize_recovery
    trend: decreasing
    series: thickness
  sheet_beats_plate:
    text: a sheet recovers more fines than a 10 mm plate
    metric: undersize_recovery
    greater: [[sheet, plate-10mm]]
