//! The world: particles, walls, materials, neighbour list, and the step.
//!
//! One step ([`World::step`]), see [`crate::integrate::velocity_verlet`]:
//! 1. half kick + drift (parallel over particle chunks), largest displacement since the last
//!    neighbour build;
//! 2. neighbour rebuild if a particle moved more than skin/2 (or was moved by hand; particles
//!    added or removed between steps keep the list: `World::list_added`, `PairList::drop_removed`):
//!    wrap positions, bin in the multi-level grid, sort particles by (x-slab block, level,
//!    cell), build the half pair list grouped by block, carry contact histories over;
//! 3. pair forces, in groups (pairs inside an x-slab of the domain, on the boundary of two
//!    slabs, or farther apart) run in a fixed sequence of phases; groups of one phase touch
//!    disjoint particles and run in parallel, each pair adding its force and torques straight to
//!    its two particles. Every particle gets its contributions in the same order on any number
//!    of threads, hence bit-identical results ([`crate::neighbor::blocks`]);
//! 4. per particle (parallel): wall contacts (in wall, then feature-key order), gravity,
//!    second half kick.
//!
//! Rigid bodies ([`crate::body`], only when there are any): after 1, each body does its half
//! kick, drift and Richardson orientation update and places its sub-spheres (then the
//! displacement is measured); after 4, it sums its sub-spheres' forces and torques in member
//! order, adds gravity on its mass, does its second half kick and sets the sub-sphere
//! velocities ([`crate::integrate::rigid_richardson`]). Both body passes run in parallel over
//! bodies (each writes only its own sub-spheres). The rebuild then bins units (bodies by their
//! bounding sphere, and free spheres) instead of particles, sorts particles by unit so that a
//! body's sub-spheres are neighbours in memory, and lists pairs from the unit pairs
//! ([`crate::neighbor::units`]).
//!
//! Determinism: no float reduction depends on the thread count (sums are per particle in a
//! fixed order; the kinetic energy sums fixed chunks in chunk order; maxima are exact).

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use crate::body::{BodyInit, BodySet, NO_BODY};

use crate::contact::lanes::{Real, V3};
use crate::contact::{self, Coeffs, ContactModel, MaterialTable, ROLL_CDT, ROLL_EPSD2, ROLL_NONE, RollingModel};
use crate::guard::{GuardCause, GuardLimits, GuardViolation};
use crate::integrate::rigid_richardson::{self, RigidState};
use crate::integrate::velocity_verlet;
use crate::neighbor::pair_list::BuildInput;
use crate::neighbor::{Blocks, BodyUnits, Carried, MultiLevelGrid, Pair, PairConst, PairList, Periodicity, Units};
use crate::particle::{ParticleInit, ParticleSet};
use crate::wall::{Wall, WallContact, WallShape};

/// Particles per chunk of the per-particle passes (fixed: results do not depend on it).
pub(crate) const PCHUNK: usize = 512;
/// Fewest pairs for which the pair phases run in parallel (below, a step is too short for
/// the synchronisation to pay: bed-small, 2,000 spheres, runs no faster on 2 threads).
const PAR_MIN_PAIRS: usize = 16_384;
/// Fewest particles for which the per-particle passes run in parallel.
const PAR_MIN_PARTICLES: usize = 4096;
/// Pairs of added particles the far group takes before a rebuild is cheaper (see
/// `World::list_added`), at the least.
const MIN_FAR_LIMIT: usize = 4096;

/// Settings of a world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldConfig {
    /// Time step, s.
    pub dt: f64,
    /// Gravity, m/s².
    pub gravity: DVec3,
    /// Periodic axes.
    pub periodic: Periodicity,
    /// Verlet skin, m (pairs closer than R_i + R_j + skin are listed).
    pub skin: f64,
    /// Contact model options.
    pub model: ContactModel,
    /// Sort particles spatially at each neighbour rebuild (indices change; ids do not).
    pub sort_particles: bool,
    /// The world has the current rayon pool to itself while it steps (default): each force
    /// evaluation is one `rayon::broadcast` with spin barriers between its phases (fastest).
    /// Set false when several worlds step concurrently in one pool (a parameter sweep inside a
    /// `par_iter`): the barriers could then wait on threads busy with another world; the
    /// work-stealing variant is used instead. Results are the same bits either way.
    pub exclusive_pool: bool,
}

impl WorldConfig {
    /// Defaults: gravity 9.81 m/s² along −z, no periodic axis, skin 1 mm, no rolling
    /// resistance, `limitForce off`, spatial sorting on.
    pub fn new(dt: f64) -> Self {
        WorldConfig {
            dt,
            gravity: DVec3::new(0.0, 0.0, -9.81),
            periodic: Periodicity::default(),
            skin: 1e-3,
            model: ContactModel::default(),
            sort_particles: true,
            exclusive_pool: true,
        }
    }
}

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

/// Per chunk of PCHUNK particles: the chunk's wall-contact history (sorted by wall, particle,
/// feature) and scratch space.
#[derive(Default)]
pub(crate) struct ChunkScratch {
    contacts: Vec<WallContact>,
    pub(crate) hist: Vec<WallState>,
    new_hist: Vec<WallState>,
    max_d2: f64,
}

#[derive(Default)]
pub(crate) struct Neighbors {
    grid: MultiLevelGrid,
    /// The search units of a world with bodies (unused without).
    units: Units,
    pub(crate) list: PairList,
    pub(crate) x_build: Vec<DVec3>,
    pub(crate) perm: Vec<u32>,
    pub(crate) inv: Vec<u32>,
    perm2: Vec<u32>,
    pub(crate) blocks: Blocks,
    pub(crate) block_of: Vec<u16>,
    pub(crate) carried: Vec<Carried>,
    /// The list matches the particles (no move by hand, no change it could not take, since the
    /// last build).
    pub(crate) valid: bool,
    pub(crate) builds: u64,
}

/// Counts and extremes of the current contacts (see [`World::contact_stats`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactStats {
    /// Particle pairs in contact.
    pub pair_contacts: usize,
    /// Particle–wall contacts.
    pub wall_contacts: usize,
    /// Largest overlap divided by the smaller radius of the contact.
    pub max_overlap_fraction: f64,
}

/// Wall-clock seconds spent in the stages of the step so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// Half kick + drift.
    pub integrate: f64,
    /// Neighbour rebuilds.
    pub rebuild: f64,
    /// Pair forces.
    pub pairs: f64,
    /// Walls, gravity, second half kick.
    pub particles: f64,
    /// Rigid bodies: sub-sphere forces summed per body, its kick and its spheres placed.
    pub bodies: f64,
    /// Neighbour rebuilds forced by a change of the particles (added, removed, moved), not by
    /// a displacement beyond half the skin.
    pub forced_rebuilds: u64,
}

