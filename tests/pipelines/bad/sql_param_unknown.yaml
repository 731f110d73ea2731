# expect: steps.big.sql.query
# expect: unknown parameter `${cut}`
inputs: {events: {}, manifest: {}}
steps:
  big:
    sql:
      query: SELECT * FROM events WHERE size_mm > ${cut}
