//! Time-step criteria (validation.md §3.1).
//!
//! * Rayleigh time (LIGGGHTS `fix check/timestep/gran`, [L] `src/fix_check_timestep_gran.cpp`):
//!   `T_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766)`, `G = E / (2(1+ν))`.
//! * Hertz elastic impact (Johnson 1985, *Contact Mechanics* §11.4), relative speed v:
//!   `δ_max = (15 m* v² / (16 Y* sqrt(R*)))^{2/5}`, `t_c = 2.868 (m*² / (R* Y*² v))^{1/5}`,
//!   `F_max = 4/3 Y* sqrt(R*) δ_max^{3/2}`.

use super::material::Material;

/// Rayleigh time of a sphere of radius `r`.
pub fn rayleigh_time(m: &Material, r: f64) -> f64 {
    let g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
    std::f64::consts::PI * r * (m.density / g).sqrt() / (0.1631 * m.poisson_ratio + 0.8766)
}

/// Closed-form elastic Hertz impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzImpact {
    /// Largest overlap, m.
    pub delta_max: f64,
    /// Contact duration, s.
    pub contact_time: f64,
    /// Largest normal force, N.
    pub force_max: f64,
}

/// Elastic Hertz impact of effective modulus `y_eff`, radius `r_eff`, mass `m_eff` at
/// relative normal speed `v`. The duration uses the exact constant
/// `2 ∫₀¹ dx / sqrt(1 − x^{5/2}) = (4/5) B(2/5, 1/2) = 2.943275` (δ_max / v units), of which 2.868 (m*²/(R* Y*² v))^{1/5} is
/// the usual rounding.
pub fn hertz_impact(y_eff: f64, r_eff: f64, m_eff: f64, v: f64) -> HertzImpact {
    let k = 4.0 / 3.0 * y_eff * r_eff.sqrt();
    let delta_max = (15.0 * m_eff * v * v / (16.0 * y_eff * r_eff.sqrt())).powf(0.4);
    HertzImpact { delta_max, contact_time: 2.943_275 * delta_max / v, force_max: k * delta_max.powf(1.5) }
}
