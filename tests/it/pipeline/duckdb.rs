//! The analyst's path: docs/duckdb-query.sql, run by real DuckDB over the same events, gives
//! the efficiency, undersize recovery and per-class partition of summary.json within 1e-9
//! (both sum the same masses in different orders: rounding differs by ~1e-16 relative).

use crate::pipeline::common::*;

#[test]
fn duckdb_query_gives_the_numbers_of_summary_json() {
    let dir = scratch("duckdb");
    let run = dir.join("run");
    let mut screen = Screen::study_like();
    screen.k_discharged[4] = 8; // misplaced oversize: E and R_u differ
    screen.lost_residue = Some((0, 9)); // lost mass, in neither product
    screen.build().write(&run, 4);
    let out = dir.join("metrics");
    run_pipeline(&metrics_yaml(), &run, &out, &[]).unwrap();
    let s = read_json(&out.join("summary.json"));
    let window = s["steady_window_s"].as_array().unwrap();
    let (t0, t1) = (window[0].as_f64().unwrap(), window[1].as_f64().unwrap());
    let cut = s["cut_size_mm"].as_f64().unwrap();

    let template = std::fs::read_to_string(crate_dir().join("docs/duckdb-query.sql")).unwrap();
    let sql: String = template
        .lines()
        .map(|line| {
            if line.contains("AS t0,") {
                format!("  SELECT {t0:?} AS t0, {t1:?} AS t1, {cut:?} AS cut_mm")
            } else {
                line.replace("RUN/events", &format!("{}/events", run.display()))
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let mut child = std::process::Command::new(python())
        .args(["-c", "import duckdb, json, sys; print(json.dumps(duckdb.sql(sys.stdin.read()).fetchall()))"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("python runs");
    use std::io::Write;
    child.stdin.take().unwrap().write_all(sql.as_bytes()).unwrap();
    let output = child.wait_with_output().unwrap();
    assert!(output.status.success(), "duckdb failed: {}", String::from_utf8_lossy(&output.stderr));
    let rows: Vec<(String, Option<u64>, Option<f64>)> = serde_json::from_slice(&output.stdout).unwrap();

    let get = |q: &str| rows.iter().find(|r| r.0 == q).and_then(|r| r.2).unwrap();
    assert_close(get("efficiency"), s["efficiency"].as_f64().unwrap(), 1e-9, "efficiency");
    assert_close(get("undersize_recovery"), s["undersize_recovery"].as_f64().unwrap(), 1e-9, "undersize recovery");
    assert!(
        (s["efficiency"].as_f64().unwrap() - s["undersize_recovery"].as_f64().unwrap()).abs() > 0.01,
        "the case distinguishes them"
    );
    let classes = s["classes"].as_array().unwrap();
    let partition: Vec<&(String, Option<u64>, Option<f64>)> =
        rows.iter().filter(|r| r.0 == "partition_oversize").collect();
    assert_eq!(partition.len(), classes.len());
    for (row, class) in partition.iter().zip(classes) {
        assert_eq!(row.1, class["size_class"].as_u64());
        assert_close(row.2.unwrap(), class["partition_oversize"].as_f64().unwrap(), 1e-9, "partition");
    }
}

/// The query README.md shows is the one tested above, word for word.
#[test]
fn readme_shows_the_tested_query() {
    let query = std::fs::read_to_string(crate_dir().join("docs/duckdb-query.sql")).unwrap();
    let body = &query[query.find("WITH params AS (").expect("the query starts with its params")..];
    let readme = std::fs::read_to_string(crate_dir().join("README.md")).unwrap();
    assert!(readme.contains(body.trim_end()), "README.md must show docs/duckdb-query.sql from `WITH params AS (` on");
}
