# expect: steps.again.sql
# expect: cycle between steps: again -> again
inputs: {events: {}, manifest: {}}
steps:
  again:
    sql:
      query: SELECT * FROM again
