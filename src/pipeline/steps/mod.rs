//! The built-in step kinds, one file each, and what they share: the window, its batches, the
//! tables a step makes and their schemas.
//!
//! Every pass over the events is a polars lazy query. Rust loops only over aggregates: time
//! bins, size classes and batches (tens to thousands of rows), never over events.

pub mod cut_points;
pub mod efficiency;
pub mod fates;
pub mod output_analysis;
pub mod partition;
pub mod passage;
pub mod residence_time;
pub mod sql;
pub mod steady_state;

use std::collections::HashMap;

use polars::prelude::*;
use serde_json::{Map, Value};

use super::inputs::RunInfo;
use super::ir::{Kind, WindowRef};

/// A time window [start, end) split into equal batches for the error bars.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    pub start_s: f64,
    pub end_s: f64,
    pub batches: u32,
}

impl Window {
    pub fn length_s(&self) -> f64 {
        self.end_s - self.start_s
    }

    /// Rows whose `time_s` lies in [start, end).
    pub fn contains(&self) -> Expr {
        col("time_s").gt_eq(lit(self.start_s)).and(col("time_s").lt(lit(self.end_s)))
    }

    /// Batch index 0..batches of `time_s` (equal batches of the window), as u32.
    pub fn batch(&self) -> Expr {
        let b = f64::from(self.batches);
        let raw = ((col("time_s") - lit(self.start_s)) / lit(self.length_s()) * lit(b)).floor();
        when(raw.clone().gt_eq(lit(b - 1.0))).then(lit(b - 1.0)).otherwise(raw).cast(DataType::UInt32).alias("batch")
    }

    pub fn batch_start_s(&self, b: u32) -> f64 {
        self.start_s + self.length_s() * f64::from(b) / f64::from(self.batches)
    }

    /// One row per batch: batch, batch_start_s, batch_end_s.
    pub fn batch_frame(&self) -> PolarsResult<DataFrame> {
        let ids: Vec<u32> = (0..self.batches).collect();
        let starts: Vec<f64> = ids.iter().map(|&b| self.batch_start_s(b)).collect();
        let ends: Vec<f64> =
            ids.iter().map(|&b| if b + 1 == self.batches { self.end_s } else { self.batch_start_s(b + 1) }).collect();
        df!("batch" => ids, "batch_start_s" => starts, "batch_end_s" => ends)
    }
}

/// What a step hands on: its tables (its own name first), facts for summary.json, the window
/// it found (steady_state), and a failure that stops the pipeline after its tables are written.
#[derive(Debug, Clone, Default)]
pub struct StepResult {
    pub tables: Vec<(String, DataFrame)>,
    pub info: Map<String, Value>,
    pub window: Option<Window>,
    pub failure: Option<String>,
}

impl StepResult {
    pub fn table(&self, name: &str) -> Option<&DataFrame> {
        self.tables.iter().find(|(n, _)| n == name).map(|(_, df)| df)
    }
}

/// What the steps read: the run, its size classes, and the results of earlier steps.
pub struct Ctx<'a> {
    pub run: &'a RunInfo,
    /// size_class (u16), size_mm (f64): every class of the scene, in index order.
    pub classes: DataFrame,
    pub results: HashMap<String, StepResult>,
    /// Which step made each table.
    pub owners: HashMap<String, String>,
    /// The events input's columns that the steps use ([`Ctx::events`]), read at the first use:
    /// every step reads this frame instead of the files again, and `event` stays as stored (a
    /// dictionary: Categorical), compared with the kinds' names without making a string per row
    /// (decoding the parts and the `event` strings were most of a pipeline's time on a large run).
    pub events_frame: std::cell::OnceCell<DataFrame>,
    /// [`fates::window_sums`] of each (events table, window) asked for: the fates and
    /// Equation 1 of one window sum the same few hundred rows.
    pub window_sums: std::cell::RefCell<Vec<WindowSums>>,
}

/// The [`fates::window_sums`] of one events table over one window (its bounds' bits).
pub struct WindowSums {
    pub events: String,
    pub bounds: [u64; 2],
    pub batches: u32,
    pub sums: DataFrame,
}

