//! The wall pass: the contacts of the particles of one chunk with every wall, their forces and
//! torques, and the contact histories carried from one evaluation to the next.
//!
//! A chunk's histories are sorted by (wall, particle, feature) and so are its new contacts as
//! the pass finds them (walls in order, then particles, then features), so one merge walk finds
//! each contact's history.

use glam::DVec3;

use crate::contact::{self, MaterialTable, PairCoeffs};
use crate::wall::{Wall, WallContact, WallShape};

/// History and state of one particle–wall contact.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallState {
    /// Particle index.
    pub particle: u32,
    /// Wall index.
    pub wall: u32,
    /// Feature key.
    pub feature: u64,
    /// Tangential displacement.
    pub shear: DVec3,
    /// Rolling (EPSD2) torque.
    pub roll: DVec3,
    /// Overlap at the last evaluation.
    pub overlap: f64,
}

/// Per chunk of `PCHUNK` particles: the chunk's wall-contact history (sorted by wall, particle,
/// feature), scratch space, and the chunk's largest displacement since the last neighbour
/// build (written by the drift).
#[derive(Default)]
pub(crate) struct ChunkScratch {
    contacts: Vec<WallContact>,
    pub(crate) hist: Vec<WallState>,
    pub(crate) new_hist: Vec<WallState>,
    pub(crate) max_d2: f64,
}

/// What the wall pass reads: the walls (posed at the evaluation's time) and the particles.
pub(crate) struct WallPass<'a> {
    pub(crate) walls: &'a [Wall],
    pub(crate) materials: &'a MaterialTable,
    pub(crate) x: &'a [DVec3],
    pub(crate) radius: &'a [f64],
    pub(crate) mass: &'a [f64],
    pub(crate) material: &'a [u16],
    /// Per particle, the custom walls that may touch it ([`crate::World`]'s `wall_near`);
    /// empty: every particle is tested.
    pub(crate) near: &'a [u64],
    pub(crate) dt: f64,
}

impl WallPass<'_> {
    /// The wall contacts of the particles `base..base + force.len()` (the chunk whose scratch is
    /// `sc`; `vel`, `om` are theirs): forces and torques added, the new states in
    /// `sc.new_hist`. Per wall, then per particle: a plane is one dot product a particle.
    #[inline(always)]
    pub(crate) fn run_chunk<const F: bool, const R: u8, const C: bool>(
        &self,
        base: usize,
        force: &mut [DVec3],
        torque: &mut [DVec3],
        vel: &[DVec3],
        om: &[DVec3],
        sc: &mut ChunkScratch,
    ) {
        let ChunkScratch { contacts, hist, new_hist, .. } = sc;
        new_hist.clear();
        let mut cur = 0usize;
        let (x, rad, mat) = (self.x, self.radius, self.material);
        for (wi, wall) in self.walls.iter().enumerate() {
            let cf_base = self.materials.pair(mat[base], wall.material);
            for l in 0..force.len() {
                let i = base + l;
                let (xi, ri) = (x[i], rad[i]);
                let cf = if mat[i] == mat[base] { cf_base } else { self.materials.pair(mat[i], wall.material) };
                let key = (wi as u32, i as u32);
                if let WallShape::Plane(pl) = &wall.shape {
                    // inline fast path: same arithmetic as Plane::contacts
                    let d = (xi - wall.displacement - pl.origin).dot(pl.normal);
                    if d < ri {
                        let ct = WallContact {
                            feature: 0,
                            normal: pl.normal,
                            overlap: ri - d,
                            point: xi - pl.normal * d,
                            velocity: wall.velocity,
                        };
                        let (wf, wt) = self.contact::<F, R, C>(cf, &ct, key, vel[l], om[l], hist, &mut cur, new_hist);
                        force[l] += wf;
                        torque[l] += wt;
                    }
                } else if wi < 64 && !self.near.is_empty() && self.near[i] >> wi & 1 == 0 {
                    // out of this wall's reach until the next neighbour build
                } else {
                    contacts.clear();
                    wall.contacts(xi, ri, contacts);
                    for ct in contacts.iter() {
                        let (wf, wt) = self.contact::<F, R, C>(cf, ct, key, vel[l], om[l], hist, &mut cur, new_hist);
                        force[l] += wf;
                        torque[l] += wt;
                    }
                }
            }
        }
    }

    /// One contact of particle `wall_particle.1` with wall `wall_particle.0`: its history found
    /// in `hist` from `cur` on, the law applied, the new state pushed to `new_hist`; returns the
    /// force and torque on the particle.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn contact<const F: bool, const R: u8, const C: bool>(
        &self,
        cf: &PairCoeffs,
        ct: &WallContact,
        (wall, particle): (u32, u32),
        vel: DVec3,
        om: DVec3,
        hist: &[WallState],
        cur: &mut usize,
        new_hist: &mut Vec<WallState>,
    ) -> (DVec3, DVec3) {
        let key = (wall, particle, ct.feature);
        let key_of = |h: &WallState| (h.wall, h.particle, h.feature);
        while *cur < hist.len() && key_of(&hist[*cur]) < key {
            *cur += 1;
        }
        let (mut shear, mut roll) = (DVec3::ZERO, DVec3::ZERO);
        if *cur < hist.len() && key_of(&hist[*cur]) == key {
            shear = hist[*cur].shear;
            roll = hist[*cur].roll;
            *cur += 1;
        }
        let i = particle as usize;
        let wf = contact::wall_contact::<F, R, C>(
            cf,
            ct.normal,
            ct.overlap,
            self.radius[i],
            self.mass[i],
            vel - ct.velocity,
            om,
            self.dt,
            &mut shear,
            &mut roll,
        );
        new_hist.push(WallState { particle, wall, feature: ct.feature, shear, roll, overlap: ct.overlap });
        wf
    }
}
