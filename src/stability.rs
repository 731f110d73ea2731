//! Time-step stability: the Rayleigh time and the Hertz contact duration.
//!
//! Rayleigh time (LIGGGHTS `fix check/timestep/gran`): T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
//! Hertz contact of an elastic impact at approach speed v (Johnson 1985, section 11.4):
//! delta_max = (15 m* v^2 / (16 Y* sqrt(R*)))^(2/5), t_c = 2.868 (m*^2 / (R* Y*^2 v))^(1/5),
//! F_max = 4/3 Y* sqrt(R*) delta_max^(3/2). validation.md section 3.1.

/// Rayleigh wave time of a sphere of radius `radius_m`.
pub fn rayleigh_time_s(radius_m: f64, density_kg_m3: f64, shear_modulus_pa: f64, poisson_ratio: f64) -> f64 {
    std::f64::consts::PI * radius_m * (density_kg_m3 / shear_modulus_pa).sqrt() / (0.1631 * poisson_ratio + 0.8766)
}

/// Elastic Hertz impact: maximum overlap, contact duration and peak force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzImpact {
    pub max_overlap_m: f64,
    pub duration_s: f64,
    pub max_force_n: f64,
}

/// The elastic Hertz impact of two bodies with effective mass `m*`, radius `R*` and modulus `Y*`
/// approaching at `speed_m_s`.
pub fn hertz_impact(
    effective_mass_kg: f64,
    effective_radius_m: f64,
    effective_youngs_pa: f64,
    speed_m_s: f64,
) -> HertzImpact {
    let (m, r, y, v) = (effective_mass_kg, effective_radius_m, effective_youngs_pa, speed_m_s);
    let max_overlap_m = (15.0 * m * v * v / (16.0 * y * r.sqrt())).powf(0.4);
    let duration_s = 2.868 * (m * m / (r * y * y * v)).powf(0.2);
    let max_force_n = 4.0 / 3.0 * y * r.sqrt() * max_overlap_m.powf(1.5);
    HertzImpact { max_overlap_m, duration_s, max_force_n }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// validation.md 1.8 and 6 T1: the study's material, R = 1.4 mm.
    #[test]
    fn study_rayleigh_time_and_contact_time() {
        let g = 5e7 / (2.0 * 1.45);
        let t_r = rayleigh_time_s(1.4e-3, 2700.0, g, 0.45);
        assert!((t_r / 5.79e-5 - 1.0).abs() < 0.002, "{t_r}");
        // two equal spheres: m* = m/2, R* = R/2; Y* = 3.1348e7; 1 m/s gives 147 us, 3.6 % overlap
        let m = 2700.0 * 4.0 / 3.0 * std::f64::consts::PI * 1.4e-3_f64.powi(3);
        let impact = hertz_impact(m / 2.0, 0.7e-3, 3.134796e7, 1.0);
        assert!((impact.duration_s / 147e-6 - 1.0).abs() < 0.005, "{:?}", impact);
        assert!((impact.max_overlap_m / 1.4e-3 / 0.036 - 1.0).abs() < 0.02, "{:?}", impact);
        assert!((impact.max_force_n / 0.39 - 1.0).abs() < 0.02, "{:?}", impact);
    }
}
