# The optional diagnostics table, read by SQL (its list column included).
inputs:
  events: {}
  diagnostics: {optional: true}
steps:
  holdup:
    sql:
      query: SELECT time_s, on_deck_mass_kg, on_deck_mass_by_class_kg FROM diagnostics ORDER BY time_s
  mean_holdup:
    sql:
      query: SELECT AVG(on_deck_mass_kg) AS mean_on_deck_kg FROM holdup
