//! Materials and the per-pair table of derived contact constants.
//!
//! Mixing rules of LIGGGHTS-PUBLIC `src/global_properties.cpp` (`createYeff`, `createGeff`,
//! `createBetaEff`), docs/validation.md §1.2:
//!
//! ```text
//! Y* = 1 / ((1-ν_i²)/Y_i + (1-ν_j²)/Y_j)
//! G* = 1 / (2(2-ν_i)(1+ν_i)/Y_i + 2(2-ν_j)(1+ν_j)/Y_j)
//! β  = ln e / sqrt(ln² e + π²)
//! ```
//!
//! Walls are materials like any other: a wall made of material `w` touching a particle of
//! material `p` uses the pair entry `(p, w)`, with its own restitution and friction
//! coefficients. A rigid wall is a material with `youngs_modulus = f64::INFINITY`.
//! Everything the contact kernel needs is derived once, here, in [`PairCoeffs`].

/// Bulk properties of one material (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus Y, Pa (`f64::INFINITY` for a rigid wall).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν.
    pub poisson_ratio: f64,
    /// Density ρ, kg/m³ (used to derive particle masses).
    pub density: f64,
}

/// Coefficients of one pair of materials (symmetric).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interaction {
    /// Coefficient of restitution e, 0.05 < e <= 1 as LIGGGHTS requires.
    pub restitution: f64,
    /// Sliding (Coulomb) friction μ.
    pub friction: f64,
    /// Rolling friction μr (used by the CDT and EPSD2 models).
    pub rolling_friction: f64,
}

impl Default for Interaction {
    fn default() -> Self {
        Interaction { restitution: 1.0, friction: 0.0, rolling_friction: 0.0 }
    }
}

/// Constants of the contact law for one pair of materials, derived once.
///
/// With `sqrtval = sqrt(R* δ)` (docs/validation.md §1.3):
/// `k_n δ = y43 · sqrtval · δ`, `S_n = y2 · sqrtval`, `γ_n = damp · sqrt(S_n m*)`,
/// `k_t = g8 · sqrtval`, `γ_t = gt_over_gn · γ_n` (because `S_t/S_n = 4G*/Y*`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairCoeffs {
    /// Effective Young's modulus Y*.
    pub y_eff: f64,
    /// Effective shear modulus G*.
    pub g_eff: f64,
    /// β from the restitution (<= 0).
    pub beta: f64,
    /// 4/3 Y*.
    pub y43: f64,
    /// 2 Y*.
    pub y2: f64,
    /// 8 G*.
    pub g8: f64,
    /// −2 sqrt(5/6) β (>= 0).
    pub damp: f64,
    /// sqrt(S_t / S_n) = sqrt(4 G*/Y*): γ_t / γ_n.
    pub gt_over_gn: f64,
    /// Sliding friction μ.
    pub mu: f64,
    /// Rolling friction μr.
    pub mu_r: f64,
}

/// β of LIGGGHTS `createBetaEff`: `ln e / sqrt(ln² e + π²)`; 0 for e = 1.
pub fn beta_from_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let l = e.ln();
    l / (l * l + std::f64::consts::PI * std::f64::consts::PI).sqrt()
}

impl PairCoeffs {
    /// Derive the pair constants from two materials and their interaction.
    pub fn new(a: &Material, b: &Material, it: &Interaction) -> PairCoeffs {
        let comp = |m: &Material| (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
        let shear = |m: &Material| 2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus;
        let y_eff = 1.0 / (comp(a) + comp(b));
        let g_eff = 1.0 / (shear(a) + shear(b));
        let beta = beta_from_restitution(it.restitution);
        PairCoeffs {
            y_eff,
            g_eff,
            beta,
            y43: 4.0 / 3.0 * y_eff,
            y2: 2.0 * y_eff,
            g8: 8.0 * g_eff,
            damp: -2.0 * (5.0f64 / 6.0).sqrt() * beta,
            gt_over_gn: (4.0 * g_eff / y_eff).sqrt(),
            mu: it.friction,
            mu_r: it.rolling_friction,
        }
    }
}

/// Materials and the symmetric table of their pairwise interactions.
#[derive(Clone, Debug)]
pub struct MaterialTable {
    materials: Vec<Material>,
    interactions: Vec<Interaction>,
    coeffs: Vec<PairCoeffs>,
}

impl MaterialTable {
    /// A table of `materials`; every pair starts with [`Interaction::default`] (elastic, frictionless).
    pub fn new(materials: Vec<Material>) -> MaterialTable {
        assert!(!materials.is_empty(), "a material table needs at least one material");
        assert!(materials.len() <= u16::MAX as usize);
        for m in &materials {
            assert!(m.youngs_modulus > 0.0 && m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5 + 1e-12);
        }
        let n = materials.len();
        let mut t = MaterialTable {
            materials,
            interactions: vec![Interaction::default(); n * n],
            coeffs: vec![PairCoeffs::default(); n * n],
        };
        for i in 0..n {
            for j in 0..n {
                t.update(i, j);
            }
        }
        t
    }

    /// Set the interaction of materials `i` and `j` (both orders).
    pub fn set_interaction(&mut self, i: u16, j: u16, it: Interaction) -> &mut Self {
        assert!(it.restitution > 0.0 && it.restitution <= 1.0, "restitution must be in (0, 1]");
        assert!(it.friction >= 0.0 && it.rolling_friction >= 0.0);
        let n = self.materials.len();
        let (i, j) = (i as usize, j as usize);
        self.interactions[i * n + j] = it;
        self.interactions[j * n + i] = it;
        self.update(i, j);
        self.update(j, i);
        self
    }

    fn update(&mut self, i: usize, j: usize) {
        let n = self.materials.len();
        self.coeffs[i * n + j] = PairCoeffs::new(&self.materials[i], &self.materials[j], &self.interactions[i * n + j]);
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Always false (a table has at least one material).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Material `i`.
    pub fn material(&self, i: u16) -> &Material {
        &self.materials[i as usize]
    }

    /// Interaction of materials `i` and `j`.
    pub fn interaction(&self, i: u16, j: u16) -> &Interaction {
        &self.interactions[i as usize * self.materials.len() + j as usize]
    }

    /// Index of the pair `(i, j)` in [`Self::coeffs`].
    #[inline(always)]
    pub fn pair_index(&self, i: u16, j: u16) -> usize {
        i as usize * self.materials.len() + j as usize
    }

    /// Derived constants of the pair `(i, j)`.
    #[inline(always)]
    pub fn pair(&self, i: u16, j: u16) -> &PairCoeffs {
        &self.coeffs[self.pair_index(i, j)]
    }

    /// All derived constants, indexed by [`Self::pair_index`].
    pub fn coeffs(&self) -> &[PairCoeffs] {
        &self.coeffs
    }

    /// True if any pair has sliding friction.
    pub fn any_friction(&self) -> bool {
        self.interactions.iter().any(|i| i.friction > 0.0)
    }

    /// True if any pair has rolling friction.
    pub fn any_rolling_friction(&self) -> bool {
        self.interactions.iter().any(|i| i.rolling_friction > 0.0)
    }
}
