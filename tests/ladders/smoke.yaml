# The CI ladder: the smoke scene cut to 1 s (a dozen seconds a run), a fixed window, five knobs;
# one level of the time step is far past the stable limit, on purpose: it must stop unstable
# and be a row of the report with its cause.
description: error against run time on the smoke scene, for the tests
scene: ../../scenes/smoke.yaml
set: [time.duration_s=1.0]
pipeline: ../pipelines/good/fixed_window.yaml
pipeline_set: [start_s=0.4, end_s=1.0, batches=4, cut_size_mm=10.5]
knobs:
  time_step:
    doc: the time step as a fraction of the smallest Rayleigh time (the scene's 5e-6 s is 8.6 %)
    reference: scene
    levels:
      scene: []
      rayleigh_0.15: [time.dt_s=null, time.dt_rayleigh_fraction=0.15, stability.min_steps_per_contact=10]
      rayleigh_0.9: [time.dt_s=null, time.dt_rayleigh_fraction=0.9, stability.max_dt_fraction_of_rayleigh=1.0, stability.min_steps_per_contact=2]
  youngs_modulus:
    doc: every material's Young's modulus scaled, the time step kept
    reference: scene
    levels:
      scene: []
      scale_0.5: [fidelity.youngs_modulus_scale=0.5]
  deck_profile:
    doc: the plate's thickness (the scene's 10 mm, and a sheet)
    reference: scene
    levels:
      scene: []
      sheet: [deck.thickness_mm=0]
  width:
    doc: a strip of 3 aperture pitches across with periodic sides instead of the 300 mm deck with its side walls
    reference: scene
    levels:
      scene: []
      strip_3: [fidelity.strip_pitches=3]
  window:
    doc: the reference run analysed as if it had stopped at 0.7 s, and with 0.2 s more warm-up discarded (analysis-only levels)
    reference: scene
    levels:
      scene: []
      until_0.7: {until_s: 0.7, pipeline_set: [end_s=0.7]}
      start_0.6: {pipeline_set: [start_s=0.6]}
