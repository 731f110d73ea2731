-- The analyst's path: Equation 1, the undersize recovery and the partition curve of a run,
-- straight from its events with DuckDB, no screenflow needed.
--
--   duckdb -c ".read docs/duckdb-query.sql"      (after editing the two marked lines)
--
-- Edit RUN (the run directory) and the numbers on the `params` line: the steady window
-- [t0, t1) in seconds (summary.json `steady_window_s`) and the cut size in mm (summary.json
-- `cut_size_mm`, by default the aperture width). The results equal summary.json's
-- `efficiency`, `undersize_recovery` and `classes[*].partition_oversize` (the tests check it
-- to 1e-9).
--
-- The rules are those of the pipeline: a particle counts as fed when its feed event lies in
-- [t0, t1), and in a product when its pass / discharge event lies in [t0, t1); coarse means
-- size_mm >= cut (with a relative slack of 1e-9 for sizes converted from metres); lost mass
-- belongs to neither product.
WITH params AS (
  SELECT 1.5 AS t0, 12.0 AS t1, 10.5 AS cut_mm  -- params: steady window start, end (s), cut (mm)
),
ev AS (
  SELECT CAST(e.event AS VARCHAR) AS event,
         e.size_class,
         e.size_mm >= p.cut_mm * (1 - 1e-9) AS coarse,
         e.mass_kg
  FROM read_parquet('RUN/events/*.parquet') AS e, params AS p  -- RUN: the run directory
  WHERE e.time_s >= p.t0 AND e.time_s < p.t1
),
streams AS (
  SELECT SUM(mass_kg) FILTER (WHERE event = 'feed')                    AS fed,
         SUM(mass_kg) FILTER (WHERE event = 'feed' AND coarse)         AS fed_coarse,
         SUM(mass_kg) FILTER (WHERE event = 'feed' AND NOT coarse)     AS fed_fine,
         SUM(mass_kg) FILTER (WHERE event = 'discharge')               AS oversize,
         SUM(mass_kg) FILTER (WHERE event = 'discharge' AND coarse)    AS oversize_coarse,
         SUM(mass_kg) FILTER (WHERE event = 'pass' AND NOT coarse)     AS passed_fine
  FROM ev
),
fractions AS (
  -- f, c: mass fractions coarser than the cut in the feed and in the oversize (contract).
  SELECT fed_coarse / fed AS f, oversize_coarse / oversize AS c, passed_fine / fed_fine AS r
  FROM streams
)
SELECT 'efficiency' AS quantity, CAST(NULL AS INTEGER) AS size_class,
       (c - f) / (c * (1 - f)) AS value                       -- Equation 1
FROM fractions
UNION ALL
SELECT 'undersize_recovery', NULL, r FROM fractions
UNION ALL
SELECT 'partition_oversize', size_class,
       SUM(mass_kg) FILTER (WHERE event = 'discharge')
         / NULLIF(SUM(mass_kg) FILTER (WHERE event IN ('discharge', 'pass')), 0)
FROM ev
GROUP BY size_class
ORDER BY quantity, size_class;
