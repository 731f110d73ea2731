# expect: steps.events
# expect: is the name of an input
inputs: {events: {}, manifest: {}}
steps:
  events:
    sql:
      query: SELECT 1 AS one
