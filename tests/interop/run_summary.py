"""What DuckDB sees in a run directory, as JSON (used by tests/it/simulate.rs).
Usage: run_summary.py RUN_DIR"""
import json
import sys

import duckdb

run = sys.argv[1]
con = duckdb.connect()
events = f"read_parquet('{run}/events/*.parquet')"
final = f"read_parquet('{run}/final_states/*.parquet')"
counts = {e: {"count": n, "mass_kg": m} for e, n, m in con.execute(
    f"select event::varchar, count(*), sum(mass_kg) from {events} group by 1").fetchall()}
# every particle: one feed event; at most one terminal event; terminal ones are not in the final state
per_particle = con.execute(f"""
    select max(feeds), max(terminals), count(*) from (
      select particle_id,
             count(*) filter (where event = 'feed') as feeds,
             count(*) filter (where event in ('pass', 'discharge', 'lost')) as terminals
      from {events} group by particle_id)""").fetchone()
on_deck_without_terminal = con.execute(f"""
    select count(*) from {final} f where not exists (
      select 1 from {events} e where e.particle_id = f.particle_id and e.event in ('pass', 'discharge', 'lost'))""").fetchone()[0]
final_rows, final_mass_ids = con.execute(f"select count(*), count(distinct particle_id) from {final}").fetchone()
classes = con.execute(f"select count(distinct size_class) from {events} where event = 'pass'").fetchone()[0]
json.dump({
    "events": counts,
    "max_feeds_per_particle": per_particle[0],
    "max_terminals_per_particle": per_particle[1],
    "particles": per_particle[2],
    "final_rows": final_rows,
    "final_distinct": final_mass_ids,
    "final_without_terminal": on_deck_without_terminal,
    "classes_passing": classes,
}, sys.stdout)
