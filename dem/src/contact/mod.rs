//! Contact law of LIGGGHTS `pair gran model hertz tangential history rolling_friction cdt|epsd2`
//! (docs/validation.md §1): one file per model, combined here into the pair and wall kernels.
//!
//! The kernels are generic over what a scene needs (`FRIC`: tangential history; `ROLL`:
//! [`ROLL_NONE`], [`ROLL_CDT`], [`ROLL_EPSD2`]; `CLAMP`: `limitForce on`), so a scene without
//! friction or rolling resistance runs code that contains none (monomorphised, no runtime test
//! in the inner loop). Order inside a contact, as in LIGGGHTS: normal, tangential, rolling.
//!
//! Conventions (§1.1): `en` points from j to i (for a wall: from the wall into the particle),
//! overlap `δ > 0`, lever arms `cri = R_i − δ/2`, `crj = R_j − δ/2`, relative contact-point
//! velocity `vtr = vt + en × (cri ω_i + crj ω_j)`. Pair forces: `F_i = F_n en + Ft`,
//! `F_j = −F_i`; torques `T_i = −cri (en × Ft) − M`, `T_j = −crj (en × Ft) + M`.

pub mod hertz;
pub mod lanes;
pub mod material;
pub mod mindlin_history;
pub(crate) mod pair_pass;
pub mod rolling_cdt;
pub mod rolling_epsd2;
pub mod timestep;

use glam::DVec3;

use lanes::{Real, V3};

pub use material::{Interaction, Material, MaterialTable, PairCoeffs};

/// Rolling resistance model (LIGGGHTS `rolling_friction`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RollingModel {
    /// `rolling_friction off`.
    #[default]
    None,
    /// `rolling_friction cdt` (constant directional torque, [`rolling_cdt`]).
    Cdt,
    /// `rolling_friction epsd2` (elastic-plastic spring, [`rolling_epsd2`]).
    Epsd2,
}

/// `ROLL` parameter of the kernels: no rolling resistance.
pub const ROLL_NONE: u8 = 0;
/// `ROLL` parameter of the kernels: CDT.
pub const ROLL_CDT: u8 = 1;
/// `ROLL` parameter of the kernels: EPSD2.
pub const ROLL_EPSD2: u8 = 2;

/// Choice of contact model options for a world.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactModel {
    /// Rolling resistance model.
    pub rolling: RollingModel,
    /// `limitForce on`: clamp F_n >= 0 (LIGGGHTS default is off).
    pub limit_force: bool,
}

/// The constants of [`PairCoeffs`] the kernels use, as lanes.
#[derive(Clone, Copy, Debug)]
pub struct Coeffs<T> {
    /// 4/3 Y*.
    pub y43: T,
    /// 2 Y*.
    pub y2: T,
    /// 8 G*.
    pub g8: T,
    /// −2 sqrt(5/6) β.
    pub damp: T,
    /// γ_t / γ_n.
    pub gt_over_gn: T,
    /// μ.
    pub mu: T,
    /// μr.
    pub mu_r: T,
}

impl Coeffs<f64> {
    /// One pair's constants.
    #[inline(always)]
    pub fn of(c: &PairCoeffs) -> Self {
        Coeffs { y43: c.y43, y2: c.y2, g8: c.g8, damp: c.damp, gt_over_gn: c.gt_over_gn, mu: c.mu, mu_r: c.mu_r }
    }
}

/// Forces and torques of one pair contact (or lane group).
#[derive(Clone, Copy, Debug)]
pub struct PairForce<T> {
    /// Force on i (j receives −force).
    pub force: V3<T>,
    /// Torque on i.
    pub torque_i: V3<T>,
    /// Torque on j.
    pub torque_j: V3<T>,
}

