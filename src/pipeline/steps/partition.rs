//! `partition`: the partition (Tromp) coefficient to oversize per size class,
//! P = oversize mass / (oversize + undersize mass) = discharged / (discharged + passed), over
//! the window of a `fates` step (lost mass belongs to neither product and is left out).
//!
//! A class with neither discharged nor passed mass has no coefficient: null, with the reason.
//! The standard error is the delete-one-batch jackknife of the ratio of the window's sums,
//! corrected for the class's hold-up on the deck (steps::output_analysis::buffered_jackknife_se):
//! a coarse class has a few particles per batch, and the spread of its per-batch ratios (kept in
//! the batches table) would overstate the error of the window's P.

use polars::prelude::*;
use serde_json::json;

use super::{Ctx, StepResult, finite_or_null};

pub fn schema() -> Schema {
    super::schema_of(&[
        ("size_class", DataType::UInt16),
        ("size_mm", DataType::Float64),
        ("partition_oversize", DataType::Float64),
        ("partition_oversize_se", DataType::Float64),
        ("oversize_mass_kg", DataType::Float64),
        ("undersize_mass_kg", DataType::Float64),
        ("batches_used", DataType::UInt32),
        ("reason", DataType::String),
    ])
}

pub fn batches_schema() -> Schema {
    super::schema_of(&[
        ("batch", DataType::UInt32),
        ("size_class", DataType::UInt16),
        ("size_mm", DataType::Float64),
        ("partition_oversize", DataType::Float64),
    ])
}

fn coefficient() -> Expr {
    let products = col("discharged_mass_kg") + col("passed_mass_kg");
    when(products.clone().gt(lit(0.0)))
        .then(finite_or_null(col("discharged_mass_kg") / products))
        .otherwise(lit(NULL).cast(DataType::Float64))
        .alias("partition_oversize")
}

/// Per class, the hold-up-corrected jackknife standard error of discharged / (discharged +
/// passed) from the batches' masses and hold-up changes (a batch without the class's events counts 0 of each), and
/// the number of batches.
fn jackknife_by_class(batches: &DataFrame) -> PolarsResult<DataFrame> {
    let classes = batches.column("size_class")?.u16()?;
    let discharged = super::f64_values(batches, "discharged_mass_kg")?;
    let passed = super::f64_values(batches, "passed_mass_kg")?;
    let change = super::f64_values(batches, "holdup_change_kg")?;
    let ids = batches.column("batch")?.u32()?;
    let mut by_class: std::collections::BTreeMap<u16, std::collections::BTreeMap<u32, [f64; 3]>> = Default::default();
    let n_batches = ids.iter().flatten().collect::<std::collections::BTreeSet<_>>().len();
    for row in 0..batches.height() {
        let (Some(c), Some(b)) = (classes.get(row), ids.get(row)) else { continue };
        let m = by_class.entry(c).or_default().entry(b).or_default();
        m[0] += discharged[row].unwrap_or(0.0);
        m[1] += passed[row].unwrap_or(0.0);
        m[2] += change[row].unwrap_or(0.0);
    }
    let (mut class, mut se, mut used) = (Vec::new(), Vec::new(), Vec::new());
    for (c, rows) in by_class {
        let mut sums: Vec<[f64; 3]> = rows.into_values().collect();
        sums.resize(n_batches.max(sums.len()), [0.0; 3]);
        class.push(c);
        let coefficient = |s: &[f64; 3]| (s[0] + s[1] > 0.0).then(|| s[0] / (s[0] + s[1]));
        se.push(super::output_analysis::buffered_jackknife_se(&sums, |s| [s[2]], coefficient));
        used.push(sums.len() as u32);
    }
    df!("size_class" => class, "partition_oversize_se" => se, "batches_used" => used)
}

pub fn run(ctx: &Ctx, fates: &str) -> PolarsResult<StepResult> {
    let fates_step = ctx.owners.get(fates).cloned().unwrap_or_else(|| fates.to_string());
    let batches = ctx
        .table(&format!("{fates}_batches"))?
        .select([col("batch"), col("size_class"), col("size_mm"), coefficient()])
        .sort(["batch", "size_class"], Default::default())
        .collect()?;
    let se = jackknife_by_class(&ctx.table(&format!("{fates}_batches"))?.collect()?)?.lazy();
    let table = ctx
        .table(fates)?
        .select([
            col("size_class"),
            col("size_mm"),
            coefficient(),
            col("discharged_mass_kg").alias("oversize_mass_kg"),
            col("passed_mass_kg").alias("undersize_mass_kg"),
        ])
        .left_join(se, col("size_class"), col("size_class"))
        .with_columns([
            finite_or_null(col("partition_oversize_se")).alias("partition_oversize_se"),
            col("batches_used").fill_null(lit(0u32)),
            when(col("partition_oversize").is_null())
                .then(lit("no discharged or passed mass of this class in the window"))
                .otherwise(lit(NULL).cast(DataType::String))
                .alias("reason"),
        ])
        .sort(["size_class"], Default::default())
        .collect()?;
    let mut info = serde_json::Map::new();
    info.insert("fates".into(), json!(fates_step));
    info.insert(
        "definition".into(),
        json!("partition_oversize = discharged mass / (discharged + passed mass), per class, in the window"),
    );
    Ok(StepResult { tables: vec![(String::new(), table), (String::new(), batches)], info, window: None, failure: None })
}
