//! `steady_state`: binned mass rates of feed, pass, discharge and lost per size class, and the
//! steady window.
//!
//! The steady window is where the screen's inflow equals its outflow for every size class
//! (the study's definition, docs/pilot-screen.md "What was measured") and the
//! hold-up on the deck is stationary (docs/validation.md §5.1: evaluate only after hold-up is
//! stationary, over >= ~3 residence times and >= 10 vibration periods).
//!
//! Method `mser5_then_balance`: bins of `bin_s` from t = 0; the window ends at the end of the
//! last complete bin while the feed runs. Its start is the end of the warm-up by MSER-5 (White
//! 1997; White, Cobb & Spratt 2000; [`super::output_analysis::mser_truncation`]) on two series of
//! the hold-up on the deck, observed five times a bin and averaged per bin: its mass (which the
//! coarse classes dominate) and its particle count (the fine ones); the later of the two
//! truncations. A series still changing at half the run gives no window. The balance tests are
//! then the verdict on [t_k, end):
//! 1. for every class with inflow or outflow, |out_c - in_c| <= tolerance * in_c, where in_c is
//!    the mass fed and out_c the mass passed + discharged + lost in the window;
//! 2. the hold-up H(t) (mass fed minus mass out since t = 0, at the bin edges) is stationary:
//!    |H(t_k) - mean H| <= holdup_tolerance * mean H (the window does not start on the filling
//!    ramp) and |mean H of the second half - mean H of the first half| <= holdup_tolerance * mean H
//!    (no drift within the window);
//! 3. the window lasts at least min_residence_times * tau, tau = mean H / feed rate (Little's
//!    law), and at least min_vibration_periods / f (when the manifest gives f).
//!
//! A window that fails them is refused, with what fails. The earliest start that passed them
//! (the method before MSER-5) took windows that began on the filling ramp whenever the counting
//! noise of the coarse classes allowed it.
//!
//! A run has whole particles: a class of 26.6 mm rock carries a handful of particles on the deck
//! at a time, so its out - in over a window (= its hold-up at the start minus at the end) moves
//! by a particle's mass however steady the screen is. Each test therefore allows the larger of
//! its relative tolerance and `noise_sigmas` standard deviations of that counting noise, taking
//! the number of particles on the deck as Poisson (compound Poisson in mass: var H_c = q_c mean H_c,
//! q_c = sum m^2 / sum m over the class's feed events, the mass-weighted particle mass):
//! - class balance: sigma = sqrt(2 q_c mean H_c) (the hold-up at two instants);
//! - hold-up start: sigma = sqrt(sum_c q_c mean H_c);
//! - hold-up drift: that sigma times sqrt(2 / n), n = half the window over tau, at least 1 (the
//!   half-window means average n roughly independent hold-ups).
//!
//! `noise_sigmas: 0` gives the bare relative tolerances.
//!
//! `window_start_s` (and `window_end_s`) given: that window is used as it is, with no detection;
//! the tests above are judged on it (from the bin edge nearest its start) and reported as its
//! `verdict`, so a run with no detected window can still be analysed, knowingly.

use polars::prelude::*;
use serde_json::{Value, json};

use super::output_analysis::{batch_count, mser_truncation};

/// The key of the steady-state step's output that warns of error bars too small to trust; the
/// summary's `warnings` carry it too.
pub const ERROR_BARS_WARNING: &str = "error_bars_warning";
use super::{Ctx, StepResult, Window, is_event};
use crate::pipeline::ir::SteadyStateSettings as Settings;

pub const METHOD: &str = "mser5_then_balance";

pub fn schema() -> Schema {
    super::schema_of(&[
        ("bin", DataType::UInt32),
        ("bin_start_s", DataType::Float64),
        ("bin_end_s", DataType::Float64),
        ("size_class", DataType::UInt16),
        ("size_mm", DataType::Float64),
        ("feed_rate_kg_s", DataType::Float64),
        ("pass_rate_kg_s", DataType::Float64),
        ("discharge_rate_kg_s", DataType::Float64),
        ("lost_rate_kg_s", DataType::Float64),
        ("outflow_rate_kg_s", DataType::Float64),
        ("holdup_kg", DataType::Float64),
        ("in_window", DataType::Boolean),
    ])
}

