# expect: steps.first.sql
# expect: cycle between steps: first -> second -> first
inputs: {events: {}, manifest: {}}
steps:
  first:
    sql:
      query: SELECT * FROM second
  second:
    sql:
      query: SELECT * FROM first