impl Ctx<'_> {
    /// A table by name: an input (scanned lazily) or an earlier step's table.
    pub fn table(&self, name: &str) -> PolarsResult<LazyFrame> {
        match name {
            "events" => self.run.events.scan(),
            "states" => {
                self.run.states.as_ref().ok_or_else(|| polars_err!(ComputeError: "the run has no states table"))?.scan()
            }
            "diagnostics" => self
                .run
                .diagnostics
                .as_ref()
                .ok_or_else(|| polars_err!(ComputeError: "the run has no diagnostics table"))?
                .scan(),
            other => {
                let owner = self.owners.get(other).ok_or_else(|| polars_err!(ComputeError: "no table `{other}`"))?;
                let df = self.results[owner].table(other).expect("an owner has its table");
                Ok(df.clone().lazy())
            }
        }
    }

    /// The events columns the steps use, from the events input or an events-like table.
    /// `event` is a String or a Categorical column: compare it with [`is_event`] only.
    pub fn events(&self, name: &str) -> PolarsResult<LazyFrame> {
        let select = |lf: LazyFrame, event: Expr| {
            lf.select([
                col("time_s").cast(DataType::Float64),
                event,
                col("particle_id"),
                col("size_class").cast(DataType::UInt16),
                col("size_mm").cast(DataType::Float64),
                col("mass_kg").cast(DataType::Float64),
            ])
        };
        if name != "events" {
            return Ok(select(self.table(name)?, col("event").cast(DataType::String)));
        }
        let df = match self.events_frame.get() {
            Some(df) => df,
            None => {
                let df = select(self.run.events.scan_stored()?, col("event")).collect()?;
                self.events_frame.get_or_init(|| df)
            }
        };
        Ok(df.clone().lazy())
    }

    pub fn window(&self, w: &WindowRef) -> PolarsResult<Window> {
        match w {
            WindowRef::Fixed { start_s, end_s, batches } => {
                Ok(Window { start_s: *start_s, end_s: *end_s, batches: *batches })
            }
            WindowRef::Steady(step) => self
                .results
                .get(step)
                .and_then(|r| r.window)
                .ok_or_else(|| polars_err!(ComputeError: "step `{step}` found no steady window")),
        }
    }

    pub fn result(&self, step: &str) -> &StepResult {
        &self.results[step]
    }

    /// size_mm of each class index, for the Rust side of the small computations.
    pub fn class_sizes(&self) -> PolarsResult<Vec<(u16, f64)>> {
        let ids = self.classes.column("size_class")?.u16()?.clone();
        let sizes = self.classes.column("size_mm")?.f64()?.clone();
        Ok(ids.iter().zip(sizes.iter()).filter_map(|(i, s)| Some((i?, s?))).collect())
    }
}

pub fn is_event(kind: &str) -> Expr {
    col("event").eq(lit(kind))
}

/// The kinds of events the balances count: fed, then the three ways out.
pub const BALANCE_KINDS: [&str; 4] = ["feed", "pass", "discharge", "lost"];

/// Each row's event as its index in [`BALANCE_KINDS`] (4 for any other event): a small integer
/// to pack into a group-by key.
pub fn balance_kind_index() -> Expr {
    let k = BALANCE_KINDS;
    when(is_event(k[0]))
        .then(lit(0u64))
        .when(is_event(k[1]))
        .then(lit(1u64))
        .when(is_event(k[2]))
        .then(lit(2u64))
        .when(is_event(k[3]))
        .then(lit(3u64))
        .otherwise(lit(k.len() as u64))
}

/// Mass of the rows matching `mask`, summed (0 when none).
pub fn mass_where(mask: Expr) -> Expr {
    col("mass_kg").filter(mask).sum()
}

/// Null where a value is not finite (a ratio over nothing).
pub fn finite_or_null(e: Expr) -> Expr {
    when(e.clone().is_finite()).then(e).otherwise(lit(NULL).cast(DataType::Float64))
}

