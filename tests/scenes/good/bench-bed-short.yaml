# The small bench bed (scenes/bench-bed-small.yaml) for 200 steps.
name: bench-bed-short
seed: 1
time: {dt_s: 5.0e-6, duration_s: 0.001}
materials:
  rock: {density_kg_m3: 2700, youngs_modulus_pa: 5.0e7, poisson_ratio: 0.45}
contact: {normal: hertz, tangential: history, rolling: none}
interactions:
  - {between: [rock, rock], restitution: 0.3, sliding_friction: 0.5}
walls:
  - plane:
      material: rock
      point_m: [0, 0, 0]
      normal: [0, 0, 1]
      motion: {sinusoidal: {amplitude_mm: 4.0, frequency_hz: 25, direction: [0, 0, 1], phase_deg: -90}}
periodic: {x_m: [0, 0.095], y_m: [0, 0.095]}
particles: {file: ../../../scenes/data/bed-small.csv.zst, material: rock}
outputs:
  events: false
  states: {interval_s: 0.0005, columns: [velocity]}
