//! `sql`: one polars SQL SELECT over the inputs (events, states, diagnostics) and the tables of
//! earlier steps, each registered under its name.

use polars::prelude::*;
use polars::sql::SQLContext;

use super::{Ctx, StepResult};

pub fn run(ctx: &Ctx, query: &str, reads: &[String]) -> PolarsResult<StepResult> {
    let mut sql = SQLContext::new();
    for input in ["events", "states", "diagnostics"] {
        if let Ok(lf) = ctx.table(input) {
            sql.register(input, lf);
        }
    }
    for step in reads {
        if let Some(result) = ctx.results.get(step) {
            for (name, df) in &result.tables {
                sql.register(name, df.clone().lazy());
            }
        }
    }
    let table = sql.execute(query)?.collect()?;
    let mut info = serde_json::Map::new();
    info.insert("query".into(), serde_json::json!(query));
    Ok(StepResult { tables: vec![(String::new(), table)], info, ..Default::default() })
}
