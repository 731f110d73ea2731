//! Error bars against replicates: six runs of the smoke scene that differ only in their seed
//! (the feeder's positions; its schedule is exact in mass), each analysed by metrics.yaml with
//! its own detected window and batch count. The standard error each run reports for E, the
//! undersize recovery and d50, averaged over the six, must be within a factor 1.5 of the spread
//! of the six values (the bar; six replicates know a spread to about +- 30 %, so a
//! correct error bar lands in [0.7, 1.3] most of the time). Measured 2026-12-17: 1.24, 1.33
//! and 1.10; the bare jackknife with the old window gave 2.3, 3.2 and 1.0 (docs/pipelines.md).
//! Six 5 s runs on one thread each: about 8 minutes of one core.

use crate::common::{repo, scratch, screenflow, stderr, stdout};
use crate::pipeline::common::*;

#[test]
fn error_bars_match_the_spread_of_six_replicates() {
    let dir = scratch("pipeline-replicates");
    let scene = repo().join("scenes/smoke.yaml");
    let metrics = ["efficiency", "undersize_recovery", "d50_mm"];
    let mut values = vec![Vec::new(); metrics.len()];
    let mut errors = vec![Vec::new(); metrics.len()];
    for seed in 1..=6 {
        let run = dir.join(format!("seed={seed}"));
        let set = format!("seed={seed}");
        let sim = screenflow(&[
            "simulate",
            scene.to_str().unwrap(),
            "--set",
            &set,
            "--out",
            run.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(sim.status.code(), Some(0), "seed {seed}: {}", stderr(&sim));
        let p = cli(&[metrics_yaml().to_str().unwrap(), "--run", run.to_str().unwrap()]);
        assert_eq!(p.status.code(), Some(0), "seed {seed}: {}{}", stdout(&p), stderr(&p));
        let s = read_json(&run.join("metrics/summary.json"));
        for (k, m) in metrics.iter().enumerate() {
            values[k].push(s[*m].as_f64().unwrap_or_else(|| panic!("seed {seed}: {m} = {}", s[*m])));
            errors[k].push(s[format!("{m}_se")].as_f64().unwrap_or_else(|| panic!("seed {seed}: {m}_se")));
        }
    }
    for (k, m) in metrics.iter().enumerate() {
        let n = values[k].len() as f64;
        let mean = values[k].iter().sum::<f64>() / n;
        let spread = (values[k].iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let se = errors[k].iter().sum::<f64>() / n;
        let ratio = se / spread;
        eprintln!("{m}: values {:?}, mean se {se}, spread {spread}, ratio {ratio}", values[k]);
        assert!((1.0 / 1.5..=1.5).contains(&ratio), "{m}: mean se {se} over the replicate spread {spread} = {ratio}");
    }
}
