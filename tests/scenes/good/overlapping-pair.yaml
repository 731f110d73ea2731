# Two spheres of radius 2 mm whose centres are 0.1 mm apart (97.5 % overlap): they spring
# apart at 70 m/s and the guard stops the run at its first check (the scene itself is
# valid; its state is not physical).
name: overlapping-pair
seed: 1
time: {dt_s: 1.0e-6, duration_s: 0.001}
materials:
  rock: {density_kg_m3: 2700, youngs_modulus_pa: 5.0e7, poisson_ratio: 0.45}
contact: {normal: hertz, tangential: history, rolling: none}
interactions:
  - {between: [rock, rock], restitution: 0.9, sliding_friction: 0.5}
walls:
  - plane: {material: rock, point_m: [0, 0, 0], normal: [0, 0, 1]}
particles: {file: ../../data/two-overlapping.csv, material: rock}
outputs:
  events: true
  diagnostics: {interval_s: 1.0e-5}
