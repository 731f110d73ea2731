//! Material mixing of the Hertz-Mindlin law, as LIGGGHTS `global_properties.cpp` defines it.
//!
//! Y* = 1 / ((1 - nu_i^2)/Y_i + (1 - nu_j^2)/Y_j),
//! G* = 1 / (2 (2 - nu_i)(1 + nu_i)/Y_i + 2 (2 - nu_j)(1 + nu_j)/Y_j),
//! beta = ln e / sqrt(ln^2 e + pi^2) (Di Renzo & Di Maio 2005; validation.md section 1.2).

/// Elastic constants of one material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
}

impl Elastic {
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Effective Young's modulus Y* of a contact.
pub fn effective_youngs_pa(a: Elastic, b: Elastic) -> f64 {
    1.0 / ((1.0 - a.poisson_ratio.powi(2)) / a.youngs_modulus_pa
        + (1.0 - b.poisson_ratio.powi(2)) / b.youngs_modulus_pa)
}

/// Effective shear modulus G* of a contact.
pub fn effective_shear_pa(a: Elastic, b: Elastic) -> f64 {
    let term = |m: Elastic| 2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus_pa;
    1.0 / (term(a) + term(b))
}

/// Damping parameter beta (negative for e < 1, zero for e = 1) from the restitution.
pub fn damping_beta(restitution: f64) -> f64 {
    if restitution >= 1.0 {
        return 0.0;
    }
    let ln_e = restitution.ln();
    ln_e / (ln_e * ln_e + std::f64::consts::PI.powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// validation.md 1.2 and 1.8: the study's material with itself.
    #[test]
    fn study_material_mixing() {
        let rock = Elastic { youngs_modulus_pa: 5e7, poisson_ratio: 0.45 };
        // Y* = 5e7 / (2 (1 - 0.45^2)) = 3.13480e7; G* = 5e7 / (4 * 1.55 * 1.45) = 5.56174e6
        assert!((effective_youngs_pa(rock, rock) / 3.134796e7 - 1.0).abs() < 1e-6);
        assert!((effective_shear_pa(rock, rock) / 5.561735e6 - 1.0).abs() < 1e-6);
        assert!((damping_beta(0.3) + 0.357857).abs() < 1e-6);
        assert_eq!(damping_beta(1.0), 0.0);
    }
}