/// A DEM world of spheres.
// The state fields are crate-visible for `crate::snapshot` (save and restore).
pub struct World {
    times: StageTimes,
    cfg: WorldConfig,
    materials: MaterialTable,
    pub(crate) particles: ParticleSet,
    /// Rigid bodies; empty in a sphere-only world, which then runs none of the body code.
    pub(crate) bodies: BodySet,
    pub(crate) walls: Vec<Wall>,
    pub(crate) nb: Neighbors,
    pub(crate) scratch: Vec<ChunkScratch>,
    pub(crate) step: u64,
    pub(crate) forces_ready: bool,
    shifts: [DVec3; 9],
    fric: bool,
    roll: u8,
    pub(crate) forces_zeroed: bool,
}

impl World {
    /// An empty world.
    pub fn new(cfg: WorldConfig, materials: MaterialTable) -> World {
        assert!(cfg.dt > 0.0 && cfg.skin >= 0.0);
        let fric = materials.any_friction();
        let roll = match cfg.model.rolling {
            RollingModel::None => ROLL_NONE,
            _ if !materials.any_rolling_friction() => ROLL_NONE,
            RollingModel::Cdt => ROLL_CDT,
            RollingModel::Epsd2 => ROLL_EPSD2,
        };
        World {
            times: StageTimes::default(),
            shifts: cfg.periodic.shift_table(),
            cfg,
            materials,
            particles: ParticleSet::default(),
            bodies: BodySet::default(),
            walls: Vec::new(),
            nb: Neighbors::default(),
            scratch: Vec::new(),
            step: 0,
            forces_ready: false,
            fric,
            roll,
            forces_zeroed: false,
        }
    }

