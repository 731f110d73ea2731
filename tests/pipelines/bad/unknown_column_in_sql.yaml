# expect: steps.heavy.sql.query
# expect: unknown column in SQL
# expect: masss_kg
inputs: {events: {}, manifest: {}}
steps:
  heavy:
    sql:
      query: SELECT particle_id, masss_kg FROM events WHERE event = 'feed'
