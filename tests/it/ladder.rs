//! The ladder of fidelity levels (tests/ladders/smoke.yaml): every point runs or is kept, an
//! unstable one is a row with its cause, the report's numbers are the runs' own, a second
//! invocation runs nothing again, and the ladder's record stands for its runs once they are gone.

use crate::clump_screen::duckdb_rows;
use crate::common::{repo, scratch, screenflow, stderr};

#[test]
fn the_ladder_reports_error_against_run_time() {
    // the CI ladder with a record kept beside it, in scratch (its scene and pipeline absolute)
    let work = scratch("ladder-smoke-file");
    let text = std::fs::read_to_string(repo().join("tests/ladders/smoke.yaml"))
        .unwrap()
        .replace("../../scenes/", &format!("{}/scenes/", repo().display()))
        .replace("../pipelines/", &format!("{}/tests/pipelines/", repo().display()));
    let ladder = work.join("smoke.yaml");
    std::fs::write(&ladder, format!("{text}record: record\n")).unwrap();
    let out = scratch("ladder-smoke");
    let args = ["ladder", ladder.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "2", "--quiet"];
    let report_only = [&args[..], &["--report-only"]].concat();
    // before anything ran, the report has every point, not started, and nothing is simulated
    let nothing = screenflow(&report_only);
    assert_eq!(nothing.status.code(), Some(0), "{}", stderr(&nothing));
    let states = duckdb_rows(&out, "SELECT DISTINCT status FROM 'RUN/report.parquet'");
    assert_eq!(states, vec!["not_started".to_string()]);
    assert_eq!(duckdb_rows(&out, "SELECT count(*) FROM 'RUN/report.parquet'"), vec!["12".to_string()]);
    assert!(!out.join("knob=reference").exists(), "--report-only simulated something");
    let first = screenflow(&args);
    assert_eq!(first.status.code(), Some(0), "{}", stderr(&first));
    for f in ["report.parquet", "report.csv", "report.md", "figures/efficiency.png", "figures/d50_mm.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // one row per (knob, level): 3 + 2 + 2 + 2 + 3, the five reference rows and the two analysis-only
    // levels sharing one run
    let rows =
        duckdb_rows(&out, "SELECT knob, level, status, reference FROM 'RUN/report.parquet' ORDER BY knob, level");
    assert_eq!(rows.len(), 12, "{rows:?}");
    assert!(out.join("knob=reference/level=reference/manifest.json").exists());
    let unstable = duckdb_rows(&out, "SELECT status, cause FROM 'RUN/report.parquet' WHERE level = 'rayleigh_0.9'");
    assert!(unstable[0].starts_with("unstable") && unstable[0].contains("went unstable"), "{unstable:?}");
    for (knob, level) in [
        ("time_step", "rayleigh_0.15"),
        ("youngs_modulus", "scale_0.5"),
        ("deck_profile", "sheet"),
        ("width", "strip_3"),
    ] {
        let dir = out.join(format!("knob={knob}/level={level}"));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("metrics/summary.json")).unwrap()).unwrap();
        let reference: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("knob=reference/level=reference/metrics/summary.json")).unwrap(),
        )
        .unwrap();
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
        let row = duckdb_rows(
            &out,
            &format!(
                "SELECT status, wall_time_s, particle_steps, efficiency, efficiency_se, efficiency_diff, efficiency_diff_se, \
                 undersize_recovery_diff, class6_partition_oversize_diff, cpu_time_s FROM 'RUN/report.parquet' \
                 WHERE knob = '{knob}' AND level = '{level}'"
            ),
        );
        let v: Vec<&str> = row[0].split_whitespace().collect();
        assert_eq!(v[0], "complete", "{knob} {level}: {row:?}");
        let num = |i: usize| v[i].parse::<f64>().unwrap();
        assert_eq!(num(1), manifest["wall_time_s"].as_f64().unwrap());
        assert_eq!(num(9), manifest["cpu_time_s"].as_f64().unwrap());
        assert_eq!(num(2), manifest["particle_steps"].as_f64().unwrap());
        let (e, e_se) = (summary["efficiency"].as_f64().unwrap(), summary["efficiency_se"].as_f64().unwrap());
        let (r, r_se) = (reference["efficiency"].as_f64().unwrap(), reference["efficiency_se"].as_f64().unwrap());
        assert_eq!(num(3), e);
        assert_eq!(num(4), e_se);
        assert!((num(5) - (e - r)).abs() < 1e-15, "{knob}: diff");
        assert!((num(6) - e_se.hypot(r_se)).abs() < 1e-15, "{knob}: diff se");
        let recovery =
            summary["undersize_recovery"].as_f64().unwrap() - reference["undersize_recovery"].as_f64().unwrap();
        assert!((num(7) - recovery).abs() < 1e-15);
        // a class's partition coefficient, from summary.json's classes (class 6: 4.7 mm)
        let p = |s: &serde_json::Value| s["classes"][6]["partition_oversize"].as_f64().unwrap();
        assert_eq!(summary["classes"][6]["size_class"], 6);
        assert!((num(8) - (p(&summary) - p(&reference))).abs() < 1e-15, "{knob}: class 6");
    }
    // Analysis-only levels: the reference run analysed again, into their own directories; the
    // run stopped at 0.7 s costs what the diagnostics say it had cost at 0.7 s, and another
    // window of the same run differs from the reference's by the events they do not share: with
    // s2 = se_ref^2 L_ref, se^2 = s2 (1/L + 1/L_ref - 2 overlap / (L L_ref)).
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let reference = read(&out.join("knob=reference/level=reference/metrics/summary.json"));
    let reference_manifest = read(&out.join("knob=reference/level=reference/manifest.json"));
    let at_0_7 = duckdb_rows(
        &out.join("knob=reference/level=reference"),
        "SELECT max(wall_time_s), max(time_s), max(cpu_time_s) FROM 'RUN/diagnostics/*.parquet' WHERE time_s <= 0.7 + 1e-9",
    );
    let at_0_7: Vec<f64> = at_0_7[0].split_whitespace().map(|v| v.parse().unwrap()).collect();
    let whole = |k: &str| reference_manifest[k].as_f64().unwrap();
    for (level, wall, simulated, cpu) in
        [("until_0.7", at_0_7[0], at_0_7[1], at_0_7[2]), ("start_0.6", whole("wall_time_s"), 1.0, whole("cpu_time_s"))]
    {
        let dir = out.join(format!("knob=window/level={level}"));
        assert!(!dir.join("manifest.json").exists(), "{level}: no run of its own");
        let summary = read(&dir.join("metrics/summary.json"));
        let row = duckdb_rows(
            &out,
            &format!(
                "SELECT status, wall_time_s, simulated_time_s, undersize_recovery, undersize_recovery_diff_se, particle_steps, cpu_time_s FROM 'RUN/report.parquet' WHERE knob = 'window' AND level = '{level}'"
            ),
        );
        let v: Vec<&str> = row[0].split_whitespace().collect();
        assert_eq!(v[0], "complete", "{level}: {row:?}");
        let num = |i: usize| v[i].parse::<f64>().unwrap();
        assert_eq!(num(1), wall, "{level}: wall time");
        assert_eq!(num(6), cpu, "{level}: CPU time");
        assert!((num(2) - simulated).abs() < 1e-9, "{level}: simulated time {}", num(2));
        assert_eq!(num(3), summary["undersize_recovery"].as_f64().unwrap(), "{level}: its own analysis");
        let se_ref = reference["undersize_recovery_se"].as_f64().unwrap();
        let window = |s: &serde_json::Value| {
            (s["steady_window_s"][0].as_f64().unwrap(), s["steady_window_s"][1].as_f64().unwrap())
        };
        let ((a, b), (a_ref, b_ref)) = (window(&summary), window(&reference));
        let (l, l_ref, overlap) = (b - a, b_ref - a_ref, (b.min(b_ref) - a.max(a_ref)).max(0.0));
        let by_hand = (se_ref * se_ref * l_ref * (1.0 / l + 1.0 / l_ref - 2.0 * overlap / (l * l_ref))).sqrt();
        assert!((num(4) - by_hand).abs() < 1e-12, "{level}: diff se {} against {by_hand}", num(4));
        assert!(num(4) > 0.0, "{level}: the two windows do not hold the same events");
        let full = reference_manifest["particle_steps"].as_f64().unwrap();
        assert!(num(5) <= full * (1.0 + 1e-12) && num(5) > 0.0, "{level}: particle-steps {} of {full}", num(5));
    }
    // a second invocation keeps every run: nothing is simulated again
    let stamp = |p: &str| std::fs::metadata(out.join(p)).unwrap().modified().unwrap();
    let before = stamp("knob=time_step/level=rayleigh_0.15/manifest.json");
    let again = screenflow(&args);
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    assert_eq!(stamp("knob=time_step/level=rayleigh_0.15/manifest.json"), before);

    // The record: one file per run (the unstable one too) and per analysis-only level. With the
    // runs gone the ladder simulates nothing and writes the same report, to the byte.
    let record = work.join("record");
    for file in [
        "knob=reference/level=reference/result.json",
        "knob=time_step/level=rayleigh_0.9/result.json",
        "knob=width/level=strip_3/result.json",
        "knob=window/level=until_0.7/analysis.json",
        "knob=window/level=start_0.6/analysis.json",
    ] {
        assert!(record.join(file).exists(), "{file}");
    }
    let report = std::fs::read_to_string(out.join("report.csv")).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    let from_record = screenflow(&args);
    assert_eq!(from_record.status.code(), Some(0), "{}", stderr(&from_record));
    assert!(!out.join("knob=reference/level=reference/manifest.json").exists(), "the base was simulated again");
    assert_eq!(std::fs::read_to_string(out.join("report.csv")).unwrap(), report);
    let again = screenflow(&report_only);
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    assert_eq!(std::fs::read_to_string(out.join("report.csv")).unwrap(), report, "--report-only from the record");
}

