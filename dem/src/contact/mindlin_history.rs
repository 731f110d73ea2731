//! Mindlin tangential spring with per-contact history, Coulomb truncation and damping only
//! while sticking: LIGGGHTS-PUBLIC `src/tangential_model_history.h` (validation.md §1.4).
//!
//! ```text
//! shear += vtr dt                      # vtr = relative tangential velocity of the contact points
//! shear -= (shear·en) en               # projection onto the current tangent plane (no rescaling)
//! k_t = 8 G* sqrt(R* δn)               # current δn (total form)
//! Ft  = −k_t shear
//! if |Ft| > μ |F_n|:  Ft *= μ|F_n| / |Ft|;  shear = −Ft / k_t      # sliding, no damping
//! else:               Ft −= γ_t vtr                                 # sticking
//! ```
//!
//! γ_t = −2 sqrt(5/6) β sqrt(S_t m*) = γ_n sqrt(S_t/S_n), with S_t = k_t.

use glam::DVec3;

use super::material::PairCoeffs;

/// Tangential force of one contact; updates `shear` in place.
///
/// `fn_total` is the normal force including damping (its absolute value caps the friction),
/// `sqrtval = sqrt(R* δn)` and `gamma_n` come from the normal model. Returns `(Ft, k_t)`.
#[inline(always)]
pub fn mindlin_history(
    c: &PairCoeffs,
    en: DVec3,
    vtr: DVec3,
    dt: f64,
    fn_total: f64,
    sqrtval: f64,
    gamma_n: f64,
    shear: &mut DVec3,
) -> (DVec3, f64) {
    let mut s = *shear + vtr * dt;
    s -= en * s.dot(en);
    let kt = c.g8 * sqrtval;
    let mut ft = s * -kt;
    let ft_sq = ft.length_squared();
    let limit = c.mu * fn_total.abs();
    if ft_sq > limit * limit {
        // Sliding: scale the spring force to the Coulomb limit and truncate the history.
        // ft_sq > limit² >= 0 so |Ft| > 0 and the division is safe.
        ft *= limit / ft_sq.sqrt();
        s = ft * (-1.0 / kt);
    } else {
        ft -= vtr * (c.gt_over_gn * gamma_n);
    }
    *shear = s;
    (ft, kt)
}
