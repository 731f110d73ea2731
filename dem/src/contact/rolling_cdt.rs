//! Rolling resistance `cdt` (constant directional torque): LIGGGHTS-PUBLIC
//! `src/rolling_model_cdt.h` (docs/validation.md §1.5); model type "A" of Ai, Chen, Rotter & Ooi
//! (2011) Powder Technol. 206:269.
//!
//! ```text
//! pair: M = μr (k_n δn) R*  ω_rel/|ω_rel|,  ω_rel = ω_i − ω_j
//! wall: M = μr (k_n δn) cr  ω_i/|ω_i|,      cr = R_i − δn/2
//! M −= (M·en) en                 # torsion part removed after scaling
//! T_i −= M ;  T_j += M
//! ```
//! The elastic normal force k_n δn (no damping) is used. The torque is discontinuous at
//! ω_rel = 0, so a sphere at rest chatters with |Δω| ~ μr F_n R dt / I per step.

use super::lanes::{Real, V3};

/// Rolling torque M (to be subtracted from particle i, added to j).
/// `arm` is R* for a pair and cr for a wall; `omega_rel` only gives the direction.
#[inline(always)]
pub fn cdt_torque<T: Real>(mu_r: T, fn_elastic: T, arm: T, omega_rel: V3<T>, en: V3<T>) -> V3<T> {
    let w2 = omega_rel.length_squared();
    let zero = T::splat(0.0);
    let f = T::select(w2.gt(zero), (mu_r * fn_elastic * arm).div(w2.sqrt()), zero);
    let m = omega_rel.scale(f);
    m - en.scale(m.dot(en))
}
