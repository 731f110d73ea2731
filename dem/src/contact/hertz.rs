//! Hertz normal force with the restitution-derived dashpot of LIGGGHTS-PUBLIC
//! `src/normal_model_hertz.h` (validation.md §1.3):
//!
//! ```text
//! sqrtval = sqrt(R* δn)
//! S_n = 2 Y* sqrtval                k_n = 4/3 Y* sqrtval      (secant stiffness)
//! γ_n = −2 sqrt(5/6) β sqrt(S_n m*)  (>= 0)
//! F_n = k_n δn − γ_n vn             (vn = vr·en, negative while approaching)
//! ```
//!
//! `limitForce off` (the LIGGGHTS default) lets F_n become negative at the end of a damped
//! contact; that attractive tail is what makes the measured restitution equal the input e
//! (§4.0). `CLAMP = true` is `limitForce on`: F_n = max(F_n, 0).

use super::material::PairCoeffs;

/// What the normal model hands on to the tangential and rolling models.
#[derive(Clone, Copy, Debug, Default)]
pub struct NormalOut {
    /// Total normal force F_n (elastic + damping, possibly clamped), along +en on particle i.
    pub fn_total: f64,
    /// Elastic part k_n δn (used by CDT rolling friction).
    pub fn_elastic: f64,
    /// sqrt(R* δn), reused by the tangential stiffness.
    pub sqrtval: f64,
    /// Normal damping coefficient γ_n, from which γ_t = γ_n sqrt(4G*/Y*) follows.
    pub gamma_n: f64,
}

/// Hertz normal force for overlap `delta` > 0 and normal relative velocity `vn`.
#[inline(always)]
pub fn hertz_normal<const CLAMP: bool>(
    c: &PairCoeffs,
    r_eff: f64,
    m_eff: f64,
    delta: f64,
    vn: f64,
) -> NormalOut {
    let sqrtval = (r_eff * delta).sqrt();
    let fn_elastic = c.y43 * sqrtval * delta;
    let gamma_n = c.damp * (c.y2 * sqrtval * m_eff).sqrt();
    let mut fn_total = fn_elastic - gamma_n * vn;
    if CLAMP {
        fn_total = fn_total.max(0.0);
    }
    NormalOut { fn_total, fn_elastic, sqrtval, gamma_n }
}
