# expect: steps.totals.sql.query
# expect: unknown table in SQL
# expect: 'fate'
inputs: {events: {}, manifest: {}}
steps:
  totals:
    sql:
      query: SELECT SUM(fed_mass_kg) AS fed FROM fate
