//! metrics.yaml on the study-like synthetic screen.

use crate::common::*;

#[test]
fn smoke_metrics_on_study_like_screen() {
    let dir = scratch("smoke");
    let run = dir.join("run");
    Screen::study_like().build().write(&run, 3);
    let out = dir.join("metrics");
    let summary = run_pipeline(&metrics_yaml(), &run, &out, &[("holdup_tolerance", "0.01")]).unwrap();
    println!("{}", summary.plan);
    println!("{}", serde_json::to_string_pretty(summary.summary.as_ref().unwrap()).unwrap());
}
