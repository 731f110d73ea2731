//! Rigid multi-sphere bodies (clumps) as LIGGGHTS `fix multisphere` (docs/validation.md §2):
//! [`BodyInit`] to insert one, [`BodySet`] the struct of arrays of their state.
//!
//! A body is a rigid set of sub-spheres. The sub-spheres live in the [`crate::ParticleSet`]
//! like free spheres (the neighbour list, walls and contact kernels are the same code) and
//! carry the body's id in `ids()` and its index in `body_indices()`; pairs of sub-spheres of one
//! body are never listed. Their mass columns hold the body mass (`masses()`, `inv_masses()`),
//! so the contact effective mass m* is the body's (§2.3), and `inv_inertias()` is 0 (their
//! rotation is the body's). Their `forces()` / `torques()` are the contact forces and torques
//! only (gravity acts on the body mass once).
//!
//! The caller computes the mass properties (mass, principal moments, the sub-sphere offsets in
//! the principal frame from the centre of mass); dem trusts them.
//!
//! Bodies are re-sorted with the particles at neighbour rebuilds (into the order of their
//! sub-spheres in memory, so the body passes stream through both) and compacted on removal:
//! find a body by its id ([`BodySet::index_of`]), not by an index kept across steps. The order
//! is part of the state (a checkpoint keeps it), so runs stay deterministic. A body lists its
//! sub-spheres in the order of its [`BodyInit::spheres`], so its force sum has a fixed order on
//! any thread count.

use glam::{DQuat, DVec3};

/// Body index of a free sphere in [`crate::ParticleSet::body_indices`].
pub const NO_BODY: u32 = u32::MAX;

/// Everything needed to insert one rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyInit {
    /// Stable id (unique among bodies and free spheres); all its sub-spheres carry it.
    pub id: u64,
    /// Centre of mass (space frame), m.
    pub position: DVec3,
    /// Centre-of-mass velocity, m/s.
    pub velocity: DVec3,
    /// Angular velocity (space frame), rad/s.
    pub omega: DVec3,
    /// Orientation: rotation from the body (principal) frame to the space frame (normalised
    /// on insertion).
    pub orientation: DQuat,
    /// Mass, kg.
    pub mass: f64,
    /// Principal moments of inertia (body frame = principal axes), kg m².
    pub inertia: DVec3,
    /// Sub-spheres: (offset of the centre from the centre of mass in the body frame, radius).
    pub spheres: Vec<(DVec3, f64)>,
    /// Index into the world's material table (all sub-spheres).
    pub material: u16,
}

/// `$op(&mut $set.column, $arg)` for every per-body column of a [`BodySet`] (one list, so that
/// reordering and compaction cannot miss a column; the member columns are rebuilt apart).
macro_rules! per_body_columns {
    ($set:ident, $op:ident, $arg:expr) => {
        $op(&mut $set.id, $arg);
        $op(&mut $set.position, $arg);
        $op(&mut $set.velocity, $arg);
        $op(&mut $set.omega, $arg);
        $op(&mut $set.angmom, $arg);
        $op(&mut $set.orientation, $arg);
        $op(&mut $set.mass, $arg);
        $op(&mut $set.inv_mass, $arg);
        $op(&mut $set.inertia, $arg);
        $op(&mut $set.inv_inertia, $arg);
        $op(&mut $set.force, $arg);
        $op(&mut $set.torque, $arg);
    };
}

/// Struct-of-arrays storage of the bodies (read through [`crate::World::bodies`]).
#[derive(Clone, Debug, Default)]
pub struct BodySet {
    pub(crate) id: Vec<u64>,
    pub(crate) position: Vec<DVec3>,
    pub(crate) velocity: Vec<DVec3>,
    pub(crate) omega: Vec<DVec3>,
    pub(crate) angmom: Vec<DVec3>,
    pub(crate) orientation: Vec<DQuat>,
    pub(crate) mass: Vec<f64>,
    pub(crate) inv_mass: Vec<f64>,
    pub(crate) inertia: Vec<DVec3>,
    pub(crate) inv_inertia: Vec<DVec3>,
    /// Total force of the last evaluation (contacts + gravity on the body mass).
    pub(crate) force: Vec<DVec3>,
    /// Total torque about the centre of mass of the last evaluation.
    pub(crate) torque: Vec<DVec3>,
    /// Sub-spheres of body b: `member_start[b]..member_start[b + 1]` in the member columns.
    pub(crate) member_start: Vec<u32>,
    /// Particle index of each sub-sphere (updated when particles are re-sorted).
    pub(crate) member: Vec<u32>,
    /// Offset of each sub-sphere in the body frame.
    pub(crate) offset: Vec<DVec3>,
    /// Offset rotated into the space frame at the current orientation (the torque arm).
    pub(crate) arm: Vec<DVec3>,
}

