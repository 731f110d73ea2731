//! Output analysis of a run's time series, as the simulation literature names it: where the
//! warm-up ends (MSER-5) and how large the error of a window's answer is (the jackknife over
//! batches, corrected for the hold-up on the deck).
//!
//! Why a correction: the feeder is exact in mass over time, so what leaves the deck in a batch
//! is what was fed minus what the hold-up gained. A batch that holds back a few coarse particles
//! gives them to the next one: batch outflows are negatively correlated, and the batch spread
//! counts the hold-up's fluctuation at every batch edge, while the window's total feels it only
//! at its two ends. On six replicate smoke runs this overstated the spread of E 2.3x and of the
//! undersize recovery 3.2x (docs/pipelines.md).

/// The fraction of its sampling error by which the chosen truncation's statistic may exceed the
/// minimum ([`mser_truncation`]).
pub const MSER_TOLERANCE: f64 = 0.25;

/// MSER truncation (White 1997; MSER-5 of White, Cobb & Spratt 2000 when each `z` is the mean
/// of 5 observations): the number d of leading values to discard that minimises the squared
/// standard error of the mean of the rest, sum_{j >= d} (z_j - mean)² / (m - d)². The search
/// runs over the first half (0 <= d <= m / 2, the rule of White et al.: the rest must hold most
/// of the data), and takes the earliest d whose statistic is within [`MSER_TOLERANCE`] of its
/// sampling error of the minimum (ours: the bare minimum truncates more than a bin too late on
/// one stream in five, this one on one in ten; see the tests).
/// A minimum at the last point of the search, still falling there, means the series is still
/// changing at half the run, and gives None, as do fewer than 4 values.
pub fn mser_truncation(z: &[f64]) -> Option<usize> {
    let m = z.len();
    if m < 4 {
        return None;
    }
    // Centred on the overall mean, so the sums of squares do not cancel on large values.
    let centre = z.iter().sum::<f64>() / m as f64;
    let scale = z.iter().map(|v| (v - centre).abs()).fold(0.0, f64::max);
    // Two passes per tail (m is a few hundred bins at most): a constant tail gives 0 exactly.
    let statistic: Vec<f64> = (0..m)
        .map(|d| {
            let tail = &z[d..];
            let n = tail.len() as f64;
            let mean = tail.iter().map(|v| v - centre).sum::<f64>() / n;
            tail.iter().map(|v| (v - centre - mean).powi(2)).sum::<f64>() / (n * n)
        })
        .collect();
    let half = m / 2;
    let least = statistic[..=half].iter().copied().fold(f64::INFINITY, f64::min);
    // Equal within rounding: a series constant after its transient has statistic 0 from there.
    let slack = (1e-12 * scale).powi(2);
    // The earliest d within a quarter of the statistic's sampling error of the minimum (relative
    // sd sqrt(2 / (m - d)) on a stationary tail): on a stationary tail the bare minimum wanders
    // bins into it whenever a value lies 1.4 sd out (module tests).
    let d = statistic[..=half]
        .iter()
        .enumerate()
        .position(|(d, s)| *s <= least * (1.0 + MSER_TOLERANCE * (2.0 / (m - d) as f64).sqrt()) + slack)?;
    // Still falling at the end of the search: the series has not settled by half the run.
    // (beyond rounding: a constant tail's statistic is 0 give or take 1e-30 everywhere)
    let falling = statistic[half] <= least + slack && statistic[half - 1] > least + slack;
    (!falling).then_some(d)
}