#[test]
fn a_bad_ladder_is_refused_before_anything_runs() {
    let dir = scratch("ladder-bad");
    let file = dir.join("bad.yaml");
    let good = std::fs::read_to_string(crate::common::repo().join("tests/ladders/smoke.yaml"))
        .unwrap()
        .replace(
            "scene: ../../scenes/smoke.yaml",
            &format!("scene: {}", crate::common::repo().join("scenes/smoke.yaml").display()),
        )
        .replace(
            "pipeline: ../pipelines/good/fixed_window.yaml",
            &format!("pipeline: {}", crate::common::repo().join("tests/pipelines/good/fixed_window.yaml").display()),
        );
    // a level's scene that the scene rules refuse; a knob named like the base run's directory
    for (text, words) in [
        (good.replace("sheet: [deck.thickness_mm=0]", "sheet: [deck.thickness_mm=-1]"), "deck.thickness_mm = -1"),
        (good.replace("  deck_profile:", "  reference:"), "`reference` names the base scene's directory"),
    ] {
        std::fs::write(&file, text).unwrap();
        let out =
            screenflow(&["ladder", file.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap(), "--quiet"]);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(stderr(&out).contains(words), "{}", stderr(&out));
        assert!(!dir.join("out").exists(), "nothing ran");
    }
}

