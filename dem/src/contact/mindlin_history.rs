//! Mindlin tangential spring with per-contact history, Coulomb truncation and damping only
//! while sticking: LIGGGHTS-PUBLIC `src/tangential_model_history.h` (docs/validation.md §1.4).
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

use super::lanes::{Real, V3};

/// Tangential force of one contact (or of a lane group); updates `shear` in place.
///
/// `fn_total` is the normal force including damping (its absolute value caps the friction),
/// `sqrtval = sqrt(R* δn)` and `gamma_n` come from the normal model. Returns `(Ft, k_t)`.
/// Branch-free (both regimes computed, then selected), so it runs on lanes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn mindlin_history<T: Real>(
    c: &super::Coeffs<T>,
    en: V3<T>,
    vtr: V3<T>,
    dt: T,
    fn_total: T,
    sqrtval: T,
    gamma_n: T,
    shear: &mut V3<T>,
) -> (V3<T>, T) {
    let mut s = *shear + vtr.scale(dt);
    s = s - en.scale(s.dot(en));
    let kt = c.g8 * sqrtval;
    let ft = s.scale(-kt);
    let ft_sq = ft.length_squared();
    let limit = c.mu * fn_total.abs();
    let slide = ft_sq.gt(limit * limit);
    // Sticking: spring plus tangential damping.
    let ft_stick = ft - vtr.scale(c.gt_over_gn * gamma_n);
    if !T::any(slide) {
        *shear = s;
        return (ft_stick, kt);
    }
    // Sliding: scale the spring force to the Coulomb limit and truncate the history
    // (ft_sq > limit² >= 0 there, so the division is safe where selected).
    // (s_slide = −ft_slide/k_t = s · limit/|Ft| exactly in real arithmetic: one division less)
    let scale = limit.div(ft_sq.sqrt());
    let ft_slide = ft.scale(scale);
    let s_slide = s.scale(scale);
    *shear = V3::select(slide, s_slide, s);
    (V3::select(slide, ft_slide, ft_stick), kt)
}