    /// Settings.
    pub fn config(&self) -> &WorldConfig {
        &self.cfg
    }
    /// Materials.
    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }
    /// Particles (read).
    pub fn particles(&self) -> &ParticleSet {
        &self.particles
    }
    /// Particles (velocities and angular velocities may be edited).
    pub fn particles_mut(&mut self) -> &mut ParticleSet {
        &mut self.particles
    }
    /// Rigid bodies (their sub-spheres are in [`Self::particles`]).
    pub fn bodies(&self) -> &BodySet {
        &self.bodies
    }
    /// Walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }
    /// Wall `i`, to change its motion or material between steps (its contact histories stay).
    pub fn wall_mut(&mut self, i: usize) -> &mut Wall {
        self.forces_ready = false;
        &mut self.walls[i]
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        self.step
    }
    /// Simulated time = steps · dt.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.cfg.dt
    }
    /// Time spent per stage so far.
    pub fn stage_times(&self) -> StageTimes {
        self.times
    }
    /// Neighbour list builds so far.
    pub fn neighbor_builds(&self) -> u64 {
        self.nb.builds
    }
    /// Pairs in the neighbour list (in contact or within the skin).
    pub fn listed_pairs(&self) -> usize {
        self.nb.list.pairs.len()
    }
    /// Tangential history of the listed pair of particles `id_a`, `id_b` (in the orientation
    /// smaller id first), if listed. Linear scan: for tests and diagnostics.
    pub fn pair_history(&self, id_a: u64, id_b: u64) -> Option<(DVec3, DVec3)> {
        let (lo, hi, sign) = if id_a < id_b { (id_a, id_b, 1.0) } else { (id_b, id_a, -1.0) };
        let ids = &self.particles.id;
        if self.nb.valid {
            self.nb
                .list
                .pairs
                .iter()
                .position(|p| ids[p.a as usize] == lo && ids[p.b as usize] == hi)
                .map(|k| (self.nb.list.shear[k] * sign, self.nb.list.roll[k] * sign))
        } else {
            self.nb
                .carried
                .iter()
                .find(|c| ids[c.a as usize] == lo && ids[c.b as usize] == hi)
                .map(|c| (c.shear * sign, c.roll * sign))
        }
    }

    /// Ids of the listed pairs (smaller id first), in list order (empty while the list is stale
    /// after an add/remove, until the next step or `rebuild`).
    pub fn listed_pair_ids(&self) -> Vec<(u64, u64)> {
        let ids = &self.particles.id;
        if !self.nb.valid {
            return Vec::new();
        }
        self.nb.list.pairs.iter().map(|p| (ids[p.a as usize], ids[p.b as usize])).collect()
    }

    /// Particle indices of the listed pairs, in list order (empty while the list is stale):
    /// with bodies, where sub-spheres share their body's id, the way to tell pairs apart.
    pub fn listed_pair_indices(&self) -> Vec<(usize, usize)> {
        if !self.nb.valid {
            return Vec::new();
        }
        self.nb.list.pairs.iter().map(|p| (p.a as usize, p.b as usize)).collect()
    }

    /// Current particle–wall contact states (by particle chunk, then wall, particle, feature); a copy.
    pub fn wall_contacts(&self) -> Vec<WallState> {
        let mut v = Vec::new();
        for sc in &self.scratch {
            v.extend_from_slice(&sc.hist);
        }
        v
    }

    fn take_wall_hist(&mut self) -> Vec<WallState> {
        let mut v = Vec::new();
        for sc in &mut self.scratch {
            v.append(&mut sc.hist);
        }
        v
    }

    /// Store a wall history into the chunks (sorted there by (wall, particle, feature)).
    fn put_wall_hist(&mut self, mut v: Vec<WallState>) {
        v.sort_unstable_by_key(|w| (w.wall, w.particle, w.feature));
        self.ensure_scratch();
        for sc in &mut self.scratch {
            sc.hist.clear();
        }
        for w in v {
            self.scratch[w.particle as usize / PCHUNK].hist.push(w);
        }
    }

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

    /// Add a rigid body (validation.md §2; see [`crate::body`]): its sub-spheres become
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

    /// Lists the pairs of the particles from `first` on, just added, in the far group of the
    /// current list, so that adding a few particles costs no rebuild; once the far group holds
    /// an eighth of the pairs (it runs on one thread), or for a centre far outside the periodic
    /// box, the list is rebuilt instead. (Each added particle is tested against every other: adding
    /// many at once to a stepping world costs their number times the world's.)
    fn list_added(&mut self, first: usize) {
        if !self.nb.valid {
            return;
        }
        let nb = &mut self.nb;
        // the search tries the images one period away, which covers a centre up to half a period
        // outside the box (the others were wrapped into it at the build); one farther out is
        // wrapped by a rebuild first
        let per = self.cfg.periodic;
        let far_out =
            |x: f64, axis: Option<(f64, f64)>| axis.is_some_and(|(lo, hi)| (x - 0.5 * (lo + hi)).abs() > hi - lo);
        let outside = self.particles.position[first..].iter().any(|x| far_out(x.x, per.x) || far_out(x.y, per.y));
        if outside || nb.list.far_pairs() > (nb.list.pairs.len() / 8).max(MIN_FAR_LIMIT) {
            self.invalidate_list();
            return;
        }
        let p = &self.particles;
        for &x in &p.position[first..] {
            nb.x_build.push(x);
            nb.block_of.push(nb.blocks.block_of(x));
        }
        let inp = BuildInput {
            pos: &nb.x_build,
            radius: &p.radius,
            inv_mass: &p.inv_mass,
            id: &p.id,
            material: &p.material,
            n_materials: self.materials.len(),
            block: &nb.block_of,
            units: None,
        };
        nb.list.add_to_far_group(&inp, first..p.len(), self.cfg.skin, &self.cfg.periodic, &p.body);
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
        let set: std::collections::HashSet<u64> = ids.iter().copied().collect();
        let keep: Vec<bool> = self.particles.id.iter().map(|i| !set.contains(i)).collect();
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
            retain(&mut self.nb.block_of, keep);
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

    fn invalidate_list(&mut self) {
        if self.nb.valid {
            self.nb.list.extract_history(&mut self.nb.carried);
            self.nb.valid = false;
        }
    }

    /// Kinetic energy (translational + rotational), summed over fixed chunks in chunk order.
    /// With bodies: free spheres plus ½ M V² + ½ ω·L per body (body order).
    pub fn kinetic_energy(&self) -> f64 {
        if !self.bodies.is_empty() {
            return self.kinetic_energy_bodies();
        }
        let p = &self.particles;
        let parts: Vec<f64> = (0..p.len().div_ceil(PCHUNK))
            .into_par_iter()
            .map(|c| {
                let mut s = 0.0;
                for i in c * PCHUNK..((c + 1) * PCHUNK).min(p.len()) {
                    let m = p.mass[i];
                    let inertia = if p.inv_inertia[i] > 0.0 { 1.0 / p.inv_inertia[i] } else { 0.0 };
                    let trans = if p.inv_mass[i] > 0.0 { m * p.velocity[i].length_squared() } else { 0.0 };
                    s += 0.5 * (trans + inertia * p.omega[i].length_squared());
                }
                s
            })
            .collect();
        parts.iter().sum()
    }

    fn kinetic_energy_bodies(&self) -> f64 {
        let p = &self.particles;
        let mut s = 0.0;
        for i in 0..p.len() {
            if p.body[i] != NO_BODY {
                continue;
            }
            let inertia = if p.inv_inertia[i] > 0.0 { 1.0 / p.inv_inertia[i] } else { 0.0 };
            let trans = if p.inv_mass[i] > 0.0 { p.mass[i] * p.velocity[i].length_squared() } else { 0.0 };
            s += 0.5 * (trans + inertia * p.omega[i].length_squared());
        }
        let b = &self.bodies;
        for k in 0..b.len() {
            s += 0.5 * (b.mass[k] * b.velocity[k].length_squared() + b.omega[k].dot(b.angmom[k]));
        }
        s
    }

    /// Run `n` steps.
    pub fn run(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Advance one time step (infallible; see [`Self::check`] for the guard).
    pub fn step(&mut self) {
        if !self.forces_ready {
            if !self.nb.valid {
                self.rebuild();
            }
            self.eval_forces(false, false);
            if !self.bodies.is_empty() {
                self.body_forces(false);
            }
            self.forces_ready = true;
        }
        let t0 = std::time::Instant::now();
        let max_d2 = self.initial_integrate();
        self.step += 1;
        let half_skin = 0.5 * self.cfg.skin;
        let t1 = std::time::Instant::now();
        self.times.integrate += (t1 - t0).as_secs_f64();
        if !self.nb.valid || max_d2 > half_skin * half_skin {
            self.times.forced_rebuilds += u64::from(!self.nb.valid);
            self.rebuild();
            self.times.rebuild += t1.elapsed().as_secs_f64();
        }
        self.eval_forces(true, true);
        if !self.bodies.is_empty() {
            let t2 = std::time::Instant::now();
            self.body_forces(true);
            self.times.bodies += t2.elapsed().as_secs_f64();
        }
    }

    /// Sum the sub-sphere forces and torques of every body in member order (fixed: the same
    /// bits on any thread count), add gravity on the body mass; with `kick`, the second half
    /// kick of the bodies and the sub-sphere velocities from them.
    fn body_forces(&mut self, kick: bool) {
        let dt = self.cfg.dt;
        let g = self.cfg.gravity;
        let p = &mut self.particles;
        let BodySet {
            member_start,
            member,
            arm,
            mass,
            inv_mass,
            inv_inertia,
            position,
            orientation,
            force,
            torque,
            velocity,
            angmom,
            omega,
            ..
        } = &mut self.bodies;
        // Written per body k: its own columns at k and its members' particle columns, which no
        // other body has (a sub-sphere belongs to one body): disjoint writes.
        let (pv, pw) = (SendPtr(p.velocity.as_mut_ptr()), SendPtr(p.omega.as_mut_ptr()));
        let (bf, bt) = (SendPtr(force.as_mut_ptr()), SendPtr(torque.as_mut_ptr()));
        let (bv, bl, bw) = (SendPtr(velocity.as_mut_ptr()), SendPtr(angmom.as_mut_ptr()), SendPtr(omega.as_mut_ptr()));
        let (pforce, ptorque) = (&p.force, &p.torque);
        let (member_start, member, arm, mass, inv_mass, inv_inertia, position, orientation) =
            (&*member_start, &*member, &*arm, &*mass, &*inv_mass, &*inv_inertia, &*position, &*orientation);
        for_each_body(mass.len(), |k| unsafe {
            let (s, e) = (member_start[k] as usize, member_start[k + 1] as usize);
            let (mut f, mut t) = (DVec3::ZERO, DVec3::ZERO);
            for m in s..e {
                let i = member[m] as usize;
                f += pforce[i];
                t += arm[m].cross(pforce[i]) + ptorque[i];
            }
            f += g * mass[k];
            *bf.get().add(k) = f;
            *bt.get().add(k) = t;
            if kick {
                let mut st = RigidState {
                    x: position[k],
                    v: *bv.get().add(k),
                    l: *bl.get().add(k),
                    omega: *bw.get().add(k),
                    q: orientation[k],
                };
                rigid_richardson::final_integrate(dt, &mut st, f, t, inv_mass[k], inv_inertia[k]);
                *bv.get().add(k) = st.v;
                *bl.get().add(k) = st.l;
                *bw.get().add(k) = st.omega;
                for m in s..e {
                    let i = member[m] as usize;
                    *pv.get().add(i) = st.v + st.omega.cross(arm[m]);
                    *pw.get().add(i) = st.omega;
                }
            }
        });
    }

    /// Initial integration of the bodies (after the particle pass, which leaves sub-spheres
    /// to them) and the sub-sphere poses from them. Returns the largest squared displacement
    /// of any particle since the last build (0 when the list is stale).
    fn body_initial_integrate(&mut self) -> f64 {
        let dt = self.cfg.dt;
        let per = self.cfg.periodic;
        let periodic = per.x.is_some() || per.y.is_some();
        let p = &mut self.particles;
        let BodySet {
            member_start,
            member,
            offset,
            arm,
            force,
            torque,
            inv_mass,
            inv_inertia,
            position,
            velocity,
            angmom,
            omega,
            orientation,
            ..
        } = &mut self.bodies;
        // Disjoint writes as in `body_forces`.
        let (px, pv, pw) =
            (SendPtr(p.position.as_mut_ptr()), SendPtr(p.velocity.as_mut_ptr()), SendPtr(p.omega.as_mut_ptr()));
        let (bx, bv, bl, bw, bq, barm) = (
            SendPtr(position.as_mut_ptr()),
            SendPtr(velocity.as_mut_ptr()),
            SendPtr(angmom.as_mut_ptr()),
            SendPtr(omega.as_mut_ptr()),
            SendPtr(orientation.as_mut_ptr()),
            SendPtr(arm.as_mut_ptr()),
        );
        let (member_start, member, offset, force, torque, inv_mass, inv_inertia) =
            (&*member_start, &*member, &*offset, &*force, &*torque, &*inv_mass, &*inv_inertia);
        for_each_body(inv_mass.len(), |k| unsafe {
            let mut st = RigidState {
                x: *bx.get().add(k),
                v: *bv.get().add(k),
                l: *bl.get().add(k),
                omega: *bw.get().add(k),
                q: *bq.get().add(k),
            };
            rigid_richardson::initial_integrate(dt, &mut st, force[k], torque[k], inv_mass[k], inv_inertia[k]);
            *bx.get().add(k) = st.x;
            *bv.get().add(k) = st.v;
            *bl.get().add(k) = st.l;
            *bw.get().add(k) = st.omega;
            *bq.get().add(k) = st.q;
            let a = rigid_richardson::rotation(st.q);
            for m in member_start[k] as usize..member_start[k + 1] as usize {
                let i = member[m] as usize;
                let r = a * offset[m];
                *barm.get().add(m) = r;
                let x = st.x + r;
                // keep the periodic image the sub-sphere is in (wrapped on its own at rebuilds)
                let xi = px.get().add(i);
                *xi = if periodic { *xi + per.min_image(x - *xi) } else { x };
                *pv.get().add(i) = st.v + st.omega.cross(r);
                *pw.get().add(i) = st.omega;
            }
        });
        let xb = &self.nb.x_build;
        if !(self.nb.valid && xb.len() == p.position.len()) {
            return 0.0;
        }
        // an exact maximum: the same on any thread count
        let d2 = |(x, y): (&DVec3, &DVec3)| (*x - *y).length_squared();
        if rayon::current_num_threads() > 1 && p.position.len() >= PAR_MIN_PARTICLES {
            p.position.par_iter().zip(xb).map(d2).reduce(|| 0.0, f64::max)
        } else {
            p.position.iter().zip(xb).map(d2).fold(0.0, f64::max)
        }
    }

    fn ensure_scratch(&mut self) -> usize {
        let nchunks = self.particles.len().div_ceil(PCHUNK);
        if self.scratch.len() < nchunks {
            self.scratch.resize_with(nchunks, ChunkScratch::default);
        }
        nchunks
    }

    fn initial_integrate(&mut self) -> f64 {
        let nchunks = self.ensure_scratch();
        let dt = self.cfg.dt;
        let p = &mut self.particles;
        let (inv_mass, inv_inertia) = (&p.inv_mass, &p.inv_inertia);
        let x_build = &self.nb.x_build;
        // with bodies, the displacement is measured after the body pass has placed the sub-spheres
        let valid = self.nb.valid && x_build.len() == p.position.len() && self.bodies.is_empty();
        let body = |c: usize,
                    pos: &mut [DVec3],
                    vel: &mut [DVec3],
                    om: &mut [DVec3],
                    f: &mut [DVec3],
                    t: &mut [DVec3],
                    sc: &mut ChunkScratch| {
            let s = c * PCHUNK;
            let e = s + pos.len();
            let xb = if valid { Some(&x_build[s..e]) } else { None };
            sc.max_d2 =
                velocity_verlet::initial_integrate(dt, pos, vel, om, f, t, &inv_mass[s..e], &inv_inertia[s..e], xb);
            // forces are used up: zero them here (in parallel) for the next evaluation
            f.fill(DVec3::ZERO);
            t.fill(DVec3::ZERO);
        };
        if rayon::current_num_threads() > 1 && p.position.len() >= PAR_MIN_PARTICLES {
            (
                p.position.par_chunks_mut(PCHUNK),
                p.velocity.par_chunks_mut(PCHUNK),
                p.omega.par_chunks_mut(PCHUNK),
                p.force.par_chunks_mut(PCHUNK),
                p.torque.par_chunks_mut(PCHUNK),
                self.scratch[..nchunks].par_iter_mut(),
            )
                .into_par_iter()
                .enumerate()
                .for_each(|(c, (pos, vel, om, f, t, sc))| body(c, pos, vel, om, f, t, sc));
        } else {
            let it = p
                .position
                .chunks_mut(PCHUNK)
                .zip(p.velocity.chunks_mut(PCHUNK))
                .zip(p.omega.chunks_mut(PCHUNK))
                .zip(p.force.chunks_mut(PCHUNK))
                .zip(p.torque.chunks_mut(PCHUNK))
                .zip(self.scratch[..nchunks].iter_mut());
            for (c, (((((pos, vel), om), f), t), sc)) in it.enumerate() {
                body(c, pos, vel, om, f, t, sc);
            }
        }
        self.forces_zeroed = true;
        if !self.bodies.is_empty() {
            return self.body_initial_integrate();
        }
        self.scratch[..nchunks].iter().fold(0.0f64, |m, s| m.max(s.max_d2))
    }

    /// Rebuild the neighbour list now (normally automatic).
    pub fn rebuild(&mut self) {
        if self.nb.valid {
            self.nb.list.extract_history(&mut self.nb.carried);
        }
        let per = self.cfg.periodic;
        for x in &mut self.particles.position {
            *x = per.wrap(*x);
        }
        for x in &mut self.bodies.position {
            *x = per.wrap(*x);
        }
        let n = self.particles.len();
        let skin = self.cfg.skin;
        self.ensure_scratch();
        let nb = &mut self.nb;
        // Blocks at least one typical interaction range wide (the 90th percentile radius): pairs
        // of the few larger spheres that reach past the next block go to the (serial) far group.
        let r_typ = {
            let mut r: Vec<f64> = self.particles.radius.clone();
            if r.is_empty() {
                0.0
            } else {
                let k = (r.len() * 9 / 10).min(r.len() - 1);
                *r.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
            }
        };
        nb.blocks = Blocks::plan(&self.particles.position, 2.0 * r_typ + skin, &per);
        let has_bodies = !self.bodies.is_empty();
        if has_bodies {
            let (p, b) = (&self.particles, &self.bodies);
            let from = BodyUnits {
                pos: &p.position,
                radius: &p.radius,
                body_of: &p.body,
                centre: &b.position,
                member_start: &b.member_start,
                member: &b.member,
                arm: &b.arm,
            };
            nb.units.gather(&from, skin, &per);
        } else {
            nb.grid.bin(&self.particles.position, &self.particles.radius, skin, &per, &mut nb.perm);
        }
        nb.block_of.clear();
        nb.block_of.extend(self.particles.position.iter().map(|&x| nb.blocks.block_of(x)));
        if self.cfg.sort_particles && has_bodies {
            // By unit (block of its centre, then unit cell): a body's sub-spheres together.
            nb.units.particle_order(&nb.blocks, &mut nb.perm2);
            nb.perm.clone_from(&nb.perm2);
        } else if self.cfg.sort_particles {
            // Final order: by block, then (level, cell) as binned — stable counting sort of the
            // grid order by block. Blocks become contiguous index ranges.
            let nbk = nb.blocks.n;
            let mut start = vec![0usize; nbk + 1];
            for &b in &nb.block_of {
                start[b as usize + 1] += 1;
            }
            for k in 0..nbk {
                start[k + 1] += start[k];
            }
            nb.perm2.clear();
            nb.perm2.resize(n, 0);
            for &old in &nb.perm {
                let b = nb.block_of[old as usize] as usize;
                nb.perm2[start[b]] = old;
                start[b] += 1;
            }
        }
        if self.cfg.sort_particles {
            nb.inv.resize(n, 0);
            for (k, &p) in nb.perm2.iter().enumerate() {
                nb.inv[p as usize] = k as u32;
            }
            let identity = nb.perm2.iter().enumerate().all(|(k, &p)| k as u32 == p);
            if !identity {
                self.particles.permute(&nb.perm2);
                let bo: Vec<u16> = nb.perm2.iter().map(|&o| nb.block_of[o as usize]).collect();
                nb.block_of = bo;
                for c in &mut nb.carried {
                    c.a = nb.inv[c.a as usize];
                    c.b = nb.inv[c.b as usize];
                }
                for m in &mut self.bodies.member {
                    *m = nb.inv[*m as usize];
                }
                if has_bodies {
                    // The bodies follow their sub-spheres (the particle order keeps a body's
                    // members together): both body passes then stream through memory instead
                    // of jumping to each body's spheres (they took a third of a clump run).
                    let b = &self.bodies;
                    let mut order: Vec<u32> = (0..b.len() as u32).collect();
                    order.sort_unstable_by_key(|&k| b.member[b.member_start[k as usize] as usize]);
                    if order.iter().enumerate().any(|(k, &b)| k as u32 != b) {
                        let new_of = self.bodies.permute(&order);
                        for body in &mut self.particles.body {
                            if *body != NO_BODY {
                                *body = new_of[*body as usize];
                            }
                        }
                    }
                }
                let mut wh = Vec::new();
                for sc in &mut self.scratch {
                    wh.append(&mut sc.hist);
                }
                for w in &mut wh {
                    w.particle = nb.inv[w.particle as usize];
                }
                wh.sort_unstable_by_key(|w| (w.wall, w.particle, w.feature));
                for w in wh {
                    self.scratch[w.particle as usize / PCHUNK].hist.push(w);
                }
            }
            if has_bodies {
                nb.units.remap(&nb.inv);
            } else {
                nb.grid.remap(&nb.inv);
            }
        } else {
            nb.inv.clear();
            nb.inv.extend(0..n as u32);
            if !has_bodies {
                nb.grid.remap(&nb.inv);
            }
        }
        let p = &self.particles;
        let inp = BuildInput {
            pos: &p.position,
            radius: &p.radius,
            inv_mass: &p.inv_mass,
            id: &p.id,
            material: &p.material,
            n_materials: self.materials.len(),
            block: &nb.block_of,
            units: has_bodies.then_some(&nb.units),
        };
        nb.list.build(&nb.grid, &inp, skin, &per, &nb.blocks);
        nb.list.attach_history(&nb.carried, n);
        nb.carried.clear();
        nb.x_build.clear();
        nb.x_build.extend_from_slice(&p.position);
        nb.valid = true;
        nb.builds += 1;
    }

    fn eval_forces(&mut self, update: bool, kick: bool) {
        match (self.fric, self.roll, self.cfg.model.limit_force) {
            (false, ROLL_NONE, false) => self.eval_impl::<false, ROLL_NONE, false>(update, kick),
            (false, ROLL_NONE, true) => self.eval_impl::<false, ROLL_NONE, true>(update, kick),
            (true, ROLL_NONE, false) => self.eval_impl::<true, ROLL_NONE, false>(update, kick),
            (true, ROLL_NONE, true) => self.eval_impl::<true, ROLL_NONE, true>(update, kick),
            (false, ROLL_CDT, false) => self.eval_impl::<false, ROLL_CDT, false>(update, kick),
            (false, ROLL_CDT, true) => self.eval_impl::<false, ROLL_CDT, true>(update, kick),
            (true, ROLL_CDT, false) => self.eval_impl::<true, ROLL_CDT, false>(update, kick),
            (true, ROLL_CDT, true) => self.eval_impl::<true, ROLL_CDT, true>(update, kick),
            (false, _, false) => self.eval_impl::<false, ROLL_EPSD2, false>(update, kick),
            (false, _, true) => self.eval_impl::<false, ROLL_EPSD2, true>(update, kick),
            (true, _, false) => self.eval_impl::<true, ROLL_EPSD2, false>(update, kick),
            (true, _, true) => self.eval_impl::<true, ROLL_EPSD2, true>(update, kick),
        }
    }

    fn eval_impl<const F: bool, const R: u8, const C: bool>(&mut self, update: bool, kick: bool) {
        let t = self.time();
        for w in &mut self.walls {
            w.set_time(t);
        }
        let saved = if update {
            None
        } else {
            Some((self.nb.list.shear.clone(), self.nb.list.roll.clone(), self.nb.list.has_hist.clone()))
        };
        assert!(self.nb.valid && self.nb.x_build.len() == self.particles.len(), "pair list out of date");
        debug_assert!(
            self.nb
                .list
                .pairs
                .iter()
                .all(|p| (p.a as usize) < self.particles.len() && (p.b as usize) < self.particles.len())
        );
        let threads = rayon::current_num_threads();
        // Path choice by size and thread count only: both paths run the same groups in the
        // same order per particle (see `neighbor::blocks`), so results are bit-identical.
        let par = threads > 1 && self.nb.list.pairs.len() > PAR_MIN_PAIRS;
        let par_particles = threads > 1 && self.particles.len() >= PAR_MIN_PARTICLES;
        let exclusive = self.cfg.exclusive_pool;
        let dt = self.cfg.dt;
        let t_start = std::time::Instant::now();
        let nchunks = self.ensure_scratch();
        let p = &mut self.particles;
        if !self.forces_zeroed {
            p.force.fill(DVec3::ZERO);
            p.torque.fill(DVec3::ZERO);
        }
        self.forces_zeroed = false;
        // Raw pointers to everything written during the evaluation (pair phases write forces,
        // torques and pair histories; the particle pass writes forces, torques, velocities,
        // angular velocities and its chunk's scratch). Disjointness is by construction: see
        // `PairCtx::run_group` and the chunk counter below.
        let fptr = SendPtr(p.force.as_mut_ptr());
        let tptr = SendPtr(p.torque.as_mut_ptr());
        let vptr = SendPtr(p.velocity.as_mut_ptr());
        let wptr = SendPtr(p.omega.as_mut_ptr());
        let scptr = SendPtr(self.scratch.as_mut_ptr());
        let n = p.position.len();
        let list = &mut self.nb.list;
        let ctx = PairCtx {
            x: &p.position,
            v: vptr.0,
            w: wptr.0,
            rad: &p.radius,
            coeffs: self.materials.coeffs(),
            shifts: &self.shifts,
            dt,
            force: fptr,
            torque: tptr,
            pairs: &list.pairs,
            consts: &list.consts,
            shear: SendPtr(list.shear.as_mut_ptr()),
            roll: SendPtr(list.roll.as_mut_ptr()),
            has_hist: SendPtr(list.has_hist.as_mut_ptr()),
            group_start: &list.group_start,
        };
        let phases = self.nb.blocks.phases();
        let (x, rad, mass, inv_mass, inv_inertia, mat) =
            (&p.position, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia, &p.material);
        let pbody = &p.body;
        let has_bodies = !self.bodies.is_empty();
        let walls = &self.walls;
        let materials = &self.materials;
        let gravity = self.cfg.gravity;
        let body = |c: usize,
                    force: &mut [DVec3],
                    torque: &mut [DVec3],
                    vel: &mut [DVec3],
                    om: &mut [DVec3],
                    sc: &mut ChunkScratch| {
            let base = c * PCHUNK;
            let ChunkScratch { contacts, hist, new_hist, .. } = sc;
            new_hist.clear();
            let mut cur = 0usize;
            // Walls first (per wall, then per particle: a plane is one dot product per particle)
            for (wi, wall) in walls.iter().enumerate() {
                let cf = materials.pair(mat[base], wall.material);
                for l in 0..force.len() {
                    let i = base + l;
                    let (xi, ri) = (x[i], rad[i]);
                    // One contact: find its history (both lists sorted by (wall, particle,
                    // feature)), apply the law, record the new state.
                    macro_rules! apply {
                        ($cf:expr, $ct:expr) => {{
                            let (cf, ct): (&contact::PairCoeffs, &WallContact) = ($cf, $ct);
                            let key = (wi as u32, i as u32, ct.feature);
                            while cur < hist.len() && (hist[cur].wall, hist[cur].particle, hist[cur].feature) < key {
                                cur += 1;
                            }
                            let (mut shear, mut roll) = (DVec3::ZERO, DVec3::ZERO);
                            if cur < hist.len() && (hist[cur].wall, hist[cur].particle, hist[cur].feature) == key {
                                shear = hist[cur].shear;
                                roll = hist[cur].roll;
                                cur += 1;
                            }
                            let (wf, wt) = contact::wall_contact::<F, R, C>(
                                cf,
                                ct.normal,
                                ct.overlap,
                                ri,
                                mass[i],
                                vel[l] - ct.velocity,
                                om[l],
                                dt,
                                &mut shear,
                                &mut roll,
                            );
                            force[l] += wf;
                            torque[l] += wt;
                            new_hist.push(WallState {
                                particle: i as u32,
                                wall: wi as u32,
                                feature: ct.feature,
                                shear,
                                roll,
                                overlap: ct.overlap,
                            });
                        }};
                    }
                    let cf = if mat[i] == mat[base] { cf } else { materials.pair(mat[i], wall.material) };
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
                            apply!(cf, &ct);
                        }
                    } else {
                        contacts.clear();
                        wall.contacts(xi, ri, contacts);
                        for ct in contacts.iter() {
                            apply!(cf, ct);
                        }
                    }
                }
            }
            // Gravity and the second half kick (sub-spheres: their body's, see `body_forces`).
            if has_bodies {
                for l in 0..force.len() {
                    let i = base + l;
                    if pbody[i] != NO_BODY {
                        continue;
                    }
                    let f = force[l] + gravity * mass[i];
                    force[l] = f;
                    if kick {
                        velocity_verlet::final_integrate(
                            dt,
                            &mut vel[l],
                            &mut om[l],
                            f,
                            torque[l],
                            inv_mass[i],
                            inv_inertia[i],
                        );
                    }
                }
            } else {
                for l in 0..force.len() {
                    let i = base + l;
                    let f = force[l] + gravity * mass[i];
                    force[l] = f;
                    if kick {
                        velocity_verlet::final_integrate(
                            dt,
                            &mut vel[l],
                            &mut om[l],
                            f,
                            torque[l],
                            inv_mass[i],
                            inv_inertia[i],
                        );
                    }
                }
            }
        };
        // SAFETY (both paths): chunk c covers particles c·PCHUNK.. of one chunk only, and is
        // taken by exactly one thread; the pair phases are over before the first chunk starts.
        let chunk = |c: usize| unsafe {
            let s = c * PCHUNK;
            let len = PCHUNK.min(n - s);
            body(
                c,
                std::slice::from_raw_parts_mut(fptr.get().add(s), len),
                std::slice::from_raw_parts_mut(tptr.get().add(s), len),
                std::slice::from_raw_parts_mut(vptr.get().add(s), len),
                std::slice::from_raw_parts_mut(wptr.get().add(s), len),
                &mut *scptr.get().add(c),
            )
        };
        let t_pairs;
        if (par || par_particles) && !exclusive {
            // Work-stealing variant (safe when several worlds share the pool): one parallel
            // iterator per phase, then over chunks.
            for (k, ph) in phases.into_iter().enumerate() {
                if k < 3 && ph.len() > 1 {
                    ph.into_par_iter().for_each(|g| unsafe { ctx.run_group::<F, R, C>(g) });
                } else {
                    for g in ph {
                        unsafe { ctx.run_group::<F, R, C>(g) };
                    }
                }
            }
            t_pairs = std::time::Instant::now();
            (0..nchunks).into_par_iter().for_each(|c| chunk(c));
        } else if par || par_particles {
            // One parallel region per evaluation: every thread takes groups of each phase from
            // a shared counter, spin barriers separate the phases, thread 0 runs the far group,
            // then chunks of the particle pass are taken the same way. Which thread runs what
            // does not change any result.
            let next: [AtomicUsize; 5] = Default::default();
            let barrier = SpinBarrier::new(threads);
            let mid = std::sync::Mutex::new(None);
            rayon::broadcast(|bc| {
                for (k, ph) in phases.iter().enumerate() {
                    if k == 3 {
                        if bc.index() == 0 {
                            for g in ph.clone() {
                                unsafe { ctx.run_group::<F, R, C>(g) };
                            }
                        }
                    } else {
                        loop {
                            let g = ph.start + next[k].fetch_add(1, Ordering::Relaxed);
                            if g >= ph.end {
                                break;
                            }
                            unsafe { ctx.run_group::<F, R, C>(g) };
                        }
                    }
                    barrier.wait();
                }
                if bc.index() == 0 {
                    *mid.lock().unwrap() = Some(std::time::Instant::now());
                }
                loop {
                    let c = next[4].fetch_add(1, Ordering::Relaxed);
                    if c >= nchunks {
                        break;
                    }
                    chunk(c);
                }
            });
            t_pairs = mid.into_inner().unwrap().unwrap_or_else(std::time::Instant::now);
        } else {
            for ph in phases {
                for g in ph {
                    unsafe { ctx.run_group::<F, R, C>(g) };
                }
            }
            t_pairs = std::time::Instant::now();
            for c in 0..nchunks {
                chunk(c);
            }
        }
        self.times.pairs += (t_pairs - t_start).as_secs_f64();
        self.times.particles += t_pairs.elapsed().as_secs_f64();
        if update {
            for sc in &mut self.scratch[..nchunks] {
                std::mem::swap(&mut sc.hist, &mut sc.new_hist);
            }
        } else if let Some((s, r, h)) = saved {
            self.nb.list.shear = s;
            self.nb.list.roll = r;
            self.nb.list.has_hist = h;
        }
    }

    /// Counts and the largest overlap of the current contacts (a pass over the pair list).
    pub fn contact_stats(&self) -> ContactStats {
        let p = &self.particles;
        let mut st = ContactStats::default();
        // (after a move by hand the list is stale until the next step: pairs are skipped)
        let pairs: &[Pair] = if self.nb.valid { &self.nb.list.pairs } else { &[] };
        for pr in pairs {
            let (a, b) = (pr.a as usize, pr.b as usize);
            let d = p.position[a] - p.position[b] + self.shifts[pr.shift as usize];
            let delta = p.radius[a] + p.radius[b] - d.length();
            if delta > 0.0 {
                st.pair_contacts += 1;
                st.max_overlap_fraction = st.max_overlap_fraction.max(delta / p.radius[a].min(p.radius[b]));
            }
        }
        for w in self.scratch.iter().flat_map(|s| s.hist.iter()) {
            st.wall_contacts += 1;
            st.max_overlap_fraction = st.max_overlap_fraction.max(w.overlap / p.radius[w.particle as usize]);
        }
        st
    }

    /// The guard: the first particle or body (smallest id) with a non-finite state, an overlap beyond
    /// `limits.max_overlap_fraction` of its radius (the smaller radius of the pair), or a speed
    /// beyond `limits.max_speed`. Cheap (one pass over particles and pairs); call it every N
    /// steps and stop the run (exit 1) on `Err`.
    pub fn check(&self, limits: &GuardLimits) -> Result<(), GuardViolation> {
        let p = &self.particles;
        let mut worst: Option<(u64, u8, GuardCause)> = None;
        let mut consider = |id: u64, rank: u8, cause: GuardCause| {
            let better = match &worst {
                None => true,
                Some((wid, wr, _)) => (id, rank) < (*wid, *wr),
            };
            if better {
                worst = Some((id, rank, cause));
            }
        };
        for i in 0..p.len() {
            let fields = [
                ("position", p.position[i]),
                ("velocity", p.velocity[i]),
                ("angular velocity", p.omega[i]),
                ("force", p.force[i]),
                ("torque", p.torque[i]),
            ];
            if let Some((name, _)) = fields.iter().find(|(_, v)| !v.is_finite()) {
                consider(p.id[i], 0, GuardCause::NonFinite { field: name });
                continue;
            }
            let s2 = p.velocity[i].length_squared();
            if s2 > limits.max_speed * limits.max_speed {
                consider(p.id[i], 2, GuardCause::Speed { speed: s2.sqrt(), limit: limits.max_speed });
            }
        }
        let bs = &self.bodies;
        for k in 0..bs.len() {
            let q = bs.orientation[k];
            let fields = [
                ("body position", bs.position[k]),
                ("body velocity", bs.velocity[k]),
                ("body angular velocity", bs.omega[k]),
                ("body angular momentum", bs.angmom[k]),
                ("body orientation", DVec3::new(q.x, q.y, q.z + q.w)),
                ("body force", bs.force[k]),
                ("body torque", bs.torque[k]),
            ];
            if let Some((name, _)) = fields.iter().find(|(_, v)| !v.is_finite()) {
                consider(bs.id[k], 0, GuardCause::NonFinite { field: name });
            }
        }
        let pairs: &[Pair] = if self.nb.valid { &self.nb.list.pairs } else { &[] };
        for pr in pairs {
            let (a, b) = (pr.a as usize, pr.b as usize);
            let d = p.position[a] - p.position[b] + self.shifts[pr.shift as usize];
            let delta = p.radius[a] + p.radius[b] - d.length();
            let frac = delta / p.radius[a].min(p.radius[b]);
            if frac > limits.max_overlap_fraction {
                let (id, partner) = if p.id[a] < p.id[b] { (p.id[a], p.id[b]) } else { (p.id[b], p.id[a]) };
                consider(
                    id,
                    1,
                    GuardCause::Overlap { fraction: frac, limit: limits.max_overlap_fraction, partner: Some(partner) },
                );
            }
        }
        for w in self.scratch.iter().flat_map(|s| s.hist.iter()) {
            let i = w.particle as usize;
            let frac = w.overlap / p.radius[i];
            if frac > limits.max_overlap_fraction {
                consider(
                    p.id[i],
                    1,
                    GuardCause::Overlap { fraction: frac, limit: limits.max_overlap_fraction, partner: None },
                );
            }
        }
        match worst {
            None => Ok(()),
            Some((id, _, cause)) => {
                let position = match p.id.iter().position(|&i| i == id) {
                    Some(i) if p.body[i] == NO_BODY => p.position[i],
                    Some(i) => bs.position[p.body[i] as usize],
                    None => bs.id.iter().position(|&i| i == id).map_or(DVec3::NAN, |k| bs.position[k]),
                };
                Err(GuardViolation { particle_id: id, time: self.time(), step: self.step, position, cause })
            }
        }
    }
}