/// A run the ladder's pipeline finds no steady window in is still a whole run: its row says
/// why (`no_result`), and a level that gives the window analyses that same run (nothing is
/// simulated for it) with the numbers of its own summary.
#[test]
fn a_level_with_its_own_window_analyses_a_run_without_one() {
    let work = scratch("ladder-no-window-file");
    let text = format!(
        "description: the smoke scene for 1 s, too short for the warm-up detector\n\
         scene: {repo}/scenes/smoke.yaml\n\
         set: [time.duration_s=1.0, fidelity.strip_pitches=3]\n\
         pipeline: {repo}/pipelines/metrics.yaml\n\
         knobs:\n  window:\n    doc: the run's own window (none), and one given\n    reference: detected\n    levels:\n      \
         detected: []\n      given: {{pipeline_set: [window_start_s=0.4, window_end_s=1.0]}}\n",
        repo = repo().display()
    );
    let ladder = work.join("no-window.yaml");
    std::fs::write(&ladder, text).unwrap();
    let out = scratch("ladder-no-window");
    let run = screenflow(&["ladder", ladder.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let rows = duckdb_rows(&out, "SELECT level, status, efficiency FROM 'RUN/report.parquet' ORDER BY level");
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert!(rows[0].starts_with("detected no_result"), "{rows:?}");
    let cause = duckdb_rows(&out, "SELECT cause FROM 'RUN/report.parquet' WHERE level = 'detected'");
    assert!(cause[0].contains("no steady window"), "{cause:?}");
    let given = out.join("knob=window/level=given");
    assert!(!given.join("manifest.json").exists(), "the given window's level ran a simulation of its own");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(given.join("metrics/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steady_window_s"], serde_json::json!([0.4, 1.0]));
    let e = summary["efficiency"].as_f64().expect("an efficiency over the given window");
    let v: Vec<&str> = rows[1].split_whitespace().collect();
    assert_eq!(v[..2], ["given", "complete"], "{rows:?}");
    assert_eq!(v[2].parse::<f64>().unwrap(), e, "the report's efficiency is the level's own");
}
