//! `fates`: per size class, the count and mass fed, passed, discharged and lost in a window.
//!
//! Contract: a particle counts as fed when its `feed` event lies in the window, and as passed,
//! discharged or lost when that terminal event lies in the window; at steady state the two
//! agree. Windows are half-open, [start, end). Every class of the scene has a row, with zeros
//! when nothing of it moved in the window. The `<name>_batches` table splits the same counts
//! over the window's equal batches (by the time of each event), for the error bars.

use polars::prelude::*;
use serde_json::json;

use super::{Ctx, StepResult, Window, is_event, mass_where};

const KINDS: [(&str, &str); 4] = [("feed", "fed"), ("pass", "passed"), ("discharge", "discharged"), ("lost", "lost")];

pub fn schema(batches: bool) -> Schema {
    let mut fields: Vec<(&str, DataType)> = Vec::new();
    if batches {
        fields.extend([
            ("batch", DataType::UInt32),
            ("batch_start_s", DataType::Float64),
            ("batch_end_s", DataType::Float64),
        ]);
    }
    fields.extend([
        ("size_class", DataType::UInt16),
        ("size_mm", DataType::Float64),
        ("fed_count", DataType::UInt64),
        ("fed_mass_kg", DataType::Float64),
        ("passed_count", DataType::UInt64),
        ("passed_mass_kg", DataType::Float64),
        ("discharged_count", DataType::UInt64),
        ("discharged_mass_kg", DataType::Float64),
        ("lost_count", DataType::UInt64),
        ("lost_mass_kg", DataType::Float64),
        ("holdup_change_kg", DataType::Float64),
    ]);
    if !batches {
        fields.extend([("window_start_s", DataType::Float64), ("window_end_s", DataType::Float64)]);
    }
    super::schema_of(&fields)
}

/// Over [`window_sums`]' rows.
fn aggregations() -> Vec<Expr> {
    KINDS
        .iter()
        .flat_map(|(event, word)| {
            [
                col("count").filter(is_event(event)).sum().cast(DataType::UInt64).alias(format!("{word}_count")),
                mass_where(is_event(event)).alias(format!("{word}_mass_kg")),
            ]
        })
        .collect()
}

fn zeros_and_change(lf: LazyFrame) -> LazyFrame {
    let fills: Vec<Expr> = KINDS
        .iter()
        .flat_map(|(_, w)| {
            [col(format!("{w}_count")).fill_null(lit(0u64)), col(format!("{w}_mass_kg")).fill_null(lit(0.0))]
        })
        .collect();
    lf.with_columns(fills).with_column(
        (col("fed_mass_kg") - col("passed_mass_kg") - col("discharged_mass_kg") - col("lost_mass_kg"))
            .alias("holdup_change_kg"),
    )
}

/// The window's events, with their batch.
pub fn window_events(ctx: &Ctx, events: &str, w: &Window) -> PolarsResult<LazyFrame> {
    Ok(ctx.events(events)?.filter(w.contains()).with_column(w.batch()))
}

/// The window's events summed per batch, size class, size and kind: `count` and `mass_kg` (a
/// few hundred rows however long the run). The fates and Equation 1 are sums over these, which
/// is one pass over the events instead of one per sum; the masses are summed in another order
/// than event by event, which moves their last digits.
pub fn window_sums(ctx: &Ctx, events: &str, w: &Window) -> PolarsResult<LazyFrame> {
    let bounds = [w.start_s.to_bits(), w.end_s.to_bits()];
    let cached = ctx
        .window_sums
        .borrow()
        .iter()
        .find(|c| c.events == events && c.bounds == bounds && c.batches == w.batches)
        .map(|c| c.sums.clone());
    let df = match cached {
        Some(df) => df,
        None => {
            let df = window_events(ctx, events, w)?
                .group_by([col("batch"), col("size_class"), col("size_mm"), col("event")])
                .agg([len().cast(DataType::UInt64).alias("count"), col("mass_kg").sum()])
                // in a fixed order, so that the sums over these rows are the same every time
                .sort(["batch", "size_class", "size_mm", "event"], Default::default())
                .collect()?;
            let entry = super::WindowSums { events: events.to_string(), bounds, batches: w.batches, sums: df.clone() };
            ctx.window_sums.borrow_mut().push(entry);
            df
        }
    };
    Ok(df.lazy())
}

pub fn run(ctx: &Ctx, events: &str, w: Window) -> PolarsResult<StepResult> {
    let ev = window_sums(ctx, events, &w)?;
    let per_class = ev.clone().group_by([col("size_class")]).agg(aggregations());
    let table = zeros_and_change(ctx.classes.clone().lazy().left_join(per_class, col("size_class"), col("size_class")))
        .with_columns([lit(w.start_s).alias("window_start_s"), lit(w.end_s).alias("window_end_s")])
        .sort(["size_class"], Default::default())
        .collect()?;
    let per_batch = ev.group_by([col("batch"), col("size_class")]).agg(aggregations());
    let batches = zeros_and_change(super::batch_class_frame(&w, &ctx.classes)?.lazy().join(
        per_batch,
        [col("batch"), col("size_class")],
        [col("batch"), col("size_class")],
        JoinArgs::new(JoinType::Left),
    ))
    .sort(["batch", "size_class"], Default::default())
    .collect()?;
    let mut info = serde_json::Map::new();
    info.insert("window_s".into(), json!([w.start_s, w.end_s]));
    info.insert("batches".into(), json!(w.batches));
    info.insert(
        "rule".into(),
        json!("fed: feed event in [start, end); passed/discharged/lost: that terminal event in [start, end)"),
    );
    Ok(StepResult {
        tables: vec![(String::new(), table), (String::new(), batches)],
        info,
        window: Some(w),
        failure: None,
    })
}