/// How well a candidate window meets each criterion. Deviations are relative to the mean
/// (class inflow, or mean hold-up); each has its allowance (the larger of the relative tolerance
/// and the counting noise), and a ratio deviation / allowance <= 1 passes.
#[derive(Debug, Clone)]
struct Candidate {
    start_bin: usize,
    /// |out - in| / in of the class with the largest ratio to its allowance, and that class.
    imbalance: f64,
    imbalance_allowed: f64,
    worst_class: usize,
    start_deviation: f64,
    drift: f64,
    start_allowed: f64,
    drift_allowed: f64,
    length_s: f64,
    min_length_s: f64,
    mean_holdup_kg: f64,
    residence_s: f64,
}

impl Candidate {
    fn score(&self) -> f64 {
        (self.imbalance / self.imbalance_allowed)
            .max(self.start_deviation / self.start_allowed)
            .max(self.drift / self.drift_allowed)
            .max(self.min_length_s / self.length_s)
    }
}

/// a / b, with 0 / 0 = 0 (nothing to allow, nothing off) and x / 0 = infinity.
fn ratio(a: f64, b: f64) -> f64 {
    if a == 0.0 {
        0.0
    } else if b > 0.0 {
        a / b
    } else {
        f64::INFINITY
    }
}

/// The bin (and fifth) index of events after the last bin; also the largest index.
const OUTSIDE: u64 = (1 << 20) - 1;

