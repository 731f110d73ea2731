//! `efficiency`: Equation 1 and the undersize recovery, from the events in a window.
//!
//! Contract wording (which wins over validation.md 5.1, where the letters are swapped):
//! E = (c - f) / (c (1 - f)), with f the mass fraction coarser than the cut in the feed and c
//! the mass fraction coarser than the cut in the oversize (discharged) stream. "Coarser than
//! the cut" means `size_mm >= cut_size_mm` (a particle as large as the aperture cannot pass a
//! square opening); the comparison allows a relative 1e-9 for sizes converted from metres.
//!
//! The undersize recovery is counted directly: R_u = mass passed finer than the cut / mass fed
//! finer than the cut. When no oversize passes and the window balances, E = R_u exactly
//! (validation.md 5.1); `difference` = E - R_u measures misplaced oversize in the undersize.
//!
//! Error bars: the same quantities per batch of the window, se = sd / sqrt(batches) for the
//! ratios, and sqrt(batches) * sd for the undersize mass (a sum over the batches).

use polars::prelude::*;
use serde_json::json;

use super::{Ctx, StepResult, Window, batch_se, batch_sum_se, f64_at, f64_values, is_event, mass_where};

/// Relative slack of the size comparison.
pub const SIZE_EPS: f64 = 1e-9;

pub fn schema() -> Schema {
    super::schema_of(&[
        ("cut_size_mm", DataType::Float64),
        ("cut_size_source", DataType::String),
        ("window_start_s", DataType::Float64),
        ("window_end_s", DataType::Float64),
        ("feed_coarse_fraction", DataType::Float64),
        ("feed_coarse_fraction_se", DataType::Float64),
        ("oversize_coarse_fraction", DataType::Float64),
        ("oversize_coarse_fraction_se", DataType::Float64),
        ("efficiency", DataType::Float64),
        ("efficiency_se", DataType::Float64),
        ("undersize_recovery", DataType::Float64),
        ("undersize_recovery_se", DataType::Float64),
        ("difference", DataType::Float64),
        ("difference_se", DataType::Float64),
        ("undersize_mass_kg", DataType::Float64),
        ("undersize_mass_kg_se", DataType::Float64),
        ("undersize_coarse_mass_kg", DataType::Float64),
        ("oversize_mass_kg", DataType::Float64),
        ("fed_mass_kg", DataType::Float64),
        ("fed_fine_mass_kg", DataType::Float64),
        ("passed_fine_mass_kg", DataType::Float64),
        ("batches_used", DataType::UInt32),
        ("reason", DataType::String),
    ])
}

pub fn batches_schema() -> Schema {
    super::schema_of(&[
        ("batch", DataType::UInt32),
        ("batch_start_s", DataType::Float64),
        ("batch_end_s", DataType::Float64),
        ("feed_coarse_fraction", DataType::Float64),
        ("oversize_coarse_fraction", DataType::Float64),
        ("efficiency", DataType::Float64),
        ("undersize_recovery", DataType::Float64),
        ("undersize_mass_kg", DataType::Float64),
    ])
}

fn aggregations(cut_size_mm: f64) -> Vec<Expr> {
    let coarse = col("size_mm").gt_eq(lit(cut_size_mm * (1.0 - SIZE_EPS)));
    vec![
        mass_where(is_event("feed")).alias("fed_mass_kg"),
        mass_where(is_event("feed").and(coarse.clone())).alias("fed_coarse_mass_kg"),
        mass_where(is_event("feed").and(coarse.clone().not())).alias("fed_fine_mass_kg"),
        mass_where(is_event("discharge")).alias("oversize_mass_kg"),
        mass_where(is_event("discharge").and(coarse.clone())).alias("oversize_coarse_mass_kg"),
        mass_where(is_event("pass")).alias("undersize_mass_kg"),
        mass_where(is_event("pass").and(coarse.clone().not())).alias("passed_fine_mass_kg"),
        mass_where(is_event("pass").and(coarse)).alias("undersize_coarse_mass_kg"),
    ]
}

/// f, c, E and R_u from the summed masses (non-finite values become NaN, then null).
fn ratios() -> Vec<Expr> {
    let f = col("fed_coarse_mass_kg") / col("fed_mass_kg");
    let c = col("oversize_coarse_mass_kg") / col("oversize_mass_kg");
    vec![
        f.clone().alias("feed_coarse_fraction"),
        c.clone().alias("oversize_coarse_fraction"),
        ((c.clone() - f.clone()) / (c * (lit(1.0) - f))).alias("efficiency"),
        (col("passed_fine_mass_kg") / col("fed_fine_mass_kg")).alias("undersize_recovery"),
    ]
}