/// A barrier that spins (the phases of one evaluation are short).
struct SpinBarrier {
    n: usize,
    count: AtomicUsize,
    generation: AtomicUsize,
}

impl SpinBarrier {
    fn new(n: usize) -> Self {
        SpinBarrier { n, count: AtomicUsize::new(0), generation: AtomicUsize::new(0) }
    }
    fn wait(&self) {
        let g = self.generation.load(Ordering::Acquire);
        if self.count.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.count.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
        } else {
            let mut spins = 0u32;
            while self.generation.load(Ordering::Acquire) == g {
                if spins < 1 << 12 {
                    std::hint::spin_loop();
                    spins += 1;
                } else {
                    std::thread::yield_now();
                }
            }
        }
    }
}

struct SendPtr<T>(*mut T);

impl<T> Clone for SendPtr<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for SendPtr<T> {}

impl<T> SendPtr<T> {
    /// The pointer (a method, so that closures capture the wrapper, not the raw field).
    #[inline(always)]
    fn get(self) -> *mut T {
        self.0
    }
}
// SAFETY: used only for disjoint writes, see `PairCtx::run_group`.
unsafe impl<T> Send for SendPtr<T> {}
unsafe impl<T> Sync for SendPtr<T> {}

/// Bodies per chunk of the parallel body passes.
const BODY_CHUNK: usize = 256;
/// Fewest bodies for which the body passes run in parallel.
const PAR_MIN_BODIES: usize = 1024;

