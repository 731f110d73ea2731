//! Walks tests/pipelines/bad/: each file must be refused with the errors its header states.
//!
//! Header lines (comments at the top of each file):
//! - `# expect: TEXT` (one or more): each TEXT must appear in the error message;
//! - `# set: name=value` (optional, repeatable): `--set` overrides to pass;
//! - `# run: standard | missing | no_deck` (default standard): which run directory to plan over;
//! - `# exit: N` (default 2).
//!
//! And tests/pipelines/good/ plus pipelines/*.yaml: each must plan over the standard run.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::pipeline::common::*;

/// A small run with a deck, and one without (each built once for all tests of this module).
fn runs() -> &'static (PathBuf, PathBuf) {
    static RUNS: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    RUNS.get_or_init(|| {
        let dir = scratch("bad_pipelines_runs");
        let mut screen = Screen::study_like();
        screen.feed_until_s = 3.0;
        let standard = dir.join("standard");
        screen.build().write(&standard, 1);
        write_diagnostics(&standard, 3, screen.sizes_mm.len());
        let no_deck = dir.join("no_deck");
        let mut b = screen.build();
        b.aperture_mm = None;
        b.write(&no_deck, 1);
        (standard, no_deck)
    })
}

struct Header {
    expect: Vec<String>,
    set: Vec<(String, String)>,
    run: String,
    exit: i32,
}

fn header(path: &Path) -> Header {
    let text = std::fs::read_to_string(path).unwrap();
    let mut h = Header { expect: Vec::new(), set: Vec::new(), run: "standard".into(), exit: 2 };
    for line in text.lines().take_while(|l| l.starts_with('#')) {
        let line = line.trim_start_matches('#').trim();
        if let Some(e) = line.strip_prefix("expect:") {
            h.expect.push(e.trim().to_string());
        } else if let Some(s) = line.strip_prefix("set:") {
            let (k, v) = s.trim().split_once('=').expect("set: name=value");
            h.set.push((k.to_string(), v.to_string()));
        } else if let Some(r) = line.strip_prefix("run:") {
            h.run = r.trim().to_string();
        } else if let Some(x) = line.strip_prefix("exit:") {
            h.exit = x.trim().parse().unwrap();
        }
    }
    h
}

fn yaml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_bad_pipeline_is_refused_with_the_error_it_states() {
    let (standard, no_deck) = runs();
    let files = yaml_files(&crate_dir().join("tests/pipelines/bad"));
    assert!(files.len() >= 20, "the bad pipelines are there");
    let mut failures = Vec::new();
    for file in &files {
        let h = header(file);
        let name = file.file_name().unwrap().to_string_lossy().to_string();
        if h.expect.is_empty() {
            failures.push(format!("{name}: no `# expect:` line"));
            continue;
        }
        let run = match h.run.as_str() {
            "standard" => standard.clone(),
            "no_deck" => no_deck.clone(),
            "missing" => standard.with_file_name("no-such-run"),
            other => panic!("{name}: unknown run `{other}`"),
        };
        let out = run.join("metrics-bad");
        match screenflow::pipeline::run(file, &run, Some(&out), &h.set, true) {
            Ok(_) => failures.push(format!("{name}: accepted, but expected: {:?}", h.expect)),
            Err(e) => {
                let message = e.to_string();
                if e.exit_code() != h.exit {
                    failures.push(format!("{name}: exit code {} instead of {}: {message}", e.exit_code(), h.exit));
                }
                for want in &h.expect {
                    if !message.contains(want.as_str()) {
                        failures.push(format!("{name}: the error does not contain `{want}`:\n    {message}"));
                    }
                }
                // The error names the pipeline file.
                if !message.contains(&name) {
                    failures.push(format!("{name}: the error does not name the file: {message}"));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad pipelines misbehave:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn every_good_pipeline_plans() {
    let (standard, _) = runs();
    let mut files = yaml_files(&crate_dir().join("tests/pipelines/good"));
    files.extend(yaml_files(&crate_dir().join("pipelines")));
    for file in files {
        let set: &[(String, String)] = &[];
        let summary = screenflow::pipeline::run(&file, standard, None, set, true)
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert!(summary.explained_only && summary.plan.contains("steps (in run order)"));
    }
}

/// The optional diagnostics input reaches SQL, list column and all (0.5 kg in every row).
#[test]
fn diagnostics_are_read_when_the_run_has_them() {
    let (standard, _) = runs();
    let out = scratch("diagnostics_sql");
    let pipeline = crate_dir().join("tests/pipelines/good/diagnostics_sql.yaml");
    let summary = run_pipeline(&pipeline, standard, &out, &[]).unwrap();
    assert!(summary.summary_json.is_none(), "no summary section, no summary.json");
    let mean = read_table(&out.join("mean_holdup.parquet"));
    assert_close(f64_col(&mean, "mean_on_deck_kg")[0].unwrap(), 0.5, 1e-15, "mean hold-up");
    assert_eq!(read_table(&out.join("holdup.parquet")).height(), 3);
}
