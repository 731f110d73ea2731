//! The binary: --explain prints the plan without running, exit codes 0 / 1 / 2, messages
//! prefixed with `error:`.

use crate::pipeline::common::*;

fn small_run(name: &str) -> std::path::PathBuf {
    let dir = scratch(name);
    let run = dir.join("run");
    let mut screen = Screen::study_like();
    screen.feed_until_s = 8.0;
    screen.build().write(&run, 1);
    run
}

#[test]
fn explain_prints_the_plan_and_runs_nothing() {
    let run = small_run("cli_explain");
    let pipeline = metrics_yaml();
    let o = cli(&[pipeline.to_str().unwrap(), "--run", run.to_str().unwrap(), "--explain", "--set", "cut_size_mm=9.5"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for want in [
        "steps (in run order)",
        "1. steady_state [steady_state] <- events",
        "2. fates [fates] <- events, steady_state",
        "3. partition [partition] <- fates",
        "cut_size_mm = 9.5 (parameter `cut_size_mm`, set on the command line)",
        "cut_size_mm          float  = 9.5 (--set)",
        "table fates: size_class, size_mm, fed_count, fed_mass_kg",
        "products [sql] <- fates",
        "figures/partition_curve.{png,svg}",
        "summary.json from steady_state=steady_state",
    ] {
        assert!(stdout.contains(want), "the plan lacks `{want}`:\n{stdout}");
    }
    assert!(!run.join("metrics").exists(), "explain writes nothing");
}

#[test]
fn exit_codes_and_messages() {
    let run = small_run("cli_exit");
    let pipeline = metrics_yaml();
    let (p, r) = (pipeline.to_str().unwrap(), run.to_str().unwrap());
    // Success: 0, a one-line report.
    let o = cli(&[p, "--run", r]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("and summary.json to"));
    assert!(run.join("metrics/summary.json").exists(), "default out dir is RUN_DIR/metrics");
    // Bad --set value: 2, naming the parameter and the value.
    let o = cli(&[p, "--run", r, "--set", "batches=ten"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with("error: ") && err.contains("params.batches = ten: --set batches=ten: expected an integer"),
        "{err}"
    );
    // Missing run: 2.
    let o = cli(&[p, "--run", "/no/such/run"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing run"));
    // No steady window (no window of the run lasts 100 residence times): 1.
    let o = cli(&[p, "--run", r, "--set", "min_residence_times=100", "--out", run.join("strict").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("error: step `steady_state` (steady_state): no steady window"));
    assert!(!run.join("strict/summary.json").exists());
    // The schema.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_screenflow")).args(["schema", "pipeline"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("\"title\": \"PipelineSpec\""));
}