/// `f(k)` for every body `k < n`, in parallel chunks when there are enough bodies and
/// threads. Each call must touch only body k's state (then the result is the same on any
/// thread count).
fn for_each_body(n: usize, f: impl Fn(usize) + Sync) {
    if rayon::current_num_threads() > 1 && n >= PAR_MIN_BODIES {
        (0..n.div_ceil(BODY_CHUNK)).into_par_iter().for_each(|c| {
            for k in c * BODY_CHUNK..((c + 1) * BODY_CHUNK).min(n) {
                f(k)
            }
        });
    } else {
        (0..n).for_each(f);
    }
}

// SAFETY: shared between the threads of one evaluation; all writes are disjoint (see run_group).
unsafe impl Sync for PairCtx<'_> {}

/// Everything the pair kernel reads, and raw pointers to what it writes.
struct PairCtx<'a> {
    x: &'a [DVec3],
    v: *mut DVec3,
    w: *mut DVec3,
    rad: &'a [f64],
    coeffs: &'a [contact::PairCoeffs],
    shifts: &'a [DVec3; 9],
    dt: f64,
    force: SendPtr<DVec3>,
    torque: SendPtr<DVec3>,
    pairs: &'a [Pair],
    consts: &'a [PairConst],
    shear: SendPtr<DVec3>,
    roll: SendPtr<DVec3>,
    has_hist: SendPtr<u8>,
    group_start: &'a [usize],
}