pub fn run(ctx: &Ctx, events: &str, s: &Settings) -> PolarsResult<StepResult> {
    let ev = ctx.events(events)?;
    let ends = ev
        .clone()
        .select([
            col("time_s").max().alias("last_s"),
            col("time_s").filter(is_event("feed")).max().alias("last_feed_s"),
        ])
        .collect()?;
    let last_s = super::f64_at(&ends, "last_s", 0)?.unwrap_or(0.0);
    let last_feed_s = super::f64_at(&ends, "last_feed_s", 0)?.unwrap_or(0.0);
    let data_end_s = ctx.run.simulated_time_s.unwrap_or(last_s).max(last_s);
    // The window ends while the feed runs: at the scene's feed stop, or (events made elsewhere)
    // at the last feed event when it comes well before the end of the data.
    let feed_end_s = match ctx.run.feed_stop_s {
        Some(stop) if stop < data_end_s => stop,
        _ if ctx.run.feed_stop_s.is_none() && last_feed_s < data_end_s - 2.0 * s.bin_s => last_feed_s,
        _ => data_end_s,
    };
    if let Some(end) = s.window_end_s.filter(|end| *end > data_end_s * (1.0 + 1e-12)) {
        return Err(PolarsError::ComputeError(
            format!("window_end_s = {end} s is past the end of the data ({data_end_s} s)").into(),
        ));
    }
    let analysed_end_s = s.window_end_s.unwrap_or(feed_end_s);
    let n_bins = ((analysed_end_s / s.bin_s) * (1.0 + 1e-12)).floor().max(0.0) as usize;

    let classes = ctx.class_sizes()?;
    let n_classes = classes.len();
    let class_index: std::collections::HashMap<u16, usize> =
        classes.iter().enumerate().map(|(i, (c, _))| (*c, i)).collect();

    let fifths = 5 * n_bins;
    let fifth_s = s.bin_s / 5.0;
    if fifths >= OUTSIDE as usize {
        return Err(PolarsError::ComputeError(
            format!("bin_s = {} s makes {n_bins} bins of the data: too many (at most {})", s.bin_s, OUTSIDE / 5).into(),
        ));
    }
    // One pass over the events: mass, mass squared and count per fifth of a bin, bin, class and
    // kind, packed in one integer key (fifth and bin each computed from the time; OUTSIDE for
    // events after the last bin).
    let in_bins = col("time_s").lt(lit(n_bins as f64 * s.bin_s)).and(col("time_s").gt_eq(lit(0.0)));
    let index_of = |width_s: f64, last: usize| {
        when(in_bins.clone())
            .then(((col("time_s") / lit(width_s)).floor().cast(DataType::UInt64)).clip_max(lit(last as u64)))
            .otherwise(lit(OUTSIDE))
    };
    let kind = super::balance_kind_index();
    let key = (index_of(fifth_s, fifths.max(1) - 1) * lit(1u64 << 40))
        + (index_of(s.bin_s, n_bins.max(1) - 1) * lit(1u64 << 20))
        + (col("size_class").cast(DataType::UInt64) * lit(8u64))
        + kind;
    let sums = ev
        .select([key.alias("key"), col("mass_kg")])
        .group_by([col("key")])
        .agg([
            len().cast(DataType::Float64).alias("count"),
            col("mass_kg").sum().alias("m"),
            (col("mass_kg") * col("mass_kg")).sum().alias("m2"),
        ])
        // in a fixed order, so that the sums over these rows are the same every time
        .sort(["key"], Default::default())
        .collect()?;
    // Dense [bin][class][kind] masses, the hold-up's change per fifth (mass and number on the
    // deck: the series of MSER-5, observed five times a bin and averaged per bin) and the
    // mass-weighted particle mass q_c = sum m^2 / sum m of each class's feed, from the sums.
    let mut mass = vec![[0.0f64; 4]; n_bins * n_classes];
    let (mut mass_series, mut count_series) = (vec![0.0f64; fifths], vec![0.0f64; fifths]);
    let (mut feed_m2, mut feed_m) = (vec![0.0f64; n_classes], vec![0.0f64; n_classes]);
    {
        let keys = sums.column("key")?.u64()?;
        let (n, m, m2) =
            (super::f64_values(&sums, "count")?, super::f64_values(&sums, "m")?, super::f64_values(&sums, "m2")?);
        for row in 0..sums.height() {
            let Some(key) = keys.get(row) else { continue };
            let (fifth, bin, class, kind) = (
                (key >> 40) as usize,
                ((key >> 20) & OUTSIDE) as usize,
                ((key >> 3) & 0xffff) as u16,
                (key & 7) as usize,
            );
            let (n, m, m2) = (n[row].unwrap_or(0.0), m[row].unwrap_or(0.0), m2[row].unwrap_or(0.0));
            let sign = match kind {
                0 => 1.0,
                k if k < super::BALANCE_KINDS.len() => -1.0,
                _ => 0.0,
            };
            if fifth < fifths {
                mass_series[fifth] += sign * m;
                count_series[fifth] += sign * n;
            }
            let Some(&ci) = class_index.get(&class) else { continue };
            if kind == 0 {
                feed_m2[ci] += m2;
                feed_m[ci] += m;
            }
            if bin < n_bins && kind < super::BALANCE_KINDS.len() {
                mass[bin * n_classes + ci][kind] += m;
            }
        }
    }
    let q: Vec<f64> = feed_m2.iter().zip(&feed_m).map(|(m2, m)| if *m > 0.0 { m2 / m } else { 0.0 }).collect();
    let per_bin_mean = |changes: &[f64]| -> Vec<f64> {
        let mut running = 0.0;
        let at_fifths: Vec<f64> = changes
            .iter()
            .map(|d| {
                running += d;
                running
            })
            .collect();
        at_fifths.chunks(5).map(|c| c.iter().sum::<f64>() / c.len() as f64).collect()
    };
    let truncation = [
        ("hold-up mass", mser_truncation(&per_bin_mean(&mass_series))),
        ("hold-up particle count", mser_truncation(&per_bin_mean(&count_series))),
    ];
    let at = |b: usize, c: usize| &mass[b * n_classes + c];
    let out = |m: &[f64; 4]| m[1] + m[2] + m[3];

    // Hold-up per class and in total at the end of each bin.
    let mut holdup_class = vec![0.0f64; n_bins * n_classes];
    let mut holdup = vec![0.0f64; n_bins + 1]; // holdup[k] = H at t_k = k * bin_s
    {
        let mut running = vec![0.0f64; n_classes];
        for b in 0..n_bins {
            for c in 0..n_classes {
                running[c] += at(b, c)[0] - out(at(b, c));
                holdup_class[b * n_classes + c] = running[c];
            }
            holdup[b + 1] = running.iter().sum();
        }
    }
    // Suffix sums of inflow and outflow per class: in/out over [t_k, end).
    let mut suffix_in = vec![0.0f64; (n_bins + 1) * n_classes];
    let mut suffix_out = vec![0.0f64; (n_bins + 1) * n_classes];
    for b in (0..n_bins).rev() {
        for c in 0..n_classes {
            suffix_in[b * n_classes + c] = suffix_in[(b + 1) * n_classes + c] + at(b, c)[0];
            suffix_out[b * n_classes + c] = suffix_out[(b + 1) * n_classes + c] + out(at(b, c));
        }
    }
    // Prefix sums of the hold-up at bin ends, for the half-window means; per class for the
    // counting noise.
    let mut prefix_h = vec![0.0f64; n_bins + 2];
    for k in 1..=n_bins {
        prefix_h[k + 1] = prefix_h[k] + holdup[k];
    }
    let mut prefix_hc = vec![0.0f64; (n_bins + 1) * n_classes];
    for b in 0..n_bins {
        for c in 0..n_classes {
            prefix_hc[(b + 1) * n_classes + c] = prefix_hc[b * n_classes + c] + holdup_class[b * n_classes + c];
        }
    }
    // Mean hold-up of class c at the ends of bins k..n (never below 0: a class can be momentarily
    // "negative" only through events made elsewhere).
    let mean_hc = |k: usize, c: usize| -> f64 {
        let bins = (n_bins - k) as f64;
        ((prefix_hc[n_bins * n_classes + c] - prefix_hc[k * n_classes + c]) / bins).max(0.0)
    };
    let mean_h = |from: usize, to: usize| -> f64 {
        // mean of holdup[from..=to-1+1]: the hold-up at the ends of bins from..to
        if to <= from { f64::NAN } else { (prefix_h[to + 1] - prefix_h[from + 1]) / (to - from) as f64 }
    };
    let period_s = ctx.run.vibration_hz.map(|f| 1.0 / f);

    let mut candidates = Vec::new();
    for k in 0..n_bins.saturating_sub(1) {
        let bins = n_bins - k;
        let length_s = bins as f64 * s.bin_s;
        let (mut imbalance, mut imbalance_allowed, mut worst_class) = (0.0, s.tolerance, 0);
        let mut in_total = 0.0;
        let mut holdup_variance = 0.0;
        for c in 0..n_classes {
            let i = suffix_in[k * n_classes + c];
            let o = suffix_out[k * n_classes + c];
            in_total += i;
            let variance_c = q[c] * mean_hc(k, c);
            holdup_variance += variance_c;
            if i == 0.0 && o == 0.0 {
                continue; // an empty class carries no mass
            }
            let relative = ratio((o - i).abs(), i);
            let allowed = s.tolerance.max(ratio(s.noise_sigmas * (2.0 * variance_c).sqrt(), i));
            if ratio(relative, allowed) > ratio(imbalance, imbalance_allowed) {
                (imbalance, imbalance_allowed, worst_class) = (relative, allowed, c);
            }
        }
        if in_total <= 0.0 {
            continue;
        }
        // H at the ends of bins k..n-1 (indices k+1..=n of `holdup`).
        let h_all = mean_h(k, n_bins);
        let half = k + bins / 2;
        let h_first = mean_h(k, half);
        let h_second = mean_h(half, n_bins);
        let (start_deviation, drift) = if h_all > 0.0 {
            ((holdup[k] - h_all).abs() / h_all, (h_second - h_first).abs() / h_all)
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        let residence_s = h_all / (in_total / length_s);
        let holdup_sigma = holdup_variance.sqrt() / h_all;
        let independent = (0.5 * length_s / residence_s).max(1.0);
        let start_allowed = s.holdup_tolerance.max(s.noise_sigmas * holdup_sigma);
        let drift_allowed = s.holdup_tolerance.max(s.noise_sigmas * holdup_sigma * (2.0 / independent).sqrt());
        let min_length_s =
            (s.min_residence_times * residence_s).max(period_s.map_or(0.0, |p| s.min_vibration_periods * p));
        candidates.push(Candidate {
            start_bin: k,
            imbalance,
            imbalance_allowed,
            worst_class,
            start_deviation,
            drift,
            start_allowed: if start_allowed.is_finite() { start_allowed } else { s.holdup_tolerance },
            drift_allowed: if drift_allowed.is_finite() { drift_allowed } else { s.holdup_tolerance },
            length_s,
            min_length_s,
            mean_holdup_kg: h_all,
            residence_s,
        });
    }
    let window_end_s = s.window_end_s.unwrap_or(n_bins as f64 * s.bin_s);
    // A given start: the candidate of the nearest bin edge is its verdict, the window is the user's.
    let given = s.window_start_s.map(|start| {
        let k = ((start / s.bin_s).round() as usize).min(n_bins.saturating_sub(2));
        (start, candidates.iter().find(|c| c.start_bin == k).cloned())
    });
    // Detected: the warm-up is the later MSER-5 truncation of the two hold-up series; the
    // balance tests at that start are the verdict.
    let mser_start = truncation.iter().map(|(_, d)| *d).try_fold(0usize, |a, d| d.map(|d| a.max(d)));
    let verdict = match &given {
        Some((_, verdict)) => verdict.clone(),
        None => mser_start.and_then(|k| candidates.iter().find(|c| c.start_bin == k).cloned()),
    };
    let chosen = match &given {
        Some(_) => verdict.clone(),
        None => verdict.clone().filter(|c| c.score() <= 1.0),
    };
    let batches_for = |length_s: f64, residence_s: f64| s.batches.unwrap_or_else(|| batch_count(length_s, residence_s));
    let window = match &given {
        Some((start, v)) => (*start < window_end_s).then(|| Window {
            start_s: *start,
            end_s: window_end_s,
            batches: batches_for(window_end_s - start, v.as_ref().map_or(0.0, |c| c.residence_s)),
        }),
        None => chosen.as_ref().map(|c| Window {
            start_s: c.start_bin as f64 * s.bin_s,
            end_s: window_end_s,
            batches: batches_for(window_end_s - c.start_bin as f64 * s.bin_s, c.residence_s),
        }),
    };

    // The rates table: every bin and class.
    let mut cols: [Vec<f64>; 7] = Default::default();
    let (mut bin_ids, mut class_ids, mut inside) = (Vec::new(), Vec::new(), Vec::new());
    let mut bin_starts = Vec::new();
    for b in 0..n_bins {
        for (ci, (c, size)) in classes.iter().enumerate() {
            let m = at(b, ci);
            bin_ids.push(b as u32);
            bin_starts.push(b as f64 * s.bin_s);
            class_ids.push(*c);
            cols[0].push(*size);
            cols[1].push(m[0] / s.bin_s);
            cols[2].push(m[1] / s.bin_s);
            cols[3].push(m[2] / s.bin_s);
            cols[4].push(m[3] / s.bin_s);
            cols[5].push(out(m) / s.bin_s);
            cols[6].push(holdup_class[b * n_classes + ci]);
            inside.push(window.is_some_and(|w| b as f64 * s.bin_s + 1e-9 * s.bin_s >= w.start_s));
        }
    }
    let bin_ends: Vec<f64> = bin_starts.iter().map(|t| t + s.bin_s).collect();
    let [size_mm, feed, pass, discharge, lost, outflow, hold] = cols;
    let table = df!(
        "bin" => bin_ids,
        "bin_start_s" => bin_starts,
        "bin_end_s" => bin_ends,
        "size_class" => class_ids,
        "size_mm" => size_mm,
        "feed_rate_kg_s" => feed,
        "pass_rate_kg_s" => pass,
        "discharge_rate_kg_s" => discharge,
        "lost_rate_kg_s" => lost,
        "outflow_rate_kg_s" => outflow,
        "holdup_kg" => hold,
        "in_window" => inside,
    )?;

    let describe = |c: &Candidate| {
        json!({
            "start_s": c.start_bin as f64 * s.bin_s,
            "max_class_imbalance": finite(c.imbalance),
            "max_class_imbalance_allowed": finite(c.imbalance_allowed),
            "worst_class": classes.get(c.worst_class).map(|x| x.0),
            "worst_class_size_mm": classes.get(c.worst_class).map(|x| x.1),
            "holdup_start_deviation": finite(c.start_deviation),
            "holdup_start_deviation_allowed": finite(c.start_allowed),
            "holdup_drift": finite(c.drift),
            "holdup_drift_allowed": finite(c.drift_allowed),
            "mean_holdup_kg": finite(c.mean_holdup_kg),
            "mean_residence_s": finite(c.residence_s),
            "length_s": c.length_s,
            "min_length_s": finite(c.min_length_s),
        })
    };
    let mut info = serde_json::Map::new();
    info.insert("method".into(), json!(METHOD));
    info.insert(
        "method_description".into(),
        json!("start t_k = the later MSER-5 truncation (White 1997) of the hold-up's mass and particle count, observed 5 times a bin; verdict over [t_k, end): |out_c - in_c| <= max(tolerance * in_c, noise_sigmas * sqrt(2 q_c mean H_c)) for every class carrying mass (out = pass + discharge + lost, q_c = sum m^2 / sum m of its feed); |H(t_k) - mean H| <= max(holdup_tolerance * mean H, noise_sigmas * sigma_H) and |mean H(2nd half) - mean H(1st half)| <= max(holdup_tolerance * mean H, noise_sigmas * sigma_H * sqrt(2 / n)), H = hold-up on the deck, sigma_H = sqrt(sum_c q_c mean H_c), n = max(1, length / 2 / residence time); length >= max(min_residence_times * mean H / feed rate, min_vibration_periods / f)"),
    );
    info.insert("bin_s".into(), json!(s.bin_s));
    info.insert("tolerance".into(), json!(s.tolerance));
    info.insert("holdup_tolerance".into(), json!(s.holdup_tolerance));
    info.insert("min_residence_times".into(), json!(s.min_residence_times));
    info.insert("min_vibration_periods".into(), json!(s.min_vibration_periods));
    info.insert("noise_sigmas".into(), json!(s.noise_sigmas));
    info.insert("vibration_period_s".into(), json!(period_s));
    info.insert("batches".into(), json!(window.map(|w| w.batches)));
    info.insert("batches_from_data".into(), json!(s.batches.is_none()));
    info.insert(
        "mser5_start_s".into(),
        Value::Object(
            truncation.iter().map(|(name, d)| ((*name).to_string(), json!(d.map(|d| d as f64 * s.bin_s)))).collect(),
        ),
    );
    info.insert("data_end_s".into(), json!(data_end_s));
    info.insert("feed_end_s".into(), json!(feed_end_s));
    info.insert("window_s".into(), window.map_or(Value::Null, |w| json!([w.start_s, w.end_s])));
    // Batches much shorter than a residence time share most of their particles: their means are
    // correlated and the batch-means error bars come out too small (on the study's strip, 1.43 s
    // of residence, 8 batches of 0.31 s gave the recovery a third of the error a 4.5 s window's
    // batches of 0.56 s scale to; those pass the replicate checks).
    let residence_s = match &given {
        Some((_, v)) => v.as_ref().map(|c| c.residence_s),
        None => chosen.as_ref().map(|c| c.residence_s),
    };
    if let (Some(w), Some(res)) = (window, residence_s.filter(|r| r.is_finite() && *r > 0.0)) {
        let batch_s = (w.end_s - w.start_s) / f64::from(w.batches.max(1));
        info.insert("batch_s".into(), json!(batch_s));
        if batch_s < 0.25 * res {
            info.insert(
                ERROR_BARS_WARNING.into(),
                json!(format!(
                    "the window's {} batches of {batch_s:.2} s are shorter than a quarter of the mean residence time ({res:.2} s): \
                     they share particles, so the error bars understate the error; a window of {:.1} s or more, or fewer \
                     batches, gives error bars to trust",
                    w.batches,
                    0.25 * res * f64::from(w.batches.max(1)),
                )),
            );
        }
    }
    if let Some(c) = &chosen {
        info.insert("at_window".into(), describe(c));
    }

    let reasons = |best: &Candidate| -> Vec<String> {
        let mut why = Vec::new();
        let pct = |x: f64| (x * 1000.0).round() / 10.0;
        if best.imbalance > best.imbalance_allowed {
            let (c, size) = classes[best.worst_class];
            why.push(format!(
                "class {c} ({} mm) has outflow {:.1} % off its inflow (tolerance {} %)",
                (size * 1e6).round() / 1e6,
                best.imbalance * 100.0,
                pct(best.imbalance_allowed)
            ));
        }
        if best.start_deviation > best.start_allowed || best.drift > best.drift_allowed {
            why.push(format!(
                "the hold-up is not stationary (start {:.1} % off its mean, tolerance {} %; drift {:.1} %, tolerance {} %)",
                best.start_deviation * 100.0,
                pct(best.start_allowed),
                best.drift * 100.0,
                pct(best.drift_allowed)
            ));
        }
        if best.min_length_s > best.length_s {
            why.push(format!(
                "it lasts {:.3} s, less than the {:.3} s needed ({} residence times of {:.3} s, {} vibration periods)",
                best.length_s, best.min_length_s, s.min_residence_times, best.residence_s, s.min_vibration_periods
            ));
        }
        why
    };
    if let Some((start, verdict)) = &given {
        info.insert("window_given".into(), json!(true));
        let text = match verdict {
            Some(c) if c.score() <= 1.0 => "steady: every test passes".to_string(),
            Some(c) => format!("not steady: {}", reasons(c).join("; and ")),
            None => "not judged: the window is shorter than two bins".to_string(),
        };
        info.insert("verdict".into(), json!(text));
        if window.is_none() {
            return Err(PolarsError::ComputeError(
                format!("window_start_s = {start} s is not before the window's end ({window_end_s} s)").into(),
            ));
        }
    }

    let failure = if window.is_some() {
        None
    } else {
        let end = n_bins as f64 * s.bin_s;
        Some(match (mser_start, &verdict) {
            (None, _) if n_bins >= 4 => {
                let unsettled: Vec<&str> =
                    truncation.iter().filter(|(_, d)| d.is_none()).map(|(name, _)| *name).collect();
                format!(
                    "no steady window in [0, {}] s: the {} on the deck {} still changing at half the run (MSER-5 finds no end of the warm-up in the first half). Run the scene longer, or give the window (window_start_s, window_end_s)",
                    n_bins as f64 * s.bin_s,
                    unsettled.join(" and the "),
                    if unsettled.len() > 1 { "are" } else { "is" }
                )
            }
            (_, None) => format!(
                "no steady window: the events give {n_bins} complete bins of {} s with feed before {end} s; nothing to balance",
                s.bin_s
            ),
            (_, Some(best)) => {
                info.insert("best_candidate".into(), describe(best));
                format!(
                    "no steady window in [0, {end}] s: after the warm-up that MSER-5 finds, the window [{}, {end}] s fails because {}. Run the scene longer, loosen the step's tolerance / holdup_tolerance, or give the window (window_start_s, window_end_s)",
                    best.start_bin as f64 * s.bin_s,
                    reasons(best).join("; and ")
                )
            }
        })
    };
    Ok(StepResult { tables: vec![(String::new(), table)], info, window, failure })
}

fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}
