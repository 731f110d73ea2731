# Bad: a taper on a sheet deck, which has no aperture walls.
# expect: :41:16: deck.apertures.taper_deg
# expect: a sheet deck (thickness_mm: 0) has no aperture walls to taper
name: small-screen
seed: 7
time:
  dt_s: 5.0e-6
  duration_s: 0.5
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
  incline_deg: 10
  panels_along: 1
  panels_across: 1
  panel_length_mm: 150
  panel_width_mm: 150
  thickness_mm: 0
  apertures:
    shape: square
    width_mm: 10
    taper_deg: 5
    layout:
      count: {along: 5, across: 5}
  side_walls: {height_mm: 100}
  back_wall: {height_mm: 100}
vibration:
  amplitude_mm: 4
  frequency_hz: 25
  angle_deg: 95
feed:
  material: rock
  mass_rate_t_h: 1
  classes:
    - {size_mm: 12, mass_percent: 40, shape: sphere}
    - {size_mm: 6, mass_percent: 60, shape: sphere}
  box:
    x_mm: [10, 60]
    y_mm: [10, 140]
    z_mm: [20, 80]
  initial_velocity_m_s: [0, 0, -0.5]
outputs:
  events: true
  diagnostics: {interval_s: 0.01}
