# expect: steps.fine.sql.query
# expect: unknown column in SQL
# expect: fed_mas
inputs: {events: {}, manifest: {}}
steps:
  fates:
    fates:
      window: {fixed: {start_s: 0, end_s: 1, batches: 2}}
  fine:
    sql:
      query: SELECT size_class, fed_mas FROM fates WHERE size_mm < 10