/// Variance of the window's total sum_b u_b of a batch series whose batches trade mass through a
/// buffer: u_b = a + beta . x_b + e_b, with x_b the K hold-up changes of batch b. The total is
/// n a + beta . (H_n - H_0) + sum e_b, so its variance is n s_e² (residuals of the least-squares
/// fit, n - K - 1 degrees of freedom) plus beta' 2 Cov(H) beta, the hold-up's fluctuation at the
/// window's two ends (taken as independent: the window lasts several residence times), with
/// Cov(H) the covariance of the hold-up path H_0 = 0, H_b = H_{b-1} + x_b over the batch edges.
/// A hold-up that does not change (whole particles per batch) drops out of the fit. None with
/// fewer than K + 3 batches.
pub fn buffered_sum_variance<const K: usize>(u: &[f64], x: &[[f64; K]]) -> Option<f64> {
    let n = u.len();
    if n < K + 3 || x.len() != n {
        return None;
    }
    // Centred columns; a regressor with no spread is left out.
    let mean = |v: &dyn Fn(usize) -> f64| (0..n).map(v).sum::<f64>() / n as f64;
    let u_mean = mean(&|i| u[i]);
    let mut y: Vec<f64> = u.iter().map(|v| v - u_mean).collect();
    let mut columns: Vec<(usize, Vec<f64>)> = Vec::new();
    for k in 0..K {
        let m = mean(&|i| x[i][k]);
        let c: Vec<f64> = x.iter().map(|r| r[k] - m).collect();
        let scale = x.iter().map(|r| r[k].abs()).fold(0.0, f64::max);
        if c.iter().map(|v| v * v).sum::<f64>().sqrt() > 1e-9 * scale.max(f64::MIN_POSITIVE) {
            columns.push((k, c));
        }
    }
    // Least squares by modified Gram-Schmidt: q_j orthonormal, y = sum_j g_j q_j + residual,
    // and beta from the triangular system R beta = g.
    let p = columns.len();
    let mut q: Vec<Vec<f64>> = columns.iter().map(|(_, c)| c.clone()).collect();
    let mut r = vec![vec![0.0; p]; p];
    for j in 0..p {
        for i in 0..j {
            let dot: f64 = q[i].iter().zip(&q[j]).map(|(a, b)| a * b).sum();
            r[i][j] = dot;
            let qi = q[i].clone();
            q[j].iter_mut().zip(&qi).for_each(|(a, b)| *a -= dot * b);
        }
        let norm = q[j].iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm <= 1e-12 * r.iter().take(j).map(|row| row[j].abs()).fold(norm, f64::max) {
            return None; // collinear hold-ups: the caller asks with fewer
        }
        r[j][j] = norm;
        q[j].iter_mut().for_each(|v| *v /= norm);
    }
    let mut g = vec![0.0; p];
    for j in 0..p {
        g[j] = q[j].iter().zip(&y).map(|(a, b)| a * b).sum();
        let qj = q[j].clone();
        y.iter_mut().zip(&qj).for_each(|(a, b)| *a -= g[j] * b);
    }
    let mut beta = vec![0.0; p];
    for j in (0..p).rev() {
        beta[j] = (g[j] - (j + 1..p).map(|l| r[j][l] * beta[l]).sum::<f64>()) / r[j][j];
    }
    let residual_variance = y.iter().map(|v| v * v).sum::<f64>() / (n - p - 1) as f64;
    // The hold-up path over the batch edges, and its covariance along the fitted direction.
    let mut path = vec![[0.0; K]];
    for row in x {
        let last = *path.last().expect("starts with H_0");
        path.push(std::array::from_fn(|k| last[k] + row[k]));
    }
    let along: Vec<f64> =
        path.iter().map(|h| columns.iter().zip(&beta).map(|((k, _), b)| b * h[*k]).sum::<f64>()).collect();
    let along_mean = along.iter().sum::<f64>() / along.len() as f64;
    let edge_variance = along.iter().map(|v| (v - along_mean).powi(2)).sum::<f64>() / (along.len() - 1) as f64;
    Some(n as f64 * residual_variance + 2.0 * edge_variance)
}