/// Pairs handled per batch: first a cheap distance pass that compacts the touching pairs
/// (no unpredictable branch), then the contact law on those only.
const BATCH: usize = 64;

/// Touching pairs of a batch, staged as columns.
struct Stage {
    k: [u32; BATCH],
    dx: [f64; BATCH],
    dy: [f64; BATCH],
    dz: [f64; BATCH],
    rsq: [f64; BATCH],
}

impl PairCtx<'_> {
    /// Forces of the pairs of group `g`, added straight into their particles.
    ///
    /// # Safety
    /// No other thread may at the same time run a group sharing a particle or a pair with `g`
    /// (guaranteed for groups of one phase, see `neighbor::blocks`); all pair indices are
    /// < the particle count (the list is rebuilt whenever it changes).
    #[inline(never)]
    unsafe fn run_group<const F: bool, const R: u8, const C: bool>(&self, g: usize) {
        let (s, e) = (self.group_start[g], self.group_start[g + 1]);
        let mut st = Stage { k: [0; BATCH], dx: [0.0; BATCH], dy: [0.0; BATCH], dz: [0.0; BATCH], rsq: [0.0; BATCH] };
        let mut base = s;
        while base < e {
            let m = BATCH.min(e - base);
            let nt = unsafe { self.distance_range::<F, R>(base, base + m, &mut st) };
            for t in 0..nt {
                unsafe { self.contact_one::<F, R, C>(&st, t) };
            }
            base += m;
        }
    }

    /// Distance test of pairs `from..to` (at most [`BATCH`]), staging the touching ones;
    /// returns how many. Resets the history of pairs that separated. Every pair is written to
    /// the next free slot and the count moves on only if it touches: no branch to mispredict.
    #[inline(always)]
    unsafe fn distance_range<const F: bool, const R: u8>(&self, from: usize, to: usize, st: &mut Stage) -> usize {
        let (x, rad) = (self.x, self.rad);
        let mut nt = 0;
        for k in from..to {
            unsafe {
                let pr = self.pairs.get_unchecked(k);
                let (a, b) = (pr.a as usize, pr.b as usize);
                let d = *x.get_unchecked(a) - *x.get_unchecked(b) + *self.shifts.get_unchecked(pr.shift as usize);
                let radsum = *rad.get_unchecked(a) + *rad.get_unchecked(b);
                let rsq = d.length_squared();
                let touch = rsq < radsum * radsum;
                *st.k.get_unchecked_mut(nt) = k as u32;
                *st.dx.get_unchecked_mut(nt) = d.x;
                *st.dy.get_unchecked_mut(nt) = d.y;
                *st.dz.get_unchecked_mut(nt) = d.z;
                *st.rsq.get_unchecked_mut(nt) = rsq;
                nt += touch as usize;
                self.history_flag::<F, R>(k, touch);
            }
        }
        nt
    }

    /// History of pairs that separated is reset; pairs that stay apart (has_hist = 0) cost one
    /// byte, not a 48-byte read-modify-write.
    #[inline(always)]
    unsafe fn history_flag<const F: bool, const R: u8>(&self, k: usize, touch: bool) {
        if F || R == ROLL_EPSD2 {
            unsafe {
                let hh = &mut *self.has_hist.0.add(k);
                if !touch && *hh != 0 {
                    *self.shear.0.add(k) = DVec3::ZERO;
                    *self.roll.0.add(k) = DVec3::ZERO;
                    *hh = 0;
                } else if touch {
                    *hh = 1;
                }
            }
        }
    }

    /// Staged touching pair `t`.
    #[inline(always)]
    unsafe fn contact_one<const F: bool, const R: u8, const C: bool>(&self, st: &Stage, t: usize) {
        unsafe {
            let k = *st.k.get_unchecked(t) as usize;
            let pr = self.pairs.get_unchecked(k);
            let pc = self.consts.get_unchecked(k);
            let (a, b) = (pr.a as usize, pr.b as usize);
            let d = V3::new(*st.dx.get_unchecked(t), *st.dy.get_unchecked(t), *st.dz.get_unchecked(t));
            let r = st.rsq.get_unchecked(t).sqrt();
            let (ra, rb) = (*self.rad.get_unchecked(a), *self.rad.get_unchecked(b));
            let en = d.scale(1.0f64.div(r));
            let delta = ra + rb - r;
            let sh = &mut *self.shear.0.add(k);
            let ro = &mut *self.roll.0.add(k);
            let (mut shv, mut rov) = (V3::from_d(*sh), V3::from_d(*ro));
            let pf = contact::pair_contact::<f64, F, R, C>(
                &Coeffs::of(self.coeffs.get_unchecked(pc.coeff as usize)),
                en,
                delta,
                ra,
                rb,
                pc.r_eff,
                pc.m_eff,
                V3::from_d(*self.v.add(a)) - V3::from_d(*self.v.add(b)),
                V3::from_d(*self.w.add(a)),
                V3::from_d(*self.w.add(b)),
                self.dt,
                &mut shv,
                &mut rov,
            );
            if F {
                *sh = shv.to_d();
            }
            if R == ROLL_EPSD2 {
                *ro = rov.to_d();
            }
            let (f, ti, tj) = (pf.force.to_d(), pf.torque_i.to_d(), pf.torque_j.to_d());
            *self.force.0.add(a) += f;
            *self.force.0.add(b) -= f;
            *self.torque.0.add(a) += ti;
            *self.torque.0.add(b) += tj;
        }
    }
}

/// Keeps the elements whose `keep` is true, in order.
fn retain<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut k = keep.iter();
    v.retain(|_| *k.next().expect("one flag per element"));
}
