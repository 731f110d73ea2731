# expect: steps.speeds.sql
# expect: reads `states`, which the run does not have
inputs: {events: {}, manifest: {}, states: {optional: true}}
steps:
  speeds:
    sql:
      query: SELECT particle_id, vx_m_s FROM states
