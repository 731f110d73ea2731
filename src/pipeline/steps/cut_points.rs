//! `cut_points`: d25, d50, d75 from the partition curve, and the imperfection
//! I = (d75 - d25) / (2 d50) (Equation 2 of the study, docs/pilot-screen.md; docs/validation.md §5.2).
//!
//! Method `log_linear` (default): the classes with a partition coefficient, sorted by size,
//! are joined by straight lines in (ln d, P); dN is where the curve crosses N/100. The curve
//! is scanned from the coarsest class down and the first crossing found is used (on a Tromp
//! curve with a fish-hook at the fine end, that is the main crossing); `crossings` counts all
//! of them, so a non-monotone curve is visible. Method `linear` does the same in (d, P).
//!
//! No extrapolation: when the curve never reaches a level (all classes above it, or all
//! below), dN is null and `reason` says which way it misses; so is I then.
//!
//! Error bars: the same interpolation on each batch's curve (`<partition>_batches`);
//! se = sd / sqrt(n) over the n batches where the value exists (null when n < 2).

use polars::prelude::*;
use serde_json::json;

use super::{Ctx, StepResult, batch_se};
use crate::pipeline::spec::Interpolation;

pub const LEVELS: [(f64, &str); 3] = [(0.25, "d25_mm"), (0.5, "d50_mm"), (0.75, "d75_mm")];

pub fn schema() -> Schema {
    super::schema_of(&[
        ("quantity", DataType::String),
        ("level", DataType::Float64),
        ("value", DataType::Float64),
        ("se", DataType::Float64),
        ("batches_used", DataType::UInt32),
        ("lower_size_mm", DataType::Float64),
        ("upper_size_mm", DataType::Float64),
        ("crossings", DataType::UInt32),
        ("method", DataType::String),
        ("reason", DataType::String),
    ])
}

pub fn method_name(i: Interpolation) -> &'static str {
    match i {
        Interpolation::LogLinear => "log_linear",
        Interpolation::Linear => "linear",
    }
}

pub fn method_description(i: Interpolation) -> &'static str {
    match i {
        Interpolation::LogLinear => {
            "linear interpolation of the partition coefficient in ln(size) between neighbouring classes with a coefficient; first crossing scanning from the coarsest class; no extrapolation"
        }
        Interpolation::Linear => {
            "linear interpolation of the partition coefficient in size between neighbouring classes with a coefficient; first crossing scanning from the coarsest class; no extrapolation"
        }
    }
}

/// The result of looking for one level on one curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    pub value: Option<f64>,
    pub bracket: Option<(f64, f64)>,
    pub crossings: u32,
    pub reason: Option<String>,
}

/// Finds where the curve `points` (size mm, P), sorted by size, crosses `level`.
pub fn crossing(points: &[(f64, f64)], level: f64, how: Interpolation) -> Crossing {
    let pct = level * 100.0;
    if points.len() < 2 {
        return Crossing {
            value: None,
            bracket: None,
            crossings: 0,
            reason: Some(format!(
                "fewer than two classes have a partition coefficient: d{pct:.0} cannot be interpolated"
            )),
        };
    }
    let x = |d: f64| match how {
        Interpolation::LogLinear => d.ln(),
        Interpolation::Linear => d,
    };
    let x_inv = |v: f64| match how {
        Interpolation::LogLinear => v.exp(),
        Interpolation::Linear => v,
    };
    // A pair of neighbours brackets the level when their coefficients lie on both sides of it
    // (or one of them is exactly on it).
    let crosses = |a: (f64, f64), b: (f64, f64)| (a.1 - level) * (b.1 - level) <= 0.0;
    let count = points.windows(2).filter(|w| crosses(w[0], w[1])).count() as u32;
    for i in (1..points.len()).rev() {
        let (lo, hi) = (points[i - 1], points[i]);
        if !crosses(lo, hi) {
            continue;
        }
        let value = if hi.1 == lo.1 {
            // A flat stretch exactly at the level: its middle.
            x_inv(0.5 * (x(lo.0) + x(hi.0)))
        } else {
            let t = (level - lo.1) / (hi.1 - lo.1);
            x_inv(x(lo.0) + t * (x(hi.0) - x(lo.0)))
        };
        return Crossing { value: Some(value), bracket: Some((lo.0, hi.0)), crossings: count.max(1), reason: None };
    }
    let (min, max) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let reason = if min > level {
        let at = points.iter().find(|p| p.1 == min).map_or(f64::NAN, |p| p.0);
        format!(
            "the partition curve stays above {pct:.0} % (lowest {:.1} % at {at} mm): d{pct:.0} lies outside the classes and is not extrapolated",
            min * 100.0
        )
    } else {
        let at = points.iter().find(|p| p.1 == max).map_or(f64::NAN, |p| p.0);
        format!(
            "the partition curve stays below {pct:.0} % (highest {:.1} % at {at} mm): d{pct:.0} lies outside the classes and is not extrapolated",
            max * 100.0
        )
    };
    Crossing { value: None, bracket: None, crossings: 0, reason: Some(reason) }
}

