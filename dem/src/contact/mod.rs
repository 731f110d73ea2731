//! Contact law of LIGGGHTS `pair gran model hertz tangential history rolling_friction cdt|epsd2`
//! (validation.md §1): one file per model, combined here into the pair and wall kernels.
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
pub mod material;
pub mod mindlin_history;
pub mod rolling_cdt;
pub mod rolling_epsd2;
pub mod timestep;

use glam::DVec3;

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

/// Forces and torques of one pair contact.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairForce {
    /// Force on i (j receives −force).
    pub force: DVec3,
    /// Torque on i.
    pub torque_i: DVec3,
    /// Torque on j.
    pub torque_j: DVec3,
}

/// Particle–particle contact.
///
/// `en` unit normal j→i, `delta > 0` overlap, `vr = v_i − v_j`, `w_i, w_j` angular velocities.
/// `shear` and `roll` are the contact's history (ignored unless `FRIC` / `ROLL == ROLL_EPSD2`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pair_contact<const FRIC: bool, const ROLL: u8, const CLAMP: bool>(
    c: &PairCoeffs,
    en: DVec3,
    delta: f64,
    r_i: f64,
    r_j: f64,
    r_eff: f64,
    m_eff: f64,
    vr: DVec3,
    w_i: DVec3,
    w_j: DVec3,
    dt: f64,
    shear: &mut DVec3,
    roll: &mut DVec3,
) -> PairForce {
    let vn = vr.dot(en);
    let nrm = hertz::hertz_normal::<CLAMP>(c, r_eff, m_eff, delta, vn);
    let mut force = en * nrm.fn_total;
    let mut torque_i = DVec3::ZERO;
    let mut torque_j = DVec3::ZERO;
    let mut kt = 0.0;
    if FRIC {
        let cri = r_i - 0.5 * delta;
        let crj = r_j - 0.5 * delta;
        let vt = vr - en * vn;
        let vtr = vt + en.cross(w_i * cri + w_j * crj);
        let (ft, k) = mindlin_history::mindlin_history(
            c, en, vtr, dt, nrm.fn_total, nrm.sqrtval, nrm.gamma_n, shear,
        );
        kt = k;
        force += ft;
        let tor = en.cross(ft);
        torque_i = tor * -cri;
        torque_j = tor * -crj;
    }
    if ROLL == ROLL_CDT {
        let m = rolling_cdt::cdt_torque(c.mu_r, nrm.fn_elastic, r_eff, w_i - w_j, en);
        torque_i -= m;
        torque_j += m;
    } else if ROLL == ROLL_EPSD2 {
        if !FRIC {
            kt = c.g8 * nrm.sqrtval;
        }
        let m = rolling_epsd2::epsd2_torque(
            c.mu_r, kt, r_eff, nrm.fn_total, w_i - w_j, en, dt, roll,
        );
        torque_i -= m;
        torque_j += m;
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
    let vn = vr.dot(n);
    let nrm = hertz::hertz_normal::<CLAMP>(c, radius, mass, delta, vn);
    let mut force = n * nrm.fn_total;
    let mut torque = DVec3::ZERO;
    let cr = radius - 0.5 * delta;
    let mut kt = 0.0;
    if FRIC {
        let vt = vr - n * vn;
        let vtr = vt + n.cross(w * cr);
        let (ft, k) = mindlin_history::mindlin_history(
            c, n, vtr, dt, nrm.fn_total, nrm.sqrtval, nrm.gamma_n, shear,
        );
        kt = k;
        force += ft;
        torque = n.cross(ft) * -cr;
    }
    if ROLL == ROLL_CDT {
        torque -= rolling_cdt::cdt_torque(c.mu_r, nrm.fn_elastic, cr, w, n);
    } else if ROLL == ROLL_EPSD2 {
        if !FRIC {
            kt = c.g8 * nrm.sqrtval;
        }
        let r = radius - delta;
        let wr = w * (cr / r);
        torque -= rolling_epsd2::epsd2_torque(c.mu_r, kt, radius, nrm.fn_total, wr, n, dt, roll);
    }
    (force, torque)
}