impl BodySet {
    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    /// Ids, by body index.
    pub fn ids(&self) -> &[u64] {
        &self.id
    }
    /// Centres of mass (wrapped into the periodic box at every neighbour rebuild).
    pub fn positions(&self) -> &[DVec3] {
        &self.position
    }
    /// Centre-of-mass velocities.
    pub fn velocities(&self) -> &[DVec3] {
        &self.velocity
    }
    /// Angular velocities (space frame).
    pub fn omegas(&self) -> &[DVec3] {
        &self.omega
    }
    /// Angular momenta about the centre of mass (space frame).
    pub fn angular_momenta(&self) -> &[DVec3] {
        &self.angmom
    }
    /// Orientations (body frame → space frame, unit quaternions).
    pub fn orientations(&self) -> &[DQuat] {
        &self.orientation
    }
    /// Masses.
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }
    /// Principal moments of inertia.
    pub fn inertias(&self) -> &[DVec3] {
        &self.inertia
    }
    /// Total forces of the last evaluation (contacts and gravity).
    pub fn forces(&self) -> &[DVec3] {
        &self.force
    }
    /// Total torques about the centres of mass of the last evaluation.
    pub fn torques(&self) -> &[DVec3] {
        &self.torque
    }
    /// Current particle indices of the sub-spheres of body `b`, in the order of its
    /// [`BodyInit::spheres`].
    pub fn members(&self, b: usize) -> &[u32] {
        &self.member[self.member_start[b] as usize..self.member_start[b + 1] as usize]
    }
    /// Sub-spheres of all bodies together.
    pub fn sphere_count(&self) -> usize {
        self.member.len()
    }
    /// Index of the body with id `id` (linear scan).
    pub fn index_of(&self, id: u64) -> Option<usize> {
        self.id.iter().position(|&x| x == id)
    }

    /// Append a body whose sub-spheres are particles `first..first + spheres.len()`.
    pub(crate) fn push(&mut self, b: &BodyInit, q: DQuat, angmom: DVec3, first: u32) {
        let inv = |x: f64| if x > 0.0 { 1.0 / x } else { 0.0 };
        if self.member_start.is_empty() {
            self.member_start.push(0);
        }
        let a = glam::DMat3::from_quat(q);
        for (k, &(off, _)) in b.spheres.iter().enumerate() {
            self.member.push(first + k as u32);
            self.offset.push(off);
            self.arm.push(a * off);
        }
        self.member_start.push(self.member.len() as u32);
        self.id.push(b.id);
        self.position.push(b.position);
        self.velocity.push(b.velocity);
        self.omega.push(b.omega);
        self.angmom.push(angmom);
        self.orientation.push(q);
        self.mass.push(b.mass);
        self.inv_mass.push(1.0 / b.mass);
        self.inertia.push(b.inertia);
        self.inv_inertia.push(DVec3::new(inv(b.inertia.x), inv(b.inertia.y), inv(b.inertia.z)));
        self.force.push(DVec3::ZERO);
        self.torque.push(DVec3::ZERO);
    }

    /// Reorder the bodies: new body k is old body `order[k]` (a permutation). Returns old index
    /// → new. Member particle indices are unchanged (the caller renumbers particles apart).
    pub(crate) fn permute(&mut self, order: &[u32]) -> Vec<u32> {
        debug_assert_eq!(order.len(), self.len());
        let mut new_of = vec![NO_BODY; order.len()];
        let (mut member, mut offset, mut arm, mut start) = (
            Vec::with_capacity(self.member.len()),
            Vec::with_capacity(self.member.len()),
            Vec::with_capacity(self.member.len()),
            Vec::with_capacity(order.len() + 1),
        );
        start.push(0u32);
        for (k, &b) in order.iter().enumerate() {
            new_of[b as usize] = k as u32;
            let members = self.member_start[b as usize] as usize..self.member_start[b as usize + 1] as usize;
            member.extend_from_slice(&self.member[members.clone()]);
            offset.extend_from_slice(&self.offset[members.clone()]);
            arm.extend_from_slice(&self.arm[members]);
            start.push(member.len() as u32);
        }
        fn gather<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            *v = order.iter().map(|&b| v[b as usize]).collect();
        }
        per_body_columns!(self, gather, order);
        self.member = member;
        self.offset = offset;
        self.arm = arm;
        self.member_start = start;
        new_of
    }

    /// Keep the bodies with `keep[b]` (in order) and renumber their members by `particle_map`
    /// (old particle index → new). Returns old body index → new (`NO_BODY` for removed ones).
    pub(crate) fn retain(&mut self, keep: &[bool], particle_map: &[u32]) -> Vec<u32> {
        let mut map = vec![NO_BODY; keep.len()];
        let (mut member, mut offset, mut arm, mut start) = (Vec::new(), Vec::new(), Vec::new(), vec![0u32]);
        let mut n = 0u32;
        for b in 0..keep.len() {
            if !keep[b] {
                continue;
            }
            map[b] = n;
            n += 1;
            for k in self.member_start[b] as usize..self.member_start[b + 1] as usize {
                member.push(particle_map[self.member[k] as usize]);
                offset.push(self.offset[k]);
                arm.push(self.arm[k]);
            }
            start.push(member.len() as u32);
        }
        fn compact<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut w = 0;
            for r in 0..v.len() {
                if keep[r] {
                    v[w] = v[r];
                    w += 1;
                }
            }
            v.truncate(w);
        }
        per_body_columns!(self, compact, keep);
        self.member = member;
        self.offset = offset;
        self.arm = arm;
        self.member_start = if n == 0 { Vec::new() } else { start };
        map
    }
}
