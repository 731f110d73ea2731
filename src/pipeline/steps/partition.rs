//! `partition`: the partition (Tromp) coefficient to oversize per size class,
//! P = oversize mass / (oversize + undersize mass) = discharged / (discharged + passed), over
//! the window of a `fates` step (lost mass belongs to neither product and is left out).
//!
//! A class with neither discharged nor passed mass has no coefficient: null, with the reason.
//! The standard error is from batch means: P per batch, se = sd / sqrt(batches with a value).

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

pub fn run(ctx: &Ctx, fates: &str) -> PolarsResult<StepResult> {
    let fates_step = ctx.owners.get(fates).cloned().unwrap_or_else(|| fates.to_string());
    let batches = ctx
        .table(&format!("{fates}_batches"))?
        .select([col("batch"), col("size_class"), col("size_mm"), coefficient()])
        .sort(["batch", "size_class"], Default::default())
        .collect()?;
    let se = batches.clone().lazy().group_by([col("size_class")]).agg([
        col("partition_oversize").count().cast(DataType::UInt32).alias("batches_used"),
        (col("partition_oversize").std(1) / col("partition_oversize").count().cast(DataType::Float64).sqrt())
            .alias("partition_oversize_se"),
    ]);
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
