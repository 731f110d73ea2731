//! Changing the population of a world between steps: walls, particles and rigid bodies added,
//! particles fixed, moved or removed. Contact histories and the neighbour list follow the
//! particles (the list stays valid where it can: `World::list_added`, `PairList::drop_removed`).

use glam::DVec3;

use super::World;
use crate::body::{BodyInit, NO_BODY};
use crate::integrate::rigid_richardson;
use crate::particle::ParticleInit;
use crate::wall::Wall;

impl World {
    /// Add a wall; returns its index.
    pub fn add_wall(&mut self, wall: Wall) -> usize {
        assert!((wall.material as usize) < self.materials.len(), "wall material out of range");
        self.walls.push(wall);
        self.forces_ready = false;
        self.walls.len() - 1
    }

    /// Add a particle (its mass from its material's density); returns its current index.
    /// Ids must be unique (not checked here, for speed; the CSV loader checks its file).
    pub fn add_particle(&mut self, p: ParticleInit) -> usize {
        assert!((p.material as usize) < self.materials.len(), "particle material out of range");
        assert!(p.radius > 0.0);
        let rho = self.materials.material(p.material).density;
        self.particles.push(&p, rho);
        let i = self.particles.len() - 1;
        self.list_added(i);
        i
    }

    /// Add many particles.
    pub fn add_particles(&mut self, ps: &[ParticleInit]) {
        for p in ps {
            self.add_particle(*p);
        }
    }

    /// Add a rigid body (docs/validation.md §2; see [`crate::body`]): its sub-spheres become
    /// particles carrying its id, at x_k = X + R(q) b_k with v_k = V + ω × (x_k − X), ω_k = ω.
    /// The mass properties are the caller's (trusted); the orientation is normalised.
    pub fn add_body(&mut self, b: BodyInit) {
        assert!((b.material as usize) < self.materials.len(), "body material out of range");
        assert!(b.mass > 0.0 && !b.spheres.is_empty(), "a body needs a mass and a sphere");
        assert!(b.inertia.min_element() >= 0.0, "negative principal moment");
        assert!(self.particles.len() + b.spheres.len() < NO_BODY as usize && self.bodies.len() < NO_BODY as usize - 1);
        let q = b.orientation.normalize();
        let a = rigid_richardson::rotation(q);
        let angmom = rigid_richardson::omega_to_angmom(b.omega, &a, b.inertia);
        let first = self.particles.len() as u32;
        let index = self.bodies.len() as u32;
        for &(off, radius) in &b.spheres {
            assert!(radius > 0.0);
            let arm = a * off;
            let p = ParticleInit {
                id: b.id,
                position: b.position + arm,
                velocity: b.velocity + b.omega.cross(arm),
                omega: b.omega,
                radius,
                material: b.material,
            };
            self.particles.push_sub(&p, b.mass, index);
        }
        self.bodies.push(&b, q, angmom, first);
        self.list_added(first as usize);
    }

    /// Fix particle `index` in space (infinite mass and inertia; it still feels no force).
    /// Free spheres only (not a body's sub-sphere).
    pub fn set_fixed(&mut self, index: usize) {
        assert!(self.particles.body[index] == NO_BODY, "set_fixed on a sub-sphere of a body");
        self.particles.inv_mass[index] = 0.0;
        self.particles.inv_inertia[index] = 0.0;
        self.particles.velocity[index] = DVec3::ZERO;
        self.particles.omega[index] = DVec3::ZERO;
        self.invalidate_list(); // m* of its pairs changes
    }

    /// Lock the rotation of particle `index` (infinite moment of inertia).
    /// Free spheres only.
    pub fn lock_rotation(&mut self, index: usize) {
        assert!(self.particles.body[index] == NO_BODY, "lock_rotation on a sub-sphere of a body");
        self.particles.inv_inertia[index] = 0.0;
        self.particles.omega[index] = DVec3::ZERO;
    }

    /// Move particle `index` (the neighbour list is rebuilt before the next force evaluation).
    /// A sub-sphere of a body is put back by its body at the next step.
    pub fn set_position(&mut self, index: usize, x: DVec3) {
        self.particles.position[index] = x;
        self.invalidate_list();
    }

    /// Remove the particles whose ids are in `ids` (a body's id removes the whole body: its
    /// sub-spheres carry it); survivors keep their order, their contact histories follow them.
    /// Returns how many particles were removed.
    pub fn remove_ids(&mut self, ids: &[u64]) -> usize {
        // a batch is a few ids against every particle: a sorted list's binary search is
        // cheaper than hashing each particle's id
        let mut sorted = ids.to_vec();
        sorted.sort_unstable();
        let keep: Vec<bool> = self.particles.id.iter().map(|i| sorted.binary_search(i).is_err()).collect();
        self.remove_where_mask(&keep)
    }

    /// Remove the particles for which `remove(index)` is true (same guarantees as
    /// [`Self::remove_ids`]); removing one sub-sphere of a body removes the whole body.
    pub fn remove_where(&mut self, mut remove: impl FnMut(usize) -> bool) -> usize {
        let keep: Vec<bool> = (0..self.particles.len()).map(|i| !remove(i)).collect();
        self.remove_where_mask(&keep)
    }

    fn remove_where_mask(&mut self, keep: &[bool]) -> usize {
        let mut body_keep = Vec::new();
        let mut expanded;
        let keep = if self.bodies.is_empty() {
            keep
        } else {
            expanded = keep.to_vec();
            body_keep = vec![true; self.bodies.len()];
            for (i, &k) in keep.iter().enumerate() {
                let b = self.particles.body[i];
                if !k && b != NO_BODY {
                    body_keep[b as usize] = false;
                }
            }
            for (i, k) in expanded.iter_mut().enumerate() {
                let b = self.particles.body[i];
                if b != NO_BODY && !body_keep[b as usize] {
                    *k = false;
                }
            }
            &expanded[..]
        };
        let removed = keep.iter().filter(|k| !**k).count();
        if removed == 0 {
            return 0;
        }
        let map = self.particles.retain(keep);
        if self.nb.valid {
            // the list stays valid without the removed particles' pairs
            self.nb.list.drop_removed(&map);
            retain(&mut self.nb.x_build, keep);
            retain(&mut self.nb.half_skin, keep);
            retain(&mut self.nb.reach, keep);
            retain(&mut self.nb.block_of, keep);
        }
        if self.nb.valid && self.wall_near.len() == keep.len() {
            retain(&mut self.wall_near, keep);
        } else {
            self.wall_near.clear();
        }
        if !body_keep.is_empty() {
            let bmap = self.bodies.retain(&body_keep, &map);
            for b in &mut self.particles.body {
                if *b != NO_BODY {
                    *b = bmap[*b as usize];
                }
            }
        }
        self.nb.carried.retain_mut(|c| {
            let (a, b) = (map[c.a as usize], map[c.b as usize]);
            c.a = a;
            c.b = b;
            a != u32::MAX && b != u32::MAX
        });
        let mut wh = self.take_wall_hist();
        wh.retain_mut(|w| {
            w.particle = map[w.particle as usize];
            w.particle != u32::MAX
        });
        self.put_wall_hist(wh);
        removed
    }
}

/// Keeps the elements whose `keep` is true, in order.
fn retain<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut k = keep.iter();
    v.retain(|_| *k.next().expect("one flag per element"));
}
