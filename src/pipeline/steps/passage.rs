//! `passage`: the cumulative passage of each size class over time, and its first-order rate
//! constant: the batch sieving test (a charge placed on the deck), though any run has one.
//!
//! Screening kinetics of the first order: each particle on the deck passes at a constant rate
//! k, dM_passed/dt = k M_on(t), M_on the class's mass on the deck (fed, not yet passed,
//! discharged or lost). Then M_passed(t) = k E(t) with E(t) = ∫0^t M_on dτ, the exposure (mass
//! times time on the deck). The estimate is the maximum-likelihood one of a constant hazard with
//! discharge and the end of the run as censoring: k = M_passed(T) / E(T), T the run's end,
//! with standard error k / sqrt(n), n the particles of the class that passed (Poisson). Without
//! discharge (a closed sieve) this is the classic M_passed = M0 (1 - exp(-k t)). The curve
//! table carries the fit's prediction k E(t) beside the measured passage, so the figure shows
//! where the first order holds (a deep bed passes its fines more slowly at first: crowding).
//!
//! Tables: `<name>`, one row per class and time t_j = j bin_s up to T (the last is T):
//! cumulative passed mass and fraction of the class's fed mass, the first-order prediction, the
//! mass on the deck; `<name>_rates`, one row per class: masses, exposure, k and its se.
//! Events at exactly t_j count as before t_j.

use polars::prelude::*;
use serde_json::json;

use super::{Ctx, StepResult, is_event};

pub fn schema() -> Schema {
    super::schema_of(&[
        ("size_class", DataType::UInt16),
        ("size_mm", DataType::Float64),
        ("time_s", DataType::Float64),
        ("passed_mass_kg", DataType::Float64),
        ("passed_fraction", DataType::Float64),
        ("first_order_fraction", DataType::Float64),
        ("on_deck_mass_kg", DataType::Float64),
    ])
}

pub fn rates_schema() -> Schema {
    super::schema_of(&[
        ("size_class", DataType::UInt16),
        ("size_mm", DataType::Float64),
        ("fed_mass_kg", DataType::Float64),
        ("passed_count", DataType::UInt64),
        ("passed_mass_kg", DataType::Float64),
        ("discharged_mass_kg", DataType::Float64),
        ("exposure_kg_s", DataType::Float64),
        ("rate_constant_1_s", DataType::Float64),
        ("rate_constant_1_s_se", DataType::Float64),
    ])
}

/// Per class and bin: the sums the cumulative quantities are made of.
#[derive(Debug, Clone, Copy, Default)]
struct BinSums {
    fed_m: f64,
    /// sum of m t over the feed events
    fed_mt: f64,
    exit_m: f64,
    exit_mt: f64,
    passed_m: f64,
    passed_n: u64,
    discharged_m: f64,
}

