//! metrics.yaml on a real run: the smoke scene (README's first command), simulated for its 5 s
//! on one thread (about 80 s), then `screenflow pipeline pipelines/metrics.yaml --run`.
//!
//! What is checked against the raw events, not the pipeline's own tables: the window is steady
//! by the documented criteria, the fed and discharged masses per class in the window, and
//! Equation 1 from those masses. Tolerance 1e-9: the same f64 masses summed in another order.

use polars::prelude::*;

use crate::common::{repo, scratch, screenflow, stderr, stdout};
use crate::pipeline::common::*;
use crate::writer::parts;

#[test]
fn metrics_yaml_runs_on_a_smoke_run() {
    let dir = scratch("pipeline-smoke");
    let run = dir.join("run");
    let scene = repo().join("scenes/smoke.yaml");
    let sim = screenflow(&["simulate", scene.to_str().unwrap(), "--out", run.to_str().unwrap(), "--quiet"]);
    assert_eq!(sim.status.code(), Some(0), "{}", stderr(&sim));

    let p = cli(&[metrics_yaml().to_str().unwrap(), "--run", run.to_str().unwrap()]);
    assert_eq!(p.status.code(), Some(0), "{}{}", stdout(&p), stderr(&p));
    let out = run.join("metrics");
    let s = read_json(&out.join("summary.json"));
    for figure in ["partition_curve", "residence_time", "mass_rates"] {
        for ext in ["png", "svg"] {
            assert!(out.join(format!("figures/{figure}.{ext}")).exists(), "{figure}.{ext}");
        }
    }

    // The window: inside the run, at least 3 residence times, every test within its allowance.
    let w = &s["steady_window_s"];
    let (t0, t1) = (w[0].as_f64().unwrap(), w[1].as_f64().unwrap());
    assert!(t0 > 0.0 && t1 == 5.0, "window [{t0}, {t1}]");
    let at = &s["steady_state"]["at_window"];
    let v = |k: &str| at[k].as_f64().unwrap_or_else(|| panic!("at_window.{k}: {}", at[k]));
    assert!(t1 - t0 >= 3.0 * v("mean_residence_s"));
    assert!(v("max_class_imbalance") <= v("max_class_imbalance_allowed"));
    assert!(v("holdup_start_deviation") <= v("holdup_start_deviation_allowed"));
    assert!(v("holdup_drift") <= v("holdup_drift_allowed"));

    // Fed and discharged mass per class in [t0, t1), summed from the event parts.
    let frames: Vec<LazyFrame> = parts(&run.join("events")).iter().map(|p| read_table(p).lazy()).collect();
    let masses = concat(frames, UnionArgs::default())
        .unwrap()
        .filter(col("time_s").gt_eq(lit(t0)).and(col("time_s").lt(lit(t1))))
        .group_by([col("size_class")])
        .agg([
            col("mass_kg").filter(col("event").eq(lit("feed"))).sum().alias("fed"),
            col("mass_kg").filter(col("event").eq(lit("discharge"))).sum().alias("discharged"),
            col("size_mm").first(),
        ])
        .sort(["size_class"], Default::default())
        .collect()
        .unwrap();
    let fates = read_table(&out.join("fates.parquet"));
    assert_eq!(u64_col(&fates, "size_class"), u64_col(&masses, "size_class"));
    for (ours, events) in [("fed_mass_kg", "fed"), ("discharged_mass_kg", "discharged")] {
        for (a, b) in f64_col(&fates, ours).iter().zip(f64_col(&masses, events)) {
            assert_close(a.unwrap(), b.unwrap(), 1e-9, ours);
        }
    }

    // Equation 1 by hand from the events: f, c = mass fractions >= the 10.5 mm apertures.
    let (sizes, fed, dis) = (f64_col(&masses, "size_mm"), f64_col(&masses, "fed"), f64_col(&masses, "discharged"));
    let coarse = |m: &[Option<f64>]| -> f64 {
        let total: f64 = m.iter().map(|x| x.unwrap()).sum();
        sizes.iter().zip(m).filter(|(d, _)| d.unwrap() >= 10.5).map(|(_, x)| x.unwrap()).sum::<f64>() / total
    };
    let (f, c) = (coarse(&fed), coarse(&dis));
    assert_eq!(s["cut_size_mm"], 10.5);
    assert_close(s["efficiency"].as_f64().unwrap(), (c - f) / (c * (1.0 - f)), 1e-9, "Equation 1");
    assert!(s["efficiency_se"].as_f64().unwrap() > 0.0, "a real run has a nonzero standard error");
}
