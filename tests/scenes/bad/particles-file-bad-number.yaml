# Bad: a particles file with a value that is not a number.
# expect: :21:19: particles.file
# expect: line 3, column z_m: `abc` is not a number
name: walls-and-file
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
      normal: [0, 0, 2]
      motion: {sinusoidal: {amplitude_mm: 1, frequency_hz: 50, direction: [0, 0, 1]}}
  - box: {material: glass, min_m: [-0.1, -0.05, -0.01], max_m: [0.1, 0.05, 0.2]}
periodic: {x_m: [-0.1, 0.1]}
particles: {file: ../../data/bad-number.csv, material: glass}
outputs:
  events: false
  states: {interval_s: 1.0e-4, columns: [velocity, angular_velocity, size]}
