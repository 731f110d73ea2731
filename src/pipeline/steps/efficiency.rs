//! `efficiency`: Equation 1 and the undersize recovery, from the events in a window.
//!
//! Contract wording, with the letters of docs/validation.md §5.1 (which also gives the
//! equivalent form in undersize fractions): E = (c - f) / (c (1 - f)), with f the mass
//! fraction coarser than the cut in the feed and c the mass fraction coarser than the cut in
//! the oversize (discharged) stream. "Coarser than
//! the cut" means `size_mm >= cut_size_mm` (a particle as large as the aperture cannot pass a
//! square opening); the comparison allows a relative 1e-9 for sizes converted from metres.
//!
//! The undersize recovery is counted directly: R_u = mass passed finer than the cut / mass fed
//! finer than the cut. When no oversize passes and the window balances, E = R_u exactly
//! (docs/validation.md §5.1); `difference` = E - R_u measures misplaced oversize in the undersize.
//!
//! Error bars: the ratios (f, c, E, R_u and their difference) are estimated from the window's
//! sums, and their standard errors by the delete-one-batch jackknife of those sums corrected for
//! the hold-up finer and coarser than the cut ([`super::output_analysis::buffered_jackknife_se`]):
//! the mean of per-batch ratios would weigh a batch with three coarse particles in the oversize
//! like one with thirty, and the bare jackknife counts the hold-up's fluctuation at every batch
//! edge where the window's sums feel it at two. The undersize mass, a sum over the batches, has
//! the same correction ([`super::output_analysis::buffered_sum_variance`]). The batches table
//! keeps the per-batch ratios, to look at.

use polars::prelude::*;
use serde_json::json;

use super::output_analysis::{buffered_jackknife_se, buffered_sum_variance};
use super::{Ctx, StepResult, Window, batch_sum_se, f64_at, f64_values, is_event, mass_where};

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
        mass_where(is_event("pass").and(coarse.clone())).alias("undersize_coarse_mass_kg"),
        mass_where(is_event("lost").and(coarse.clone().not())).alias("lost_fine_mass_kg"),
        mass_where(is_event("lost").and(coarse)).alias("lost_coarse_mass_kg"),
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

/// The summed masses of a window (or batch) the ratios and the hold-up changes are computed
/// from, in this order.
type Sums = [f64; 9];
const SUM_COLUMNS: [&str; 9] = [
    "fed_mass_kg",
    "fed_coarse_mass_kg",
    "fed_fine_mass_kg",
    "oversize_mass_kg",
    "oversize_coarse_mass_kg",
    "passed_fine_mass_kg",
    "undersize_coarse_mass_kg",
    "lost_fine_mass_kg",
    "lost_coarse_mass_kg",
];

/// The change of the hold-up finer and coarser than the cut over a batch: fed minus passed,
/// discharged and lost.
fn holdup_change(s: &Sums) -> [f64; 2] {
    [s[2] - s[5] - (s[3] - s[4]) - s[7], s[1] - s[6] - s[4] - s[8]]
}

fn ratio(a: f64, b: f64) -> Option<f64> {
    (b > 0.0).then_some(a / b)
}

/// f: the feed's mass fraction coarser than the cut.
fn feed_coarse_fraction(s: &Sums) -> Option<f64> {
    ratio(s[1], s[0])
}

/// c: the oversize's mass fraction coarser than the cut.
fn oversize_coarse_fraction(s: &Sums) -> Option<f64> {
    ratio(s[4], s[3])
}

/// Equation 1, E = (c - f) / (c (1 - f)).
fn equation_1(s: &Sums) -> Option<f64> {
    let (f, c) = (feed_coarse_fraction(s)?, oversize_coarse_fraction(s)?);
    Some((c - f) / (c * (1.0 - f))).filter(|e| e.is_finite())
}

fn undersize_recovery(s: &Sums) -> Option<f64> {
    ratio(s[5], s[2])
}

