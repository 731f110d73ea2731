//! Rolling resistance `epsd2` (elastic–plastic spring, no dashpot): LIGGGHTS-PUBLIC
//! `src/rolling_model_epsd2.h` (validation.md §1.6); model type "C" of Ai, Chen, Rotter & Ooi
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

use glam::DVec3;

/// Rolling torque M (to be subtracted from particle i, added to j); updates `hist`.
#[inline(always)]
pub fn epsd2_torque(
    mu_r: f64,
    kt: f64,
    r_roll: f64,
    fn_total: f64,
    omega_rel: DVec3,
    en: DVec3,
    dt: f64,
    hist: &mut DVec3,
) -> DVec3 {
    let wt = omega_rel - en * omega_rel.dot(en);
    let kr = kt * r_roll * r_roll;
    let mut m = *hist + wt * (kr * dt);
    let lim = mu_r * fn_total.abs() * r_roll;
    let m2 = m.length_squared();
    if m2 > lim * lim {
        m *= lim / m2.sqrt();
    }
    *hist = m;
    m
}