/// Values of a Float64 column, None for nulls and non-finite values.
pub fn f64_values(df: &DataFrame, name: &str) -> PolarsResult<Vec<Option<f64>>> {
    let c = df.column(name)?.cast(&DataType::Float64)?;
    Ok(c.f64()?.iter().map(|v| v.filter(|x| x.is_finite())).collect())
}

/// First value of a Float64 column (one-row tables).
pub fn f64_at(df: &DataFrame, name: &str, row: usize) -> PolarsResult<Option<f64>> {
    Ok(f64_values(df, name)?.get(row).copied().flatten())
}

/// Sample mean, standard deviation (n - 1) and count of the finite values.
pub fn mean_sd(values: &[f64]) -> (f64, Option<f64>, usize) {
    let n = values.len();
    if n == 0 {
        return (f64::NAN, None, 0);
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, None, n);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
    (mean, Some(var.sqrt()), n)
}

/// Standard error of a mean from batch values: sd / sqrt(B) (None with fewer than 2 batches).
pub fn batch_se(values: &[f64]) -> Option<f64> {
    let (_, sd, n) = mean_sd(values);
    sd.map(|s| s / (n as f64).sqrt())
}

/// Standard error of a total over the window from its batch values: sqrt(B) sd (the window's
/// total is the sum of B batch totals; None with fewer than 2 batches).
pub fn batch_sum_se(values: &[f64]) -> Option<f64> {
    let (_, sd, n) = mean_sd(values);
    sd.map(|s| s * (n as f64).sqrt())
}

fn schema_of(fields: &[(&str, DataType)]) -> Schema {
    fields.iter().map(|(n, t)| Field::new((*n).into(), t.clone())).collect()
}

/// The schemas of a built-in step's tables (SQL steps get theirs from the query planner).
pub fn table_schemas(name: &str, kind: &Kind) -> Vec<(String, Schema)> {
    let names = kind.kind().table_names(name);
    let schemas = match kind {
        Kind::SteadyState { .. } => vec![steady_state::schema()],
        Kind::Fates { .. } => vec![fates::schema(false), fates::schema(true)],
        Kind::Partition { .. } => vec![partition::schema(), partition::batches_schema()],
        Kind::Efficiency { .. } => vec![efficiency::schema(), efficiency::batches_schema()],
        Kind::CutPoints { .. } => vec![cut_points::schema()],
        Kind::ResidenceTime { .. } => vec![residence_time::schema(), residence_time::histogram_schema()],
        Kind::Passage { .. } => vec![passage::schema(), passage::rates_schema()],
        Kind::Sql { .. } => unreachable!("SQL schemas come from the query"),
    };
    names.into_iter().zip(schemas).collect()
}

/// Selects and casts `df` to `schema` (the declared output of a step), so that what a step
/// writes is what the plan promised.
pub fn conform(df: DataFrame, schema: &Schema) -> PolarsResult<DataFrame> {
    let exprs: Vec<Expr> = schema.iter().map(|(n, t)| col(n.clone()).cast(t.clone())).collect();
    df.lazy().select(exprs).collect()
}

/// Every (batch, class) pair, for tables that list empty batches too.
pub fn batch_class_frame(window: &Window, classes: &DataFrame) -> PolarsResult<DataFrame> {
    let ids = classes.column("size_class")?.u16()?.clone();
    let sizes = classes.column("size_mm")?.f64()?.clone();
    let mut batch = Vec::new();
    let mut class = Vec::new();
    let mut size = Vec::new();
    for b in 0..window.batches {
        for (i, s) in ids.iter().zip(sizes.iter()) {
            batch.push(b);
            class.push(i.unwrap_or(0));
            size.push(s.unwrap_or(f64::NAN));
        }
    }
    let frame = df!("batch" => batch, "size_class" => class, "size_mm" => size)?;
    frame
        .lazy()
        .join(window.batch_frame()?.lazy(), [col("batch")], [col("batch")], JoinArgs::new(JoinType::Left))
        .collect()
}