pub fn run(ctx: &Ctx, events: &str, w: Window, cut_size_mm: f64, cut_source: &str) -> PolarsResult<StepResult> {
    let ev = super::fates::window_sums(ctx, events, &w)?;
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
    // The window's sums per batch (a batch without events sums to 0), for the jackknife.
    let sums: Vec<Sums> = {
        let cols: Vec<Vec<Option<f64>>> =
            SUM_COLUMNS.iter().map(|name| f64_values(&batches, name)).collect::<PolarsResult<_>>()?;
        (0..batches.height()).map(|i| std::array::from_fn(|k| cols[k][i].unwrap_or(0.0))).collect()
    };
    let (f_of, c_of, e_of, r_of) = (feed_coarse_fraction, oversize_coarse_fraction, equation_1, undersize_recovery);
    let se = |theta: &dyn Fn(&Sums) -> Option<f64>| buffered_jackknife_se(&sums, holdup_change, theta);
    let f_se = se(&f_of);
    let c_se = se(&c_of);
    let e_se = se(&e_of);
    let r_se = se(&r_of);
    let d_se = se(&|s| Some(e_of(s)? - r_of(s)?));
    let under_b: Vec<f64> = sums.iter().map(|s| s[5] + s[6]).collect();
    let changes: Vec<[f64; 2]> = sums.iter().map(holdup_change).collect();
    let under_se = buffered_sum_variance(&under_b, &changes).map(f64::sqrt).or_else(|| batch_sum_se(&under_b));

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
        "efficiency_se" => [e.and(e_se)],
        "undersize_recovery" => [r],
        "undersize_recovery_se" => [r.and(r_se)],
        "difference" => [e.zip(r).map(|(a, b)| a - b)],
        "difference_se" => [e.and(r).and(d_se)],
        "undersize_mass_kg" => [value("undersize_mass_kg")?.unwrap_or(0.0)],
        "undersize_mass_kg_se" => [under_se],
        "undersize_coarse_mass_kg" => [value("undersize_coarse_mass_kg")?.unwrap_or(0.0)],
        "oversize_mass_kg" => [value("oversize_mass_kg")?.unwrap_or(0.0)],
        "fed_mass_kg" => [value("fed_mass_kg")?.unwrap_or(0.0)],
        "fed_fine_mass_kg" => [value("fed_fine_mass_kg")?.unwrap_or(0.0)],
        "passed_fine_mass_kg" => [value("passed_fine_mass_kg")?.unwrap_or(0.0)],
        "batches_used" => [sums.len() as u32],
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

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// The sums of one synthetic stationary window of `b` batches (and one batch of warm-up
    /// before it): per batch, 400 chances of a 1 g fine particle (p 0.5) and 8 of a coarse one
    /// (p 0.4: about three a batch, of exponential mass with mean 20 g, so the oversize's coarse
    /// fraction moves a lot from batch to batch); a fine particle passes with probability 0.7
    /// and is discharged otherwise, a coarse one is discharged; each leaves in the batch it was
    /// fed in or in the next, with equal chance. Nothing coarse passes: E = R_u = 0.7 in the
    /// long run.
    fn window(rng: &mut ChaCha8Rng, b: usize, straddle: f64) -> Vec<Sums> {
        let mut sums = vec![[0.0; 9]; b + 2];
        for fed_in in 0..=b {
            let exit = |rng: &mut ChaCha8Rng| fed_in + usize::from(rng.random::<f64>() < straddle);
            for _ in 0..400 {
                if rng.random::<f64>() < 0.5 {
                    let out = exit(rng);
                    let passes = rng.random::<f64>() < 0.7;
                    sums[fed_in][0] += 1e-3;
                    sums[fed_in][2] += 1e-3;
                    if passes {
                        sums[out][5] += 1e-3;
                    } else {
                        sums[out][3] += 1e-3;
                    }
                }
            }
            for _ in 0..8 {
                if rng.random::<f64>() < 0.4 {
                    let m = -(1.0 - rng.random::<f64>()).ln() * 20e-3;
                    let out = exit(rng);
                    sums[fed_in][0] += m;
                    sums[fed_in][1] += m;
                    sums[out][3] += m;
                    sums[out][4] += m;
                }
            }
        }
        sums[1..=b].to_vec()
    }

    /// Over `trials` windows of `b` batches: the coverage of the jackknife's 95 % interval of E
    /// (Student t, B - 1 degrees of freedom), and the mean jackknife se of E, the mean batch-means
    /// se of E and the mean jackknife se of R_u, each over the spread of its estimate.
    fn experiment(straddle: f64, trials: usize, b: usize, t_975: f64) -> [f64; 4] {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut covered, mut es, mut rs, mut jk, mut old, mut rjk) =
            (0, Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..trials {
            let batches = window(&mut rng, b, straddle);
            let mut total = [0.0; 9];
            for s in &batches {
                for k in 0..9 {
                    total[k] += s[k];
                }
            }
            let e = equation_1(&total).unwrap();
            let se = super::super::output_analysis::jackknife_se(&batches, equation_1).unwrap();
            covered += usize::from((e - 0.7).abs() <= t_975 * se);
            es.push(e);
            jk.push(se);
            rs.push(undersize_recovery(&total).unwrap());
            rjk.push(super::super::output_analysis::jackknife_se(&batches, undersize_recovery).unwrap());
            let per_batch: Vec<f64> = batches.iter().filter_map(equation_1).collect();
            old.push(super::super::batch_se(&per_batch).unwrap());
        }
        let spread = |v: &[f64]| super::super::mean_sd(v).1.unwrap();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        [covered as f64 / trials as f64, mean(&jk) / spread(&es), mean(&old) / spread(&es), mean(&rjk) / spread(&rs)]
    }

    /// The jackknife against the truth on 2,000 synthetic windows of 10 batches with a known
    /// E = 0.7 (the binomial spread of a 95 % coverage over 2,000 trials is 0.5 %).
    /// - Batches that hold their particles from feed to exit (no particle straddles two): the
    ///   jackknife's 95 % interval (Student t, 9 degrees of freedom) covers E 93 to 97 % of the
    ///   time, and its standard error is within 15 % of the spread of E over the windows.
    /// - Particles straddling batches (5 % and 20 % of them leave in the next batch): the window's
    ///   E stays close to the balanced value while a left-out batch unbalances the rest, so the
    ///   jackknife overstates the spread (it is conservative), by less than 2x and 3x; the mean
    ///   of per-batch E that it replaces overstates it at least three times as much again.
    #[test]
    fn the_jackknife_of_equation_1_against_the_truth() {
        let [coverage, jk, _, r_jk] = experiment(0.0, 2000, 10, 2.262);
        assert!((0.93..=0.97).contains(&coverage), "coverage {coverage}");
        assert!((0.85..=1.15).contains(&jk), "jackknife se / spread of E: {jk}");
        assert!((0.85..=1.15).contains(&r_jk), "jackknife se / spread of R_u: {r_jk}");
        for (straddle, most) in [(0.05, 2.0), (0.2, 3.0)] {
            let [coverage, jk, old, _] = experiment(straddle, 2000, 10, 2.262);
            assert!(coverage >= 0.95 && (1.0..most).contains(&jk), "straddle {straddle}: coverage {coverage}, {jk}");
            assert!(old > 3.0 * jk, "straddle {straddle}: per-batch means {old}, jackknife {jk}");
        }
    }

    /// A screen as the feeder makes it: exact in mass over time, each batch (of unit length) fed
    /// 200 fine particles of 1 g and 3 coarse ones of 20 g at even times; a fine particle stays
    /// an exponential time of mean `tau` batches and passes with probability 0.7, else is
    /// discharged; a coarse one stays `1.5 tau` on average and is discharged. E = R_u = 0.7 in
    /// the long run. The window of `b` batches follows 12 tau of warm-up.
    fn buffered_window(rng: &mut ChaCha8Rng, b: usize, tau: f64) -> Vec<Sums> {
        let warm = (12.0 * tau).ceil() as usize;
        let mut sums = vec![[0.0; 9]; b];
        let mut add = |t: f64, k: usize, m: f64| {
            let j = t.floor() as isize - warm as isize;
            if (0..b as isize).contains(&j) {
                sums[j as usize][k] += m;
            }
        };
        for batch in 0..warm + b {
            for i in 0..200 {
                let fed = batch as f64 + (i as f64 + 0.5) / 200.0;
                let out = fed - tau * (1.0 - rng.random::<f64>()).ln();
                add(fed, 0, 1e-3);
                add(fed, 2, 1e-3);
                if rng.random::<f64>() < 0.7 {
                    add(out, 5, 1e-3);
                } else {
                    add(out, 3, 1e-3);
                }
            }
            for i in 0..3 {
                let fed = batch as f64 + (i as f64 + 0.5) / 3.0;
                let out = fed - 1.5 * tau * (1.0 - rng.random::<f64>()).ln();
                add(fed, 0, 20e-3);
                add(fed, 1, 20e-3);
                add(out, 3, 20e-3);
                add(out, 4, 20e-3);
            }
        }
        sums
    }

    /// The hold-up correction against the truth on 2,000 synthetic windows of the buffered
    /// screen above, 10 batches, particles staying 0.5 and 2 batches on average (batches shorter
    /// than the residence time, as on the smoke run). The 95 % interval (Student t, 9 degrees of
    /// freedom, as for the jackknife) covers 0.7 93 to 98 % of the time (measured: E 97.4 and
    /// 96.3 %, R_u 95.2 and 95.0 %; E, a ratio of a few coarse particles, is skewed and its
    /// interval a little conservative), and the mean se is within 20 % of the spread of the
    /// estimates over the windows (measured 0.84 to 0.98). The bare jackknife overstates the
    /// spread of E 2.4x and 1.7x.
    #[test]
    fn the_hold_up_correction_against_the_truth() {
        for tau in [0.5, 2.0] {
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            let (mut covered, mut values, mut errors, mut bare) =
                ([0usize; 2], [vec![], vec![]], [vec![], vec![]], vec![]);
            let trials = 2000;
            for _ in 0..trials {
                let batches = buffered_window(&mut rng, 10, tau);
                let mut total = [0.0; 9];
                for s in &batches {
                    for k in 0..9 {
                        total[k] += s[k];
                    }
                }
                for (i, theta) in [equation_1 as fn(&Sums) -> Option<f64>, undersize_recovery].iter().enumerate() {
                    let value = theta(&total).unwrap();
                    let se = buffered_jackknife_se(&batches, holdup_change, theta).unwrap();
                    covered[i] += usize::from((value - 0.7).abs() <= 2.262 * se);
                    values[i].push(value);
                    errors[i].push(se);
                }
                bare.push(super::super::output_analysis::jackknife_se(&batches, equation_1).unwrap());
            }
            let spread = |v: &[f64]| super::super::mean_sd(v).1.unwrap();
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            for (i, name) in ["E", "R_u"].iter().enumerate() {
                let coverage = covered[i] as f64 / trials as f64;
                let ratio = mean(&errors[i]) / spread(&values[i]);
                assert!((0.93..=0.98).contains(&coverage), "tau {tau}, {name}: coverage {coverage}");
                assert!((0.8..=1.2).contains(&ratio), "tau {tau}, {name}: se / spread {ratio}");
            }
            let bare = mean(&bare) / spread(&values[0]);
            assert!(bare > 1.5, "tau {tau}: the bare jackknife's se of E over its spread, {bare}");
        }
    }
}
