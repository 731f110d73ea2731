//! Particle storage: a struct of arrays ([`ParticleSet`]), one column per field.
//!
//! Free spheres and the sub-spheres of rigid bodies ([`crate::body`]). Solid-sphere inertia
//! I = 2/5 m R² (scalar); `inv_inertia = 0` locks rotation and `inv_mass = 0` fixes a particle in
//! place (frozen partner: m* = m_other, docs/validation.md §1.1). A sub-sphere has its body's
//! index in `body_indices()` (free spheres: [`crate::body::NO_BODY`]), its body's id and mass,
//! and `inv_inertia = 0`; the body integrator sets its position, velocity and angular velocity.
//!
//! Indices into the columns change when the world re-sorts particles spatially (at neighbour
//! list rebuilds) or removes particles (compaction that keeps the order of the survivors);
//! the stable handle of a particle is its [`ParticleId`] (`ids()[index]`).

pub mod csv;

use glam::DVec3;

use crate::body::NO_BODY;

/// Stable identity of a particle (unique within a world).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ParticleId(pub u64);

/// Everything needed to insert one sphere; the mass follows from the material's density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleInit {
    /// Stable id (unique within the world).
    pub id: u64,
    /// Centre, m.
    pub position: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
    /// Angular velocity, rad/s.
    pub omega: DVec3,
    /// Radius, m.
    pub radius: f64,
    /// Index into the world's material table.
    pub material: u16,
}

impl ParticleInit {
    /// A sphere at rest.
    pub fn at_rest(id: u64, position: DVec3, radius: f64, material: u16) -> Self {
        ParticleInit { id, position, velocity: DVec3::ZERO, omega: DVec3::ZERO, radius, material }
    }
}

/// Struct-of-arrays particle storage.
#[derive(Clone, Debug, Default)]
pub struct ParticleSet {
    pub(crate) id: Vec<u64>,
    pub(crate) position: Vec<DVec3>,
    pub(crate) velocity: Vec<DVec3>,
    pub(crate) omega: Vec<DVec3>,
    pub(crate) force: Vec<DVec3>,
    pub(crate) torque: Vec<DVec3>,
    pub(crate) radius: Vec<f64>,
    pub(crate) mass: Vec<f64>,
    pub(crate) inv_mass: Vec<f64>,
    pub(crate) inv_inertia: Vec<f64>,
    pub(crate) material: Vec<u16>,
    /// Body index of each particle ([`NO_BODY`] for a free sphere).
    pub(crate) body: Vec<u32>,
}

impl ParticleSet {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    /// Ids, by index.
    pub fn ids(&self) -> &[u64] {
        &self.id
    }
    /// Centres (wrapped into the periodic box at every neighbour rebuild, not in between).
    pub fn positions(&self) -> &[DVec3] {
        &self.position
    }
    /// Velocities.
    pub fn velocities(&self) -> &[DVec3] {
        &self.velocity
    }
    /// Angular velocities.
    pub fn omegas(&self) -> &[DVec3] {
        &self.omega
    }
    /// Forces of the last force evaluation (pairs, walls, gravity).
    pub fn forces(&self) -> &[DVec3] {
        &self.force
    }
    /// Torques of the last force evaluation.
    pub fn torques(&self) -> &[DVec3] {
        &self.torque
    }
    /// Radii.
    pub fn radii(&self) -> &[f64] {
        &self.radius
    }
    /// Masses.
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }
    /// Inverse masses (0 = fixed).
    pub fn inv_masses(&self) -> &[f64] {
        &self.inv_mass
    }
    /// Inverse moments of inertia (0 = rotation locked).
    pub fn inv_inertias(&self) -> &[f64] {
        &self.inv_inertia
    }
    /// Material indices.
    pub fn materials(&self) -> &[u16] {
        &self.material
    }
    /// Body index of each particle ([`NO_BODY`] for a free sphere): the body of a wall or pair
    /// contact's particle is `world.bodies()` at this index.
    pub fn body_indices(&self) -> &[u32] {
        &self.body
    }
    /// Body of particle `i`, if it is a sub-sphere.
    pub fn body_of(&self, i: usize) -> Option<usize> {
        let b = self.body[i];
        (b != NO_BODY).then_some(b as usize)
    }
    /// Mutable velocities (changing them needs no neighbour rebuild; a sub-sphere's are
    /// overwritten from its body at the next step).
    pub fn velocities_mut(&mut self) -> &mut [DVec3] {
        &mut self.velocity
    }
    /// Mutable angular velocities.
    pub fn omegas_mut(&mut self) -> &mut [DVec3] {
        &mut self.omega
    }
    /// Index of the particle with id `id` (linear scan: for tests and rare look-ups).
    pub fn index_of(&self, id: u64) -> Option<usize> {
        self.id.iter().position(|&x| x == id)
    }

    pub(crate) fn push(&mut self, p: &ParticleInit, density: f64) {
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3);
        let inertia = 0.4 * mass * p.radius * p.radius;
        self.id.push(p.id);
        self.position.push(p.position);
        self.velocity.push(p.velocity);
        self.omega.push(p.omega);
        self.force.push(DVec3::ZERO);
        self.torque.push(DVec3::ZERO);
        self.radius.push(p.radius);
        self.mass.push(mass);
        self.inv_mass.push(1.0 / mass);
        self.inv_inertia.push(1.0 / inertia);
        self.material.push(p.material);
        self.body.push(NO_BODY);
    }

    /// A sub-sphere of body `body` of mass `body_mass` (see the module doc).
    pub(crate) fn push_sub(&mut self, p: &ParticleInit, body_mass: f64, body: u32) {
        self.id.push(p.id);
        self.position.push(p.position);
        self.velocity.push(p.velocity);
        self.omega.push(p.omega);
        self.force.push(DVec3::ZERO);
        self.torque.push(DVec3::ZERO);
        self.radius.push(p.radius);
        self.mass.push(body_mass);
        self.inv_mass.push(1.0 / body_mass);
        self.inv_inertia.push(0.0);
        self.material.push(p.material);
        self.body.push(body);
    }

    /// Reorder all columns: new index `k` takes old index `perm[k]`.
    pub(crate) fn permute(&mut self, perm: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, perm: &[u32]) {
            let out: Vec<T> = perm.iter().map(|&p| v[p as usize]).collect();
            *v = out;
        }
        apply(&mut self.id, perm);
        apply(&mut self.position, perm);
        apply(&mut self.velocity, perm);
        apply(&mut self.omega, perm);
        apply(&mut self.force, perm);
        apply(&mut self.torque, perm);
        apply(&mut self.radius, perm);
        apply(&mut self.mass, perm);
        apply(&mut self.inv_mass, perm);
        apply(&mut self.inv_inertia, perm);
        apply(&mut self.material, perm);
        apply(&mut self.body, perm);
    }

    /// Keep the particles with `keep[i]`, in their order. Returns old index -> new index
    /// (`u32::MAX` for removed ones).
    pub(crate) fn retain(&mut self, keep: &[bool]) -> Vec<u32> {
        let mut map = vec![u32::MAX; keep.len()];
        let mut n = 0u32;
        for (i, &k) in keep.iter().enumerate() {
            if k {
                map[i] = n;
                n += 1;
            }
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
        macro_rules! c {
            ($($f:ident),*) => { $( compact(&mut self.$f, keep); )* };
        }
        c!(id, position, velocity, omega, force, torque, radius, mass, inv_mass, inv_inertia, material, body);
        map
    }
}
