# Bad: a periodic interval shorter than twice the reach of two of the largest particles (2 mm
# radius: 2 x 2 + 1 = 5 mm; the interval 8 mm < 10 mm): a pair could meet through two images.
# expect: :20:17: periodic.x_m
# expect: the periodic interval is 8.0 mm long: at least 10.0 mm expected
name: periodic-too-small
seed: 1
time: {dt_s: 1.0e-6, duration_s: 0.001}
gravity: {vector_m_s2: [0, 0, -9.81]}
materials:
  glass: {density_kg_m3: 2500, youngs_modulus_pa: 1.0e9, poisson_ratio: 0.25}
contact: {normal: hertz, tangential: none, rolling: none, limit_force: true}
interactions:
  - {between: [glass, glass], restitution: 0.9, sliding_friction: 0.0}
walls:
  - plane:
      material: glass
      point_m: [0, 0, 0]
      normal: [0, 0, 1]
  - box: {material: glass, min_m: [-0.1, -0.05, -0.01], max_m: [0.1, 0.05, 0.2]}
periodic: {x_m: [0.0, 0.008]}
particles: {file: ../../data/three-spheres.csv, material: glass}
outputs:
  events: false
