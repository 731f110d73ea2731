# Clumps of the three bundled templates dropped in random orientations onto a static, level
# deck of 10 mm square apertures: the sieve-size tests (tests/it/clump_screen.rs) set the size.
name: clump-drop
seed: 5
time:
  dt_s: 2.0e-6
  duration_s: 0.6
materials:
  rock:
    density_kg_m3: 2700
    youngs_modulus_pa: 5.0e7
    poisson_ratio: 0.45
  steel:
    youngs_modulus_pa: 2.0e11
    poisson_ratio: 0.3
contact:
  normal: hertz
  tangential: history
  rolling: cdt
interactions:
  - between: [rock, rock]
    restitution: 0.3
    sliding_friction: 0.5
    rolling_friction: 0.01
  - between: [rock, steel]
    restitution: 0.3
    sliding_friction: 0.5
    rolling_friction: 0.01
deck:
  material: steel
  incline_deg: 0
  panels_along: 1
  panels_across: 1
  panel_length_mm: 150
  panel_width_mm: 150
  thickness_mm: 10
  apertures:
    shape: square
    width_mm: 10
    layout:
      count: {along: 5, across: 5}
  side_walls: {height_mm: 100}
  back_wall: {height_mm: 100}
feed:
  material: rock
  mass_rate_t_h: 1.5
  classes:
    - {size_mm: 11, mass_percent: 100, shape: clump, templates: {rock-blocky: 0.34, rock-elongated: 0.33, rock-flat: 0.33}}
  box:
    x_mm: [5, 145]
    y_mm: [5, 145]
    z_mm: [15, 60]
  initial_velocity_m_s: [0, 0, -1.0]
  templates:
    rock-blocky: {file: ../../../scenes/templates/rock-blocky.txt}
    rock-elongated: {file: ../../../scenes/templates/rock-elongated.txt}
    rock-flat: {file: ../../../scenes/templates/rock-flat.txt}
outputs:
  events: true
