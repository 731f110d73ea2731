//! Rolling resistance `epsd2` (elastic–plastic spring, no dashpot): LIGGGHTS-PUBLIC
//! `src/rolling_model_epsd2.h` (docs/validation.md §1.6); model type "C" of Ai, Chen, Rotter & Ooi
//! (2011) Powder Technol. 206:269; Wensrich & Katterfeld (2012) Powder Technol. 217:409.
//!
//! ```text
//! ω_rel = ω_i − ω_j (pair) ;  ω_rel = cr ω_i / r (wall, r = centre-to-contact distance)
//! R_r   = R* (pair) ;  R_i (wall)
//! ω_t   = ω_rel − (ω_rel·en) en
//! k_r   = k_t R_r²                         # k_t = 8 G* sqrt(R* δn)
//! M     = M_hist + k_r ω_t dt
//! if |M| > μr |F_n| R_r:  M *= μr |F_n| R_r / |M|     # F_n includes damping
//! M_hist = M ;  T_i −= M ;  T_j += M
//! ```
//! The stored torque is not rotated with the contact frame (as in LIGGGHTS).

use super::lanes::{Real, V3};

/// Rolling torque M (to be subtracted from particle i, added to j); updates `hist`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn epsd2_torque<T: Real>(
    mu_r: T,
    kt: T,
    r_roll: T,
    fn_total: T,
    omega_rel: V3<T>,
    en: V3<T>,
    dt: T,
    hist: &mut V3<T>,
) -> V3<T> {
    let wt = omega_rel - en.scale(omega_rel.dot(en));
    let kr = kt * r_roll * r_roll;
    let m = *hist + wt.scale(kr * dt);
    let lim = mu_r * fn_total.abs() * r_roll;
    let m2 = m.length_squared();
    let over = m2.gt(lim * lim);
    let m = if T::any(over) { m.scale(T::select(over, lim.div(m2.sqrt()), T::splat(1.0))) } else { m };
    *hist = m;
    m
}
