//! Time-step criteria (docs/validation.md §3.1).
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

/// Time-step figures of a set of materials and sizes (for a `check` command: flag
/// `dt > f · min(T_R, t_c / N)` before running, docs/validation.md §3 and §6 T3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stability {
    /// Smallest Rayleigh time over the materials at the smallest radius, s.
    pub rayleigh_time: f64,
    /// Shortest elastic Hertz contact time (pairs of the smallest spheres of each material pair,
    /// and those spheres on each wall material) at relative speed `v_max`, s.
    pub contact_time: f64,
    /// `dt / rayleigh_time`.
    pub dt_over_rayleigh: f64,
    /// Steps per shortest contact, `contact_time / dt`.
    pub steps_per_contact: f64,
}

/// Stability figures for time step `dt`, smallest particle radius `r_min`, largest relative
/// speed `v_max`, over all particle materials `particle_materials` of `table` (every material of
/// the table is considered as a possible wall).
pub fn stability(
    table: &super::MaterialTable,
    particle_materials: &[u16],
    r_min: f64,
    v_max: f64,
    dt: f64,
) -> Stability {
    let mut tr = f64::INFINITY;
    let mut tc = f64::INFINITY;
    for &a in particle_materials {
        let ma = table.material(a);
        tr = tr.min(rayleigh_time(ma, r_min));
        let m = ma.density * 4.0 / 3.0 * std::f64::consts::PI * r_min.powi(3);
        for b in 0..table.len() as u16 {
            let y = table.pair(a, b).y_eff;
            if particle_materials.contains(&b) {
                let mb = table.material(b).density * 4.0 / 3.0 * std::f64::consts::PI * r_min.powi(3);
                tc = tc.min(hertz_impact(y, r_min / 2.0, m * mb / (m + mb), v_max).contact_time);
            }
            tc = tc.min(hertz_impact(y, r_min, m, v_max).contact_time);
        }
    }
    Stability { rayleigh_time: tr, contact_time: tc, dt_over_rayleigh: dt / tr, steps_per_contact: tc / dt }
}