pub fn run(ctx: &Ctx, events: &str, bin_s: f64) -> PolarsResult<StepResult> {
    let ev = ctx.events(events)?;
    let end_s = match ctx.run.simulated_time_s {
        Some(t) => t,
        None => {
            let last = ev.clone().select([col("time_s").max()]).collect()?;
            super::f64_at(&last, "time_s", 0)?.unwrap_or(0.0)
        }
    };
    let bins = ((end_s / bin_s).ceil() as usize).max(1);
    let exits = is_event("pass").or(is_event("discharge")).or(is_event("lost"));
    let m = || col("mass_kg");
    let mt = || col("mass_kg") * col("time_s");
    // bin j holds the events in (t_{j-1}, t_j]; j = 0 the events at t = 0 (a charge)
    let bin = (col("time_s") / lit(bin_s)).ceil().clip(lit(0.0), lit(bins as f64)).cast(DataType::UInt32).alias("bin");
    let sums = ev
        .filter(is_event("feed").or(exits.clone()))
        .with_column(bin)
        .group_by([col("size_class"), col("bin")])
        .agg([
            m().filter(is_event("feed")).sum().alias("fed_m"),
            mt().filter(is_event("feed")).sum().alias("fed_mt"),
            m().filter(exits.clone()).sum().alias("exit_m"),
            mt().filter(exits).sum().alias("exit_mt"),
            m().filter(is_event("pass")).sum().alias("passed_m"),
            is_event("pass").cast(DataType::UInt64).sum().alias("passed_n"),
            m().filter(is_event("discharge")).sum().alias("discharged_m"),
        ])
        .collect()?;
    let classes = ctx.class_sizes()?;
    let mut table: Vec<Vec<BinSums>> = vec![vec![BinSums::default(); bins + 1]; classes.len()];
    let class_ids: Vec<Option<u16>> = sums.column("size_class")?.u16()?.iter().collect();
    let bin_ids: Vec<Option<u32>> = sums.column("bin")?.u32()?.iter().collect();
    let col_f64 = |name: &str| super::f64_values(&sums, name);
    let (fed_m, fed_mt, exit_m, exit_mt, passed_m, discharged_m) = (
        col_f64("fed_m")?,
        col_f64("fed_mt")?,
        col_f64("exit_m")?,
        col_f64("exit_mt")?,
        col_f64("passed_m")?,
        col_f64("discharged_m")?,
    );
    let passed_n: Vec<Option<u64>> = sums.column("passed_n")?.u64()?.iter().collect();
    for i in 0..sums.height() {
        let (Some(c), Some(b)) = (class_ids[i], bin_ids[i]) else { continue };
        let Some(k) = classes.iter().position(|(id, _)| *id == c) else { continue };
        table[k][b as usize] = BinSums {
            fed_m: fed_m[i].unwrap_or(0.0),
            fed_mt: fed_mt[i].unwrap_or(0.0),
            exit_m: exit_m[i].unwrap_or(0.0),
            exit_mt: exit_mt[i].unwrap_or(0.0),
            passed_m: passed_m[i].unwrap_or(0.0),
            passed_n: passed_n[i].unwrap_or(0),
            discharged_m: discharged_m[i].unwrap_or(0.0),
        };
    }

    let mut curve: [Vec<f64>; 5] = Default::default();
    let (mut curve_class, mut curve_size) = (Vec::new(), Vec::new());
    let mut rates: Vec<(u16, f64, [f64; 5], u64)> = Vec::new();
    for (k, (class, size_mm)) in classes.iter().enumerate() {
        let passed_n: u64 = table[k].iter().map(|b| b.passed_n).sum();
        let discharged_m: f64 = table[k].iter().map(|b| b.discharged_m).sum();
        // cumulative sums up to t: fed and exited mass, and their m t; E(t) = sum over the
        // particles of m (min(exit, t) - feed) = t (fed - exited) - (fed m t - exited m t)
        let mut acc = BinSums::default();
        let exposure_at = |acc: &BinSums, t: f64| t * (acc.fed_m - acc.exit_m) - (acc.fed_mt - acc.exit_mt);
        let mut points = Vec::with_capacity(bins);
        for (j, b) in table[k].iter().enumerate() {
            acc.fed_m += b.fed_m;
            acc.fed_mt += b.fed_mt;
            acc.exit_m += b.exit_m;
            acc.exit_mt += b.exit_mt;
            acc.passed_m += b.passed_m;
            if j > 0 {
                let t = (j as f64 * bin_s).min(end_s);
                // what is left of sums that cancel is rounding: none left
                let on_deck = acc.fed_m - acc.exit_m;
                let on_deck = if on_deck.abs() <= 1e-12 * acc.fed_m { 0.0 } else { on_deck };
                points.push((t, acc.passed_m, exposure_at(&acc, t), on_deck));
            }
        }
        let (fed_m, passed_m) = (acc.fed_m, acc.passed_m);
        let exposure = exposure_at(&acc, end_s);
        let rate = if exposure > 0.0 { passed_m / exposure } else { f64::NAN };
        rates.push((*class, *size_mm, [fed_m, passed_m, discharged_m, exposure, rate], passed_n));
        for (t, passed, e, on_deck) in points {
            curve_class.push(*class);
            curve_size.push(*size_mm);
            let fraction = |x: f64| if fed_m > 0.0 { x / fed_m } else { f64::NAN };
            for (c, v) in curve.iter_mut().zip([t, passed, fraction(passed), fraction(rate * e), on_deck]) {
                c.push(v);
            }
        }
    }
    let nullable = |v: &[f64]| -> Vec<Option<f64>> { v.iter().map(|x| Some(*x).filter(|x| x.is_finite())).collect() };
    let [t, passed, fraction, fit, on_deck] = curve;
    let curve_df = df!(
        "size_class" => curve_class,
        "size_mm" => curve_size,
        "time_s" => t,
        "passed_mass_kg" => passed,
        "passed_fraction" => nullable(&fraction),
        "first_order_fraction" => nullable(&fit),
        "on_deck_mass_kg" => on_deck,
    )?;
    let rate_values: Vec<f64> = rates.iter().map(|r| r.2[4]).collect();
    let rate_se: Vec<f64> =
        rates.iter().map(|r| if r.3 > 0 { r.2[4] / (r.3 as f64).sqrt() } else { f64::NAN }).collect();
    let rates_df = df!(
        "size_class" => rates.iter().map(|r| r.0).collect::<Vec<_>>(),
        "size_mm" => rates.iter().map(|r| r.1).collect::<Vec<_>>(),
        "fed_mass_kg" => rates.iter().map(|r| r.2[0]).collect::<Vec<_>>(),
        "passed_count" => rates.iter().map(|r| r.3).collect::<Vec<_>>(),
        "passed_mass_kg" => rates.iter().map(|r| r.2[1]).collect::<Vec<_>>(),
        "discharged_mass_kg" => rates.iter().map(|r| r.2[2]).collect::<Vec<_>>(),
        "exposure_kg_s" => rates.iter().map(|r| r.2[3]).collect::<Vec<_>>(),
        "rate_constant_1_s" => nullable(&rate_values),
        "rate_constant_1_s_se" => nullable(&rate_se),
    )?;
    let mut info = serde_json::Map::new();
    info.insert("bin_s".into(), json!(bin_s));
    info.insert("end_s".into(), json!(end_s));
    info.insert(
        "definition".into(),
        json!(
            "first order: dM_passed/dt = k M_on; k = passed mass / exposure (the integral of the mass on the deck over time, to the run's end), se = k / sqrt(passed count)"
        ),
    );
    Ok(StepResult {
        tables: vec![("passage".into(), curve_df), ("passage_rates".into(), rates_df)],
        info,
        window: None,
        failure: None,
    })
}
