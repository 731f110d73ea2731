//! Hertz normal force with the restitution-derived dashpot of LIGGGHTS-PUBLIC
//! `src/normal_model_hertz.h` (docs/validation.md §1.3):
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

use super::lanes::Real;

/// What the normal model hands on to the tangential and rolling models.
#[derive(Clone, Copy, Debug)]
pub struct NormalOut<T> {
    /// Total normal force F_n (elastic + damping, possibly clamped), along +en on particle i.
    pub fn_total: T,
    /// Elastic part k_n δn (used by CDT rolling friction).
    pub fn_elastic: T,
    /// sqrt(R* δn), reused by the tangential stiffness.
    pub sqrtval: T,
    /// Normal damping coefficient γ_n, from which γ_t = γ_n sqrt(4G*/Y*) follows.
    pub gamma_n: T,
}

/// Hertz normal force for overlap `delta` > 0 and normal relative velocity `vn`.
#[inline(always)]
pub fn hertz_normal<T: Real, const CLAMP: bool>(
    c: &super::Coeffs<T>,
    r_eff: T,
    m_eff: T,
    delta: T,
    vn: T,
) -> NormalOut<T> {
    let sqrtval = (r_eff * delta).sqrt();
    let fn_elastic = c.y43 * sqrtval * delta;
    let gamma_n = c.damp * (c.y2 * sqrtval * m_eff).sqrt();
    let mut fn_total = fn_elastic - gamma_n * vn;
    if CLAMP {
        fn_total = fn_total.max0();
    }
    NormalOut { fn_total, fn_elastic, sqrtval, gamma_n }
}