/// Particle–particle contact.
///
/// `en` unit normal j→i, `delta > 0` overlap, `vr = v_i − v_j`, `w_i, w_j` angular velocities.
/// `shear` and `roll` are the contact's history (ignored unless `FRIC` / `ROLL == ROLL_EPSD2`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pair_contact<T: Real, const FRIC: bool, const ROLL: u8, const CLAMP: bool>(
    c: &Coeffs<T>,
    en: V3<T>,
    delta: T,
    r_i: T,
    r_j: T,
    r_eff: T,
    m_eff: T,
    vr: V3<T>,
    w_i: V3<T>,
    w_j: V3<T>,
    dt: T,
    shear: &mut V3<T>,
    roll: &mut V3<T>,
) -> PairForce<T> {
    let vn = vr.dot(en);
    let nrm = hertz::hertz_normal::<T, CLAMP>(c, r_eff, m_eff, delta, vn);
    let mut force = en.scale(nrm.fn_total);
    let mut torque_i = V3::zero();
    let mut torque_j = V3::zero();
    let mut kt = T::splat(0.0);
    if FRIC {
        let half = T::splat(0.5);
        let cri = r_i - half * delta;
        let crj = r_j - half * delta;
        let vt = vr - en.scale(vn);
        let vtr = vt + en.cross(w_i.scale(cri) + w_j.scale(crj));
        let (ft, k) = mindlin_history::mindlin_history(c, en, vtr, dt, nrm.fn_total, nrm.sqrtval, nrm.gamma_n, shear);
        kt = k;
        force = force + ft;
        let tor = en.cross(ft);
        torque_i = tor.scale(-cri);
        torque_j = tor.scale(-crj);
    }
    if ROLL == ROLL_CDT {
        let m = rolling_cdt::cdt_torque(c.mu_r, nrm.fn_elastic, r_eff, w_i - w_j, en);
        torque_i = torque_i - m;
        torque_j = torque_j + m;
    } else if ROLL == ROLL_EPSD2 {
        if !FRIC {
            kt = c.g8 * nrm.sqrtval;
        }
        let m = rolling_epsd2::epsd2_torque(c.mu_r, kt, r_eff, nrm.fn_total, w_i - w_j, en, dt, roll);
        torque_i = torque_i - m;
        torque_j = torque_j + m;
    }
    PairForce { force, torque_i, torque_j }
}

/// Particle–wall contact: `n` unit normal from the wall into the particle, `delta > 0`,
/// `vr = v − v_wall(contact point)`, `w` the particle's angular velocity, `mass` its (body)
/// mass (m* = m, R* = R). Returns (force, torque) on the particle.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn wall_contact<const FRIC: bool, const ROLL: u8, const CLAMP: bool>(
    c: &PairCoeffs,
    n: DVec3,
    delta: f64,
    radius: f64,
    mass: f64,
    vr: DVec3,
    w: DVec3,
    dt: f64,
    shear: &mut DVec3,
    roll: &mut DVec3,
) -> (DVec3, DVec3) {
    let (mut sh, mut ro) = (V3::from_d(*shear), V3::from_d(*roll));
    let (f, t) = wall_contact_lanes::<f64, FRIC, ROLL, CLAMP>(
        &Coeffs::of(c),
        V3::from_d(n),
        delta,
        radius,
        mass,
        V3::from_d(vr),
        V3::from_d(w),
        dt,
        &mut sh,
        &mut ro,
    );
    *shear = sh.to_d();
    *roll = ro.to_d();
    (f.to_d(), t.to_d())
}

/// [`wall_contact`] on lanes (one contact or four).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn wall_contact_lanes<T: Real, const FRIC: bool, const ROLL: u8, const CLAMP: bool>(
    c: &Coeffs<T>,
    n: V3<T>,
    delta: T,
    radius: T,
    mass: T,
    vr: V3<T>,
    w: V3<T>,
    dt: T,
    shear: &mut V3<T>,
    roll: &mut V3<T>,
) -> (V3<T>, V3<T>) {
    let vn = vr.dot(n);
    let nrm = hertz::hertz_normal::<T, CLAMP>(c, radius, mass, delta, vn);
    let mut force = n.scale(nrm.fn_total);
    let mut torque = V3::zero();
    let cr = radius - T::splat(0.5) * delta;
    let mut kt = T::splat(0.0);
    if FRIC {
        let vt = vr - n.scale(vn);
        let vtr = vt + n.cross(w.scale(cr));
        let (ft, k) = mindlin_history::mindlin_history(c, n, vtr, dt, nrm.fn_total, nrm.sqrtval, nrm.gamma_n, shear);
        kt = k;
        force = force + ft;
        torque = n.cross(ft).scale(-cr);
    }
    if ROLL == ROLL_CDT {
        torque = torque - rolling_cdt::cdt_torque(c.mu_r, nrm.fn_elastic, cr, w, n);
    } else if ROLL == ROLL_EPSD2 {
        if !FRIC {
            kt = c.g8 * nrm.sqrtval;
        }
        let r = radius - delta;
        let wr = w.scale(cr.div(r));
        torque = torque - rolling_epsd2::epsd2_torque(c.mu_r, kt, radius, nrm.fn_total, wr, n, dt, roll);
    }
    (force, torque)
}