/// Points (size, P) of the classes with a coefficient, sorted by size.
fn curve(sizes: &[Option<f64>], p: &[Option<f64>]) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> =
        sizes.iter().zip(p).filter_map(|(d, p)| Some(((*d)?, (*p)?))).filter(|(d, _)| *d > 0.0).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts
}

fn imperfection(d: &[Option<f64>; 3]) -> Option<f64> {
    let (d25, d50, d75) = (d[0]?, d[1]?, d[2]?);
    (d50 > 0.0).then(|| (d75 - d25) / (2.0 * d50))
}

pub fn run(ctx: &Ctx, partition: &str, how: Interpolation) -> PolarsResult<StepResult> {
    let table = ctx.table(partition)?.collect()?;
    let points = curve(&super::f64_values(&table, "size_mm")?, &super::f64_values(&table, "partition_oversize")?);
    let found: Vec<Crossing> = LEVELS.iter().map(|(l, _)| crossing(&points, *l, how)).collect();
    let d = [found[0].value, found[1].value, found[2].value];
    let imp = imperfection(&d);

    // Per batch: the same on each batch's curve.
    let batches =
        ctx.table(&format!("{partition}_batches"))?.sort(["batch", "size_mm"], Default::default()).collect()?;
    let ids: Vec<Option<u32>> = batches.column("batch")?.u32()?.iter().collect();
    let sizes = super::f64_values(&batches, "size_mm")?;
    let ps = super::f64_values(&batches, "partition_oversize")?;
    let mut per_batch: Vec<[Option<f64>; 4]> = Vec::new();
    let mut start = 0;
    while start < ids.len() {
        let mut end = start;
        while end < ids.len() && ids[end] == ids[start] {
            end += 1;
        }
        let pts = curve(&sizes[start..end], &ps[start..end]);
        let v: Vec<Option<f64>> = LEVELS.iter().map(|(l, _)| crossing(&pts, *l, how).value).collect();
        let dv = [v[0], v[1], v[2]];
        per_batch.push([v[0], v[1], v[2], imperfection(&dv)]);
        start = end;
    }
    let se_of = |k: usize| -> (Option<f64>, u32) {
        let vals: Vec<f64> = per_batch.iter().filter_map(|b| b[k]).collect();
        (batch_se(&vals), vals.len() as u32)
    };

    let mut quantity = Vec::new();
    let mut level = Vec::new();
    let mut value = Vec::new();
    let mut se = Vec::new();
    let mut used = Vec::new();
    let mut lower = Vec::new();
    let mut upper = Vec::new();
    let mut crossings = Vec::new();
    let mut reason: Vec<Option<String>> = Vec::new();
    for (k, ((l, name), c)) in LEVELS.iter().zip(&found).enumerate() {
        let (s, n) = se_of(k);
        quantity.push(name.to_string());
        level.push(Some(*l));
        value.push(c.value);
        se.push(c.value.and(s));
        used.push(n);
        lower.push(c.bracket.map(|b| b.0));
        upper.push(c.bracket.map(|b| b.1));
        crossings.push(c.crossings);
        reason.push(c.reason.clone());
    }
    let (s, n) = se_of(3);
    quantity.push("imperfection".into());
    level.push(None);
    value.push(imp);
    se.push(imp.and(s));
    used.push(n);
    lower.push(None);
    upper.push(None);
    crossings.push(0);
    reason.push(imp.is_none().then(|| {
        let missing: Vec<&str> = LEVELS.iter().zip(&d).filter(|(_, v)| v.is_none()).map(|((_, n), _)| *n).collect();
        format!("needs d25, d50 and d75; missing: {}", missing.join(", "))
    }));
    let method = method_name(how);
    let out = df!(
        "quantity" => quantity,
        "level" => level,
        "value" => value,
        "se" => se,
        "batches_used" => used,
        "lower_size_mm" => lower,
        "upper_size_mm" => upper,
        "crossings" => crossings,
        "method" => vec![method; 4],
        "reason" => reason,
    )?;
    let mut info = serde_json::Map::new();
    info.insert("method".into(), json!(method));
    info.insert("method_description".into(), json!(method_description(how)));
    Ok(StepResult { tables: vec![(String::new(), out)], info, window: None, failure: None })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_linear_crossing_between_two_classes() {
        // P goes 0.2 -> 0.6 between 4 and 16 mm: P = 0.5 at t = 0.75 of the way in ln d,
        // d = exp(ln 4 + 0.75 ln 4) = 4^1.75 = 11.3137...
        let c = crossing(&[(4.0, 0.2), (16.0, 0.6)], 0.5, Interpolation::LogLinear);
        assert!((c.value.unwrap() - 4f64.powf(1.75)).abs() < 1e-12);
        let c = crossing(&[(4.0, 0.2), (16.0, 0.6)], 0.5, Interpolation::Linear);
        assert!((c.value.unwrap() - 13.0).abs() < 1e-12);
    }

    #[test]
    fn no_crossing_gives_a_reason_not_a_number() {
        let c = crossing(&[(4.0, 0.4), (8.0, 0.6), (16.0, 0.9)], 0.25, Interpolation::LogLinear);
        assert_eq!(c.value, None);
        assert!(c.reason.unwrap().contains("stays above 25 %"));
    }
}