pub fn run(ctx: &Ctx, events: &str, w: Window, cut_size_mm: f64, cut_source: &str) -> PolarsResult<StepResult> {
    let ev = super::fates::window_events(ctx, events, &w)?;
    let total = ev.clone().select(aggregations(cut_size_mm)).with_columns(ratios()).collect()?;
    let per_batch = ev.group_by([col("batch")]).agg(aggregations(cut_size_mm)).with_columns(ratios());
    let batches = w
        .batch_frame()?
        .lazy()
        .left_join(per_batch, col("batch"), col("batch"))
        .with_column(col("undersize_mass_kg").fill_null(lit(0.0)))
        .sort(["batch"], Default::default())
        .collect()?;

    let value = |name: &str| f64_at(&total, name, 0);
    let e = value("efficiency")?;
    let r = value("undersize_recovery")?;
    let e_b = f64_values(&batches, "efficiency")?;
    let r_b = f64_values(&batches, "undersize_recovery")?;
    let both: Vec<(f64, f64)> = e_b.iter().zip(&r_b).filter_map(|(a, b)| Some(((*a)?, (*b)?))).collect();
    let es: Vec<f64> = both.iter().map(|p| p.0).collect();
    let rs: Vec<f64> = both.iter().map(|p| p.1).collect();
    let ds: Vec<f64> = both.iter().map(|p| p.0 - p.1).collect();
    let finite =
        |name: &str| -> PolarsResult<Vec<f64>> { Ok(f64_values(&batches, name)?.into_iter().flatten().collect()) };
    let f_se = batch_se(&finite("feed_coarse_fraction")?);
    let c_se = batch_se(&finite("oversize_coarse_fraction")?);
    let under_b: Vec<f64> = f64_values(&batches, "undersize_mass_kg")?.into_iter().map(|v| v.unwrap_or(0.0)).collect();
    let under_se = batch_sum_se(&under_b);

    let reason = match (e, r) {
        (Some(_), Some(_)) => None,
        _ => {
            let mut why = Vec::new();
            if value("fed_mass_kg")?.unwrap_or(0.0) <= 0.0 {
                why.push("no mass fed in the window".to_string());
            }
            if e.is_none() {
                why.push(format!(
                    "Equation 1 is undefined (f = {}, c = {}: it needs c > 0 and f < 1)",
                    show(value("feed_coarse_fraction")?),
                    show(value("oversize_coarse_fraction")?)
                ));
            }
            if r.is_none() {
                why.push(format!("no mass finer than the cut ({cut_size_mm} mm) fed in the window"));
            }
            Some(why.join("; "))
        }
    };
    let table = df!(
        "cut_size_mm" => [cut_size_mm],
        "cut_size_source" => [cut_source],
        "window_start_s" => [w.start_s],
        "window_end_s" => [w.end_s],
        "feed_coarse_fraction" => [value("feed_coarse_fraction")?],
        "feed_coarse_fraction_se" => [value("feed_coarse_fraction")?.and(f_se)],
        "oversize_coarse_fraction" => [value("oversize_coarse_fraction")?],
        "oversize_coarse_fraction_se" => [value("oversize_coarse_fraction")?.and(c_se)],
        "efficiency" => [e],
        "efficiency_se" => [e.and(batch_se(&es))],
        "undersize_recovery" => [r],
        "undersize_recovery_se" => [r.and(batch_se(&rs))],
        "difference" => [e.zip(r).map(|(a, b)| a - b)],
        "difference_se" => [e.and(r).and(batch_se(&ds))],
        "undersize_mass_kg" => [value("undersize_mass_kg")?.unwrap_or(0.0)],
        "undersize_mass_kg_se" => [under_se],
        "undersize_coarse_mass_kg" => [value("undersize_coarse_mass_kg")?.unwrap_or(0.0)],
        "oversize_mass_kg" => [value("oversize_mass_kg")?.unwrap_or(0.0)],
        "fed_mass_kg" => [value("fed_mass_kg")?.unwrap_or(0.0)],
        "fed_fine_mass_kg" => [value("fed_fine_mass_kg")?.unwrap_or(0.0)],
        "passed_fine_mass_kg" => [value("passed_fine_mass_kg")?.unwrap_or(0.0)],
        "batches_used" => [both.len() as u32],
        "reason" => [reason.clone()],
    )?;
    let batches = batches
        .lazy()
        .select([
            col("batch"),
            col("batch_start_s"),
            col("batch_end_s"),
            super::finite_or_null(col("feed_coarse_fraction")).alias("feed_coarse_fraction"),
            super::finite_or_null(col("oversize_coarse_fraction")).alias("oversize_coarse_fraction"),
            super::finite_or_null(col("efficiency")).alias("efficiency"),
            super::finite_or_null(col("undersize_recovery")).alias("undersize_recovery"),
            col("undersize_mass_kg"),
        ])
        .collect()?;
    let mut info = serde_json::Map::new();
    info.insert("equation".into(), json!("E = (c - f) / (c (1 - f)); f, c = mass fractions with size_mm >= cut_size_mm in the feed and in the oversize"));
    info.insert("undersize_recovery".into(), json!("passed mass with size_mm < cut / fed mass with size_mm < cut"));
    info.insert("cut_size_mm".into(), json!(cut_size_mm));
    info.insert("cut_size_source".into(), json!(cut_source));
    info.insert("reason".into(), json!(reason));
    Ok(StepResult {
        tables: vec![(String::new(), table), (String::new(), batches)],
        info,
        window: Some(w),
        failure: None,
    })
}

fn show(v: Option<f64>) -> String {
    v.map_or("undefined".to_string(), |x| format!("{x:.4}"))
}