/// The delete-one-batch jackknife's pseudo-values (Quenouille, Tukey) of a ratio estimator
/// θ(sums) of the window's summed quantities, divided by B: p_i / B with p_i = B θ(S) - (B - 1)
/// θ(S - s_i), S the sums over all B batches. Their sum is the jackknife's estimate; a ratio
/// such as Equation 1 is estimated from the window's sums, not as the mean of B noisy per-batch
/// ratios. None with fewer than 2 batches or when θ is undefined for the window or without some
/// batch.
fn pseudo_values<const N: usize>(batches: &[[f64; N]], theta: impl Fn(&[f64; N]) -> Option<f64>) -> Option<Vec<f64>> {
    let b = batches.len();
    if b < 2 {
        return None;
    }
    let mut total = [0.0; N];
    for row in batches {
        for (t, x) in total.iter_mut().zip(row) {
            *t += x;
        }
    }
    let whole = theta(&total).filter(|v| v.is_finite())?;
    batches
        .iter()
        .map(|row| {
            let rest: [f64; N] = std::array::from_fn(|k| total[k] - row[k]);
            let left_out = theta(&rest).filter(|v| v.is_finite())?;
            Some((b as f64 * whole - (b as f64 - 1.0) * left_out) / b as f64)
        })
        .collect()
}

/// The bare delete-one-batch jackknife standard error: se² = B Σ (u_i - mean u)² / (B - 1),
/// u_i the pseudo-values over B (equal to (B - 1) / B Σ (θ_i - mean θ_i)²).
pub fn jackknife_se<const N: usize>(batches: &[[f64; N]], theta: impl Fn(&[f64; N]) -> Option<f64>) -> Option<f64> {
    pseudo_values(batches, theta).map(|u| plain_sum_variance(&u).sqrt())
}

/// B var(u) with the n - 1 divisor: the variance of the sum of B independent batch values.
fn plain_sum_variance(u: &[f64]) -> f64 {
    let b = u.len() as f64;
    let mean = u.iter().sum::<f64>() / b;
    u.iter().map(|p| (p - mean).powi(2)).sum::<f64>() * b / (b - 1.0)
}

/// Standard error of a ratio estimator θ(sums) of the window's summed quantities, by the
/// jackknife corrected for the hold-up: the pseudo-values over B are the batch series of
/// [`buffered_sum_variance`], with `holdup_change` giving each batch's K hold-up changes from its
/// sums. Without a buffer (the hold-up explains nothing) it is the bare jackknife, which it falls
/// back to when there are too few batches for the fit. None as [`pseudo_values`].
pub fn buffered_jackknife_se<const N: usize, const K: usize>(
    batches: &[[f64; N]],
    holdup_change: impl Fn(&[f64; N]) -> [f64; K],
    theta: impl Fn(&[f64; N]) -> Option<f64>,
) -> Option<f64> {
    let pseudo = pseudo_values(batches, theta)?;
    let x: Vec<[f64; K]> = batches.iter().map(&holdup_change).collect();
    let variance = buffered_sum_variance(&pseudo, &x).unwrap_or_else(|| plain_sum_variance(&pseudo));
    Some(variance.sqrt())
}

