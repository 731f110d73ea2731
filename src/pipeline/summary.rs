//! summary.json: the numbers a process engineer designs a screen with, each scalar with its
//! standard error under the same name plus `_se`, per-class partition and residence times,
//! and how long the steady window would have to be for a requested precision.
//!
//! Error bars are batch means over the steady window: the window is split into B equal
//! batches (by event time), each statistic is computed per batch, and se = sd(batch values) /
//! sqrt(B') for intensive quantities (ratios, sizes, means), sqrt(B') * sd for the undersize
//! mass (a sum over batches), B' = batches where the statistic exists. `cut_size_mm` is an
//! input, not an estimate: its se is 0.
//!
//! Precision: se falls as 1 / sqrt(window length) when batches are independent, so reaching a
//! relative se r* needs a window T* = T (se / (r* |x|))^2; `precision.required_window_s` gives
//! T* per scalar and the largest of them.

use polars::prelude::*;
use serde_json::{Map, Value, json};

use super::ir::PlannedSummary;
use super::steps::{Ctx, batch_sum_se, f64_at, f64_values};

fn num(v: Option<f64>) -> Value {
    match v {
        Some(x) if x.is_finite() => json!(x),
        _ => Value::Null,
    }
}

pub fn build(ctx: &Ctx, spec: &PlannedSummary, header: Map<String, Value>) -> PolarsResult<Value> {
    let mut s = header;
    let mut reasons = Map::new();
    let mut scalars: Vec<(&'static str, Option<f64>, Option<f64>)> = Vec::new();
    let mut window_len = None;
    let mut batches = None;

    if let Some(step) = &spec.steady_state {
        let r = ctx.result(step);
        let w = r.window;
        s.insert("steady_window_s".into(), w.map_or(Value::Null, |w| json!([w.start_s, w.end_s])));
        s.insert("steady_state".into(), Value::Object(r.info.clone()));
        window_len = w.map(|w| w.length_s());
        batches = w.map(|w| w.batches);
    }
    if let Some(step) = &spec.efficiency {
        let r = ctx.result(step);
        let t = &r.tables[0].1;
        let v = |n: &str| f64_at(t, n, 0);
        s.insert("cut_size_mm".into(), num(v("cut_size_mm")?));
        s.insert("cut_size_mm_se".into(), json!(0.0));
        s.insert("cut_size_source".into(), r.info.get("cut_size_source").cloned().unwrap_or(Value::Null));
        for (key, col) in [
            ("efficiency", "efficiency"),
            ("undersize_recovery", "undersize_recovery"),
            ("efficiency_minus_undersize_recovery", "difference"),
            ("undersize_mass_kg", "undersize_mass_kg"),
        ] {
            let (x, se) = (v(col)?, v(&format!("{col}_se"))?);
            s.insert(key.into(), num(x));
            s.insert(format!("{key}_se"), num(se));
            // A relative precision of a difference that should be ~0 means nothing.
            if key != "efficiency_minus_undersize_recovery" {
                scalars.push((key, x, se));
            }
        }
        // a window given as numbers: the one the metrics are over (the contract's key is there
        // with or without a steady-state step)
        if spec.steady_state.is_none() {
            s.insert("steady_window_s".into(), r.window.map_or(Value::Null, |w| json!([w.start_s, w.end_s])));
        }
        let len = window_len.or_else(|| r.window.map(|w| w.length_s()));
        if let Some(len) = len {
            s.insert("undersize_mass_rate_kg_s".into(), num(v("undersize_mass_kg")?.map(|m| m / len)));
            s.insert("undersize_mass_rate_kg_s_se".into(), num(v("undersize_mass_kg_se")?.map(|m| m / len)));
        }
        for key in ["feed_coarse_fraction", "oversize_coarse_fraction"] {
            s.insert(key.into(), num(v(key)?));
            s.insert(format!("{key}_se"), num(v(&format!("{key}_se"))?));
        }
        s.insert("equation_1".into(), r.info.get("equation").cloned().unwrap_or(Value::Null));
        if let Some(reason) = r.info.get("reason").filter(|r| !r.is_null()) {
            reasons.insert("efficiency".into(), reason.clone());
        }
        window_len = window_len.or(len);
        batches = batches.or(r.window.map(|w| w.batches));
    }
    if let Some(step) = &spec.cut_points {
        let r = ctx.result(step);
        let t = &r.tables[0].1;
        let names: Vec<Option<String>> = t.column("quantity")?.str()?.iter().map(|o| o.map(str::to_string)).collect();
        let values = f64_values(t, "value")?;
        let ses = f64_values(t, "se")?;
        let why: Vec<Option<String>> = t.column("reason")?.str()?.iter().map(|o| o.map(str::to_string)).collect();
        for (i, name) in names.iter().enumerate() {
            let Some(name) = name else { continue };
            let key: &'static str = match name.as_str() {
                "d25_mm" => "d25_mm",
                "d50_mm" => "d50_mm",
                "d75_mm" => "d75_mm",
                "imperfection" => "imperfection",
                _ => continue,
            };
            s.insert(key.into(), num(values[i]));
            s.insert(format!("{key}_se"), num(ses[i]));
            scalars.push((key, values[i], ses[i]));
            if let Some(w) = &why[i] {
                reasons.insert(key.into(), json!(w));
            }
        }
        s.insert("cut_points_method".into(), r.info.get("method").cloned().unwrap_or(Value::Null));
        s.insert(
            "cut_points_method_description".into(),
            r.info.get("method_description").cloned().unwrap_or(Value::Null),
        );
    }

    // Per class: partition and residence times (and the fates, when named).
    let mut classes: Vec<Map<String, Value>> = Vec::new();
    for (c, size) in ctx.class_sizes()? {
        let mut m = Map::new();
        m.insert("size_class".into(), json!(c));
        m.insert("size_mm".into(), json!(size));
        classes.push(m);
    }
    let find = |classes: &mut Vec<Map<String, Value>>, c: u16| -> Option<usize> {
        classes.iter().position(|m| m.get("size_class") == Some(&json!(c)))
    };
    if let Some(step) = &spec.partition {
        let t = &ctx.result(step).tables[0].1;
        let ids: Vec<Option<u16>> = t.column("size_class")?.u16()?.iter().collect();
        let p = f64_values(t, "partition_oversize")?;
        let se = f64_values(t, "partition_oversize_se")?;
        for (i, id) in ids.iter().enumerate() {
            if let Some(k) = id.and_then(|id| find(&mut classes, id)) {
                classes[k].insert("partition_oversize".into(), num(p[i]));
                classes[k].insert("partition_oversize_se".into(), num(se[i]));
            }
        }
    }
    if let Some(step) = &spec.residence_time {
        let t = &ctx.result(step).tables[0].1;
        let ids: Vec<Option<u16>> = t.column("size_class")?.u16()?.iter().collect();
        let streams: Vec<Option<String>> = t.column("stream")?.str()?.iter().map(|o| o.map(str::to_string)).collect();
        let mean = f64_values(t, "mean_s")?;
        let se = f64_values(t, "mean_s_se")?;
        let count: Vec<Option<u64>> = t.column("count")?.u64()?.iter().collect();
        for i in 0..t.height() {
            let (Some(id), Some(stream)) = (ids[i], &streams[i]) else { continue };
            if let Some(k) = find(&mut classes, id) {
                classes[k].insert(format!("mean_residence_{stream}_s"), num(mean[i]));
                classes[k].insert(format!("mean_residence_{stream}_s_se"), num(se[i]));
                classes[k].insert(format!("residence_{stream}_count"), json!(count[i].unwrap_or(0)));
            }
        }
    }
    if let Some(step) = &spec.fates {
        let t = &ctx.result(step).tables[0].1;
        let ids: Vec<Option<u16>> = t.column("size_class")?.u16()?.iter().collect();
        let cols = ["fed_mass_kg", "passed_mass_kg", "discharged_mass_kg", "lost_mass_kg"];
        let values: Vec<Vec<Option<f64>>> = cols.iter().map(|c| f64_values(t, c)).collect::<PolarsResult<_>>()?;
        // Batch totals per (class, column) and per column over all classes, for the se of a sum.
        let b = &ctx.result(step).tables[1].1;
        let b_ids: Vec<Option<u16>> = b.column("size_class")?.u16()?.iter().collect();
        let b_batch: Vec<Option<u32>> = b.column("batch")?.u32()?.iter().collect();
        let b_values: Vec<Vec<Option<f64>>> = cols.iter().map(|c| f64_values(b, c)).collect::<PolarsResult<_>>()?;
        let n_batches = b_batch.iter().flatten().max().map_or(0, |m| *m as usize + 1);
        let mut by_class: std::collections::HashMap<u16, Vec<[f64; 4]>> = Default::default();
        let mut all = vec![[0.0f64; 4]; n_batches];
        for (r, (id, batch)) in b_ids.iter().zip(&b_batch).enumerate() {
            let (Some(id), Some(batch)) = (id, batch) else { continue };
            let row = &mut by_class.entry(*id).or_insert_with(|| vec![[0.0; 4]; n_batches])[*batch as usize];
            for j in 0..4 {
                row[j] += b_values[j][r].unwrap_or(0.0);
                all[*batch as usize][j] += b_values[j][r].unwrap_or(0.0);
            }
        }
        let se_of = |rows: Option<&Vec<[f64; 4]>>, j: usize| {
            num(rows.and_then(|rows| batch_sum_se(&rows.iter().map(|r| r[j]).collect::<Vec<_>>())))
        };
        let mut totals = [0.0f64; 4];
        for (i, id) in ids.iter().enumerate() {
            if let Some(k) = id.and_then(|id| find(&mut classes, id)) {
                for (j, c) in cols.iter().enumerate() {
                    classes[k].insert((*c).into(), num(values[j][i]));
                    classes[k].insert(format!("{c}_se"), se_of(id.and_then(|id| by_class.get(&id)), j));
                    totals[j] += values[j][i].unwrap_or(0.0);
                }
            }
        }
        let mut window_masses = Map::new();
        for (j, key) in ["fed", "passed", "discharged", "lost"].iter().enumerate() {
            window_masses.insert((*key).into(), json!(totals[j]));
            window_masses.insert(format!("{key}_se"), se_of(Some(&all), j));
        }
        s.insert("mass_in_window_kg".into(), Value::Object(window_masses));
    }
    s.insert("classes".into(), Value::Array(classes.into_iter().map(Value::Object).collect()));

    // Precision: the window needed for the target relative standard error.
    let mut required = Map::new();
    let mut worst: Option<(&str, f64)> = None;
    if let Some(len) = window_len {
        for (key, x, se) in &scalars {
            let need = match (x, se) {
                (Some(x), Some(se)) if *x != 0.0 => Some(len * (se / (spec.target_rel_se * x.abs())).powi(2)),
                _ => None,
            };
            required.insert((*key).into(), num(need));
            if let Some(n) = need
                && worst.is_none_or(|(_, w)| n > w)
            {
                worst = Some((key, n));
            }
        }
    }
    s.insert(
        "precision".into(),
        json!({
            "target_rel_se": spec.target_rel_se,
            "window_s": num(window_len),
            "batches": batches,
            "required_window_s": required,
            "required_window_s_max": num(worst.map(|w| w.1)),
            "limiting": worst.map(|w| w.0),
            "rule": "se scales as 1/sqrt(window length): required = window_s * (se / (target_rel_se * |value|))^2",
        }),
    );
    s.insert(
        "error_bars".into(),
        json!("batch means: the window is split into equal batches by event time; each statistic is computed per batch; se = sd / sqrt(n) over the n batches where it exists (ratios, sizes, means); sqrt(n) * sd for masses summed over the window; cut_size_mm is an input (se 0)"),
    );
    s.insert("reasons".into(), Value::Object(reasons));
    Ok(Value::Object(s))
}