/// The batch count of a window from its data: one batch per half mean residence time on the
/// deck, between 8 and 30. Shorter batches would share most of their particles with the next
/// (a batch's outflow is then set by the hold-up at its edges, which the correction above
/// handles, but its rest by the fates of particles that straddle it); fewer than 8 leave the fit
/// too few degrees of freedom, more than 30 add little (Schmeiser 1982: 10 to 30 batches).
pub fn batch_count(window_s: f64, residence_s: f64) -> u32 {
    if !(window_s > 0.0 && residence_s > 0.0) {
        return 10;
    }
    ((2.0 * window_s / residence_s).floor() as u32).clamp(8, 30)
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    fn normal(rng: &mut ChaCha8Rng) -> f64 {
        // Box-Muller: enough for a test series.
        let (a, b): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }

    /// Streams that fill linearly from 0 to their mean 1 over `settled` bins (6 to 15 of 40),
    /// then stay there with noise of sd 0.02 on each bin mean (the last step of the ramp is at
    /// least three sd, so the ramp's end is sharp): over 2,000 streams MSER-5 puts the start
    /// within one bin of the ramp's end in at least 85 % (88.9 % measured; the bare minimum of
    /// the statistic, 80 %), more than one bin early in at most 0.5 % (it would admit the ramp),
    /// and finds no start in at most 2 % (0.8 %).
    #[test]
    fn mser_finds_the_end_of_a_known_transient() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut within_one, mut early, mut none) = (0, 0, 0);
        let trials = 2000;
        for trial in 0..trials {
            let settled = 6 + trial % 10;
            let z: Vec<f64> = (0..40).map(|j| (j as f64 / settled as f64).min(1.0) + 0.02 * normal(&mut rng)).collect();
            match mser_truncation(&z) {
                None => none += 1,
                Some(d) => {
                    within_one += usize::from(d.abs_diff(settled) <= 1);
                    early += usize::from(d + 1 < settled);
                }
            }
        }
        let share = |k: usize| k as f64 / trials as f64;
        assert!(share(within_one) >= 0.85, "within one bin: {}", share(within_one));
        assert!(share(early) <= 0.005, "early: {}", share(early));
        assert!(share(none) <= 0.02, "no start: {}", share(none));
    }

    /// A constant tail after a ramp: the truncation is the ramp's end exactly; a stream that
    /// never settles (a trend, or a ramp still going at half the run) has none.
    #[test]
    fn mser_on_a_ramp_and_on_a_stream_that_never_settles() {
        let ramp: Vec<f64> = (0..20).map(|j| (j as f64 / 5.0).min(1.0) * 0.38).collect();
        assert_eq!(mser_truncation(&ramp), Some(5));
        let trend: Vec<f64> = (0..20).map(|j| 0.1 * j as f64).collect();
        assert_eq!(mser_truncation(&trend), None);
        let late: Vec<f64> = (0..20).map(|j| (j as f64 / 14.0).min(1.0)).collect();
        assert_eq!(mser_truncation(&late), None);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let noisy_trend: Vec<f64> = (0..30).map(|j| 0.05 * j as f64 + 0.1 * normal(&mut rng)).collect();
        assert_eq!(mser_truncation(&noisy_trend), None);
        assert_eq!(mser_truncation(&[1.0, 2.0, 3.0]), None);
    }

    /// The fit by hand: u_b = 2 - 3 x_b + e_b with e = (+1, -1) alternating, x a known path.
    /// beta = -3 exactly when e is orthogonal to x; the variance is n s_e² + 9 * 2 var(H).
    #[test]
    fn the_buffered_variance_by_hand() {
        let x = [[1.0], [1.0], [-1.0], [-1.0], [1.0], [1.0], [-1.0], [-1.0]];
        let e = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0];
        let u: Vec<f64> = x.iter().zip(e).map(|(x, e)| 2.0 - 3.0 * x[0] + e).collect();
        // e is orthogonal to x and to 1: residuals = e, s_e² = 8 / (8 - 2) = 4 / 3.
        // H over the edges: 0 1 2 1 0 1 2 1 0, mean 8/9, var = sum (h - 8/9)² / 8.
        let h = [0.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0, 1.0, 0.0f64];
        let hm = h.iter().sum::<f64>() / 9.0;
        let var_h = h.iter().map(|v| (v - hm).powi(2)).sum::<f64>() / 8.0;
        let expected = 8.0 * 4.0 / 3.0 + 2.0 * 9.0 * var_h;
        let got = buffered_sum_variance(&u, &x).unwrap();
        assert!((got - expected).abs() < 1e-12 * expected, "{got} vs {expected}");
        // A hold-up that never changes is left out: the plain batch variance n var(u).
        let flat = [[0.5]; 8];
        let plain = 8.0 * u.iter().map(|v| (v - 2.0).powi(2)).sum::<f64>() / 7.0;
        let u_mean = u.iter().sum::<f64>() / 8.0;
        assert!((u_mean - 2.0).abs() < 1e-12);
        assert!((buffered_sum_variance(&u, &flat).unwrap() - plain).abs() < 1e-12 * plain);
        assert_eq!(buffered_sum_variance(&u[..3], &x[..3]), None);
    }

    #[test]
    fn batch_count_follows_the_residence_time() {
        assert_eq!(batch_count(3.25, 0.69), 9);
        assert_eq!(batch_count(1.0, 1.0), 8);
        assert_eq!(batch_count(100.0, 0.5), 30);
        assert_eq!(batch_count(2.0, 0.0), 10);
    }
}
