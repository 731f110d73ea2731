//! The world: particles, walls, materials, neighbour list, and the step.
//!
//! One step ([`World::step`]), see [`crate::integrate::velocity_verlet`]:
//! 1. half kick + drift (parallel over particle chunks), largest displacement since the last
//!    neighbour build;
//! 2. neighbour rebuild if a particle moved more than skin/2 (or particles were added or
//!    removed): wrap positions, bin in the multi-level grid, sort particles by (level, cell),
//!    build the half pair list, carry contact histories over;
//! 3. pair forces. One thread: each pair adds its force and torques straight to its two
//!    particles, in pair order. Several threads: each pair writes its own slot (parallel over
//!    pair chunks), then each particle sums the slots of its pairs **in pair order** — the
//!    same additions in the same order as the one-thread path, hence bit-identical results;
//! 4. per particle (parallel): wall contacts (in wall, then feature-key order), gravity,
//!    second half kick.
//!
//! Determinism: no float reduction depends on the thread count (sums are per particle in a
//! fixed order; the kinetic energy sums fixed chunks in chunk order; maxima are exact).

use glam::DVec3;
use rayon::prelude::*;

use crate::contact::{self, ContactModel, MaterialTable, PairForce, RollingModel, ROLL_CDT, ROLL_EPSD2, ROLL_NONE};
use crate::guard::{GuardCause, GuardLimits, GuardViolation};
use crate::integrate::velocity_verlet;
use crate::neighbor::pair_list::BuildInput;
use crate::neighbor::{Carried, MultiLevelGrid, Pair, PairList, Periodicity};
use crate::particle::{ParticleInit, ParticleSet};
use crate::wall::{Wall, WallContact};

/// Particles per chunk of the per-particle passes (fixed: results do not depend on it).
const PCHUNK: usize = 512;
/// Pairs per chunk of the parallel pair pass.
const KCHUNK: usize = 2048;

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

#[derive(Default)]
struct ChunkScratch {
    contacts: Vec<WallContact>,
    new_hist: Vec<WallState>,
    max_d2: f64,
}

#[derive(Default)]
struct Neighbors {
    grid: MultiLevelGrid,
    list: PairList,
    x_build: Vec<DVec3>,
    perm: Vec<u32>,
    inv: Vec<u32>,
    carried: Vec<Carried>,
    /// The list matches the particles (no add/remove since the last build).
    valid: bool,
    incidence: bool,
    builds: u64,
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

/// A DEM world of spheres.
pub struct World {
    cfg: WorldConfig,
    materials: MaterialTable,
    particles: ParticleSet,
    walls: Vec<Wall>,
    nb: Neighbors,
    wall_hist: Vec<WallState>,
    scratch: Vec<ChunkScratch>,
    slots: Vec<PairForce>,
    step: u64,
    forces_ready: bool,
    shifts: [DVec3; 9],
    fric: bool,
    roll: u8,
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
            shifts: cfg.periodic.shift_table(),
            cfg,
            materials,
            particles: ParticleSet::default(),
            walls: Vec::new(),
            nb: Neighbors::default(),
            wall_hist: Vec::new(),
            scratch: Vec::new(),
            slots: Vec::new(),
            step: 0,
            forces_ready: false,
            fric,
            roll,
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
    /// Walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        self.step
    }
    /// Simulated time = steps · dt.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.cfg.dt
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
            self.nb.list.pairs.iter().position(|p| ids[p.a as usize] == lo && ids[p.b as usize] == hi)
                .map(|k| (self.nb.list.shear[k] * sign, self.nb.list.roll[k] * sign))
        } else {
            self.nb.carried.iter().find(|c| ids[c.a as usize] == lo && ids[c.b as usize] == hi)
                .map(|c| (c.shear * sign, c.roll * sign))
        }
    }

    /// Ids of the listed pairs (smaller id first), in list order.
    pub fn listed_pair_ids(&self) -> Vec<(u64, u64)> {
        let ids = &self.particles.id;
        self.nb.list.pairs.iter().map(|p| (ids[p.a as usize], ids[p.b as usize])).collect()
    }

    /// Current particle–wall contact states (sorted by particle, wall, feature).
    pub fn wall_contacts(&self) -> &[WallState] {
        &self.wall_hist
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
        self.invalidate_list();
        let rho = self.materials.material(p.material).density;
        self.particles.push(&p, rho);
        self.particles.len() - 1
    }

    /// Add many particles.
    pub fn add_particles(&mut self, ps: &[ParticleInit]) {
        for p in ps {
            self.add_particle(*p);
        }
    }

    /// Fix particle `index` in space (infinite mass and inertia; it still feels no force).
    pub fn set_fixed(&mut self, index: usize) {
        self.particles.inv_mass[index] = 0.0;
        self.particles.inv_inertia[index] = 0.0;
        self.particles.velocity[index] = DVec3::ZERO;
        self.particles.omega[index] = DVec3::ZERO;
        self.invalidate_list(); // m* of its pairs changes
    }

    /// Lock the rotation of particle `index` (infinite moment of inertia).
    pub fn lock_rotation(&mut self, index: usize) {
        self.particles.inv_inertia[index] = 0.0;
        self.particles.omega[index] = DVec3::ZERO;
    }

    /// Move particle `index` (the neighbour list is rebuilt before the next force evaluation).
    pub fn set_position(&mut self, index: usize, x: DVec3) {
        self.particles.position[index] = x;
        self.invalidate_list();
    }

    /// Remove the particles whose ids are in `ids`; survivors keep their order, their
    /// contact histories follow them. Returns how many were removed.
    pub fn remove_ids(&mut self, ids: &[u64]) -> usize {
        let set: std::collections::HashSet<u64> = ids.iter().copied().collect();
        let keep: Vec<bool> = self.particles.id.iter().map(|i| !set.contains(i)).collect();
        self.remove_where_mask(&keep)
    }

    /// Remove the particles for which `remove(index)` is true (same guarantees as [`Self::remove_ids`]).
    pub fn remove_where(&mut self, mut remove: impl FnMut(usize) -> bool) -> usize {
        let keep: Vec<bool> = (0..self.particles.len()).map(|i| !remove(i)).collect();
        self.remove_where_mask(&keep)
    }

    fn remove_where_mask(&mut self, keep: &[bool]) -> usize {
        let removed = keep.iter().filter(|k| !**k).count();
        if removed == 0 {
            return 0;
        }
        self.invalidate_list();
        let map = self.particles.retain(keep);
        self.nb.carried.retain_mut(|c| {
            let (a, b) = (map[c.a as usize], map[c.b as usize]);
            c.a = a;
            c.b = b;
            a != u32::MAX && b != u32::MAX
        });
        self.wall_hist.retain_mut(|w| {
            w.particle = map[w.particle as usize];
            w.particle != u32::MAX
        });
        removed
    }

    fn invalidate_list(&mut self) {
        if self.nb.valid {
            self.nb.list.extract_history(&mut self.nb.carried);
            self.nb.valid = false;
        }
    }

    /// Kinetic energy (translational + rotational), summed over fixed chunks in chunk order.
    pub fn kinetic_energy(&self) -> f64 {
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
            self.forces_ready = true;
        }
        let max_d2 = self.initial_integrate();
        self.step += 1;
        let half_skin = 0.5 * self.cfg.skin;
        if !self.nb.valid || max_d2 > half_skin * half_skin {
            self.rebuild();
        }
        self.eval_forces(true, true);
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
        let (force, torque, inv_mass, inv_inertia) = (&p.force, &p.torque, &p.inv_mass, &p.inv_inertia);
        let x_build = &self.nb.x_build;
        let valid = self.nb.valid && x_build.len() == p.position.len();
        let body = |c: usize, pos: &mut [DVec3], vel: &mut [DVec3], om: &mut [DVec3], sc: &mut ChunkScratch| {
            let s = c * PCHUNK;
            let e = s + pos.len();
            let xb = if valid { Some(&x_build[s..e]) } else { None };
            sc.max_d2 = velocity_verlet::initial_integrate(dt, pos, vel, om, &force[s..e], &torque[s..e], &inv_mass[s..e], &inv_inertia[s..e], xb);
        };
        if rayon::current_num_threads() > 1 && nchunks > 1 {
            (p.position.par_chunks_mut(PCHUNK), p.velocity.par_chunks_mut(PCHUNK), p.omega.par_chunks_mut(PCHUNK), self.scratch[..nchunks].par_iter_mut())
                .into_par_iter()
                .enumerate()
                .for_each(|(c, (pos, vel, om, sc))| body(c, pos, vel, om, sc));
        } else {
            let it = p.position.chunks_mut(PCHUNK).zip(p.velocity.chunks_mut(PCHUNK)).zip(p.omega.chunks_mut(PCHUNK)).zip(self.scratch[..nchunks].iter_mut());
            for (c, (((pos, vel), om), sc)) in it.enumerate() {
                body(c, pos, vel, om, sc);
            }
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
        let n = self.particles.len();
        let nb = &mut self.nb;
        nb.grid.bin(&self.particles.position, &self.particles.radius, self.cfg.skin, &per, &mut nb.perm);
        let identity = nb.perm.iter().enumerate().all(|(k, &p)| k as u32 == p);
        if self.cfg.sort_particles {
            nb.grid.apply_sort();
        }
        if self.cfg.sort_particles && !identity {
            self.particles.permute(&nb.perm);
            nb.inv.resize(n, 0);
            for (k, &p) in nb.perm.iter().enumerate() {
                nb.inv[p as usize] = k as u32;
            }
            for c in &mut nb.carried {
                c.a = nb.inv[c.a as usize];
                c.b = nb.inv[c.b as usize];
            }
            for w in &mut self.wall_hist {
                w.particle = nb.inv[w.particle as usize];
            }
            self.wall_hist.sort_unstable_by_key(|w| (w.particle, w.wall, w.feature));
        }
        let p = &self.particles;
        let inp = BuildInput {
            pos: &p.position,
            radius: &p.radius,
            inv_mass: &p.inv_mass,
            id: &p.id,
            material: &p.material,
            n_materials: self.materials.len(),
        };
        nb.list.build(&nb.grid, &inp, self.cfg.skin, &per);
        nb.list.attach_history(&nb.carried, n);
        nb.carried.clear();
        nb.x_build.clear();
        nb.x_build.extend_from_slice(&p.position);
        nb.valid = true;
        nb.incidence = false;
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
        let saved = if update { None } else { Some((self.nb.list.shear.clone(), self.nb.list.roll.clone())) };
        let threads = rayon::current_num_threads();
        // Path choice by size and thread count only: both paths add the same terms in the
        // same order, so the results are bit-identical whichever is taken.
        let par = threads > 1 && self.nb.list.pairs.len() > KCHUNK;
        let par_particles = threads > 1 && self.particles.len() > PCHUNK;
        let dt = self.cfg.dt;
        let coeffs = self.materials.coeffs();
        let shifts = &self.shifts;
        {
            let p = &mut self.particles;
            let (x, v, w, rad) = (&p.position, &p.velocity, &p.omega, &p.radius);
            let list = &mut self.nb.list;
            if par {
                if !self.nb.incidence {
                    list.build_incidence(p.id.len());
                    self.nb.incidence = true;
                }
                self.slots.resize(list.pairs.len(), PairForce::default());
                (list.pairs.par_chunks(KCHUNK), list.shear.par_chunks_mut(KCHUNK), list.roll.par_chunks_mut(KCHUNK), self.slots.par_chunks_mut(KCHUNK))
                    .into_par_iter()
                    .for_each(|(pairs, shear, roll, slots)| {
                        for k in 0..pairs.len() {
                            slots[k] = pair_eval::<F, R, C>(&pairs[k], x, v, w, rad, coeffs, shifts, dt, &mut shear[k], &mut roll[k])
                                .unwrap_or_default();
                        }
                    });
            } else {
                let (force, torque) = (&mut p.force, &mut p.torque);
                force.fill(DVec3::ZERO);
                torque.fill(DVec3::ZERO);
                for k in 0..list.pairs.len() {
                    let pr = &list.pairs[k];
                    if let Some(pf) = pair_eval::<F, R, C>(pr, x, v, w, rad, coeffs, shifts, dt, &mut list.shear[k], &mut list.roll[k]) {
                        let (a, b) = (pr.a as usize, pr.b as usize);
                        force[a] += pf.force;
                        force[b] -= pf.force;
                        torque[a] += pf.torque_i;
                        torque[b] += pf.torque_j;
                    }
                }
            }
        }
        // Per-particle pass: gather, walls, gravity, final kick.
        let nchunks = self.ensure_scratch();
        let p = &mut self.particles;
        let (x, rad, mass, inv_mass, inv_inertia, mat) = (&p.position, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia, &p.material);
        let walls = &self.walls;
        let old_hist = &self.wall_hist;
        let slots = &self.slots;
        let list = &self.nb.list;
        let materials = &self.materials;
        let gravity = self.cfg.gravity;
        let body = |c: usize, force: &mut [DVec3], torque: &mut [DVec3], vel: &mut [DVec3], om: &mut [DVec3], sc: &mut ChunkScratch| {
                let base = c * PCHUNK;
                sc.new_hist.clear();
                let mut cur = old_hist.partition_point(|h| (h.particle as usize) < base);
                for l in 0..force.len() {
                    let i = base + l;
                    let (mut f, mut tq) = if par {
                        let mut f = DVec3::ZERO;
                        let mut tq = DVec3::ZERO;
                        for &e in &list.inc[list.inc_start[i] as usize..list.inc_start[i + 1] as usize] {
                            let s = &slots[(e >> 1) as usize];
                            if e & 1 == 0 {
                                f += s.force;
                                tq += s.torque_i;
                            } else {
                                f -= s.force;
                                tq += s.torque_j;
                            }
                        }
                        (f, tq)
                    } else {
                        (force[l], torque[l])
                    };
                    for (wi, wall) in walls.iter().enumerate() {
                        sc.contacts.clear();
                        wall.contacts(x[i], rad[i], &mut sc.contacts);
                        if sc.contacts.is_empty() {
                            continue;
                        }
                        let cf = materials.pair(mat[i], wall.material);
                        for ct in &sc.contacts {
                            let key = (i as u32, wi as u32, ct.feature);
                            while cur < old_hist.len() && (old_hist[cur].particle, old_hist[cur].wall, old_hist[cur].feature) < key {
                                cur += 1;
                            }
                            let (mut shear, mut roll) = (DVec3::ZERO, DVec3::ZERO);
                            if cur < old_hist.len() && (old_hist[cur].particle, old_hist[cur].wall, old_hist[cur].feature) == key {
                                shear = old_hist[cur].shear;
                                roll = old_hist[cur].roll;
                                cur += 1;
                            }
                            let (wf, wt) = contact::wall_contact::<F, R, C>(
                                cf, ct.normal, ct.overlap, rad[i], mass[i], vel[l] - ct.velocity, om[l], dt, &mut shear, &mut roll,
                            );
                            f += wf;
                            tq += wt;
                            sc.new_hist.push(WallState { particle: i as u32, wall: wi as u32, feature: ct.feature, shear, roll, overlap: ct.overlap });
                        }
                    }
                    f += gravity * mass[i];
                    force[l] = f;
                    torque[l] = tq;
                    if kick {
                        velocity_verlet::final_integrate(dt, &mut vel[l], &mut om[l], f, tq, inv_mass[i], inv_inertia[i]);
                    }
                }
            };
        if par_particles {
            (p.force.par_chunks_mut(PCHUNK), p.torque.par_chunks_mut(PCHUNK), p.velocity.par_chunks_mut(PCHUNK), p.omega.par_chunks_mut(PCHUNK), self.scratch[..nchunks].par_iter_mut())
                .into_par_iter()
                .enumerate()
                .for_each(|(c, (f, t, v, o, s))| body(c, f, t, v, o, s));
        } else {
            let it = p.force.chunks_mut(PCHUNK).zip(p.torque.chunks_mut(PCHUNK)).zip(p.velocity.chunks_mut(PCHUNK)).zip(p.omega.chunks_mut(PCHUNK)).zip(self.scratch[..nchunks].iter_mut());
            for (c, ((((f, t), v), o), s)) in it.enumerate() {
                body(c, f, t, v, o, s);
            }
        }
        if update {
            self.wall_hist.clear();
            for sc in &self.scratch[..nchunks] {
                self.wall_hist.extend_from_slice(&sc.new_hist);
            }
        } else if let Some((s, r)) = saved {
            self.nb.list.shear = s;
            self.nb.list.roll = r;
        }
    }

    /// Counts and the largest overlap of the current contacts (a pass over the pair list).
    pub fn contact_stats(&self) -> ContactStats {
        let p = &self.particles;
        let mut st = ContactStats::default();
        for pr in &self.nb.list.pairs {
            let (a, b) = (pr.a as usize, pr.b as usize);
            let d = p.position[a] - p.position[b] + self.shifts[pr.shift as usize];
            let delta = p.radius[a] + p.radius[b] - d.length();
            if delta > 0.0 {
                st.pair_contacts += 1;
                st.max_overlap_fraction = st.max_overlap_fraction.max(delta / p.radius[a].min(p.radius[b]));
            }
        }
        for w in &self.wall_hist {
            st.wall_contacts += 1;
            st.max_overlap_fraction = st.max_overlap_fraction.max(w.overlap / p.radius[w.particle as usize]);
        }
        st
    }

    /// The guard: the first particle (smallest id) with a non-finite state, an overlap beyond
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
            let fields = [("position", p.position[i]), ("velocity", p.velocity[i]), ("angular velocity", p.omega[i]), ("force", p.force[i]), ("torque", p.torque[i])];
            if let Some((name, _)) = fields.iter().find(|(_, v)| !v.is_finite()) {
                consider(p.id[i], 0, GuardCause::NonFinite { field: name });
                continue;
            }
            let s2 = p.velocity[i].length_squared();
            if s2 > limits.max_speed * limits.max_speed {
                consider(p.id[i], 2, GuardCause::Speed { speed: s2.sqrt(), limit: limits.max_speed });
            }
        }
        for pr in &self.nb.list.pairs {
            let (a, b) = (pr.a as usize, pr.b as usize);
            let d = p.position[a] - p.position[b] + self.shifts[pr.shift as usize];
            let delta = p.radius[a] + p.radius[b] - d.length();
            let frac = delta / p.radius[a].min(p.radius[b]);
            if frac > limits.max_overlap_fraction {
                let (id, partner) = if p.id[a] < p.id[b] { (p.id[a], p.id[b]) } else { (p.id[b], p.id[a]) };
                consider(id, 1, GuardCause::Overlap { fraction: frac, limit: limits.max_overlap_fraction, partner: Some(partner) });
            }
        }
        for w in &self.wall_hist {
            let i = w.particle as usize;
            let frac = w.overlap / p.radius[i];
            if frac > limits.max_overlap_fraction {
                consider(p.id[i], 1, GuardCause::Overlap { fraction: frac, limit: limits.max_overlap_fraction, partner: None });
            }
        }
        match worst {
            None => Ok(()),
            Some((id, _, cause)) => Err(GuardViolation { particle_id: id, time: self.time(), step: self.step, cause }),
        }
    }
}

/// Evaluate one listed pair; `None` (and history reset) when not touching.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_eval<const F: bool, const R: u8, const C: bool>(
    pr: &Pair,
    x: &[DVec3],
    v: &[DVec3],
    w: &[DVec3],
    rad: &[f64],
    coeffs: &[contact::PairCoeffs],
    shifts: &[DVec3; 9],
    dt: f64,
    shear: &mut DVec3,
    roll: &mut DVec3,
) -> Option<PairForce> {
    let (a, b) = (pr.a as usize, pr.b as usize);
    let d = x[a] - x[b] + shifts[pr.shift as usize];
    let (ra, rb) = (rad[a], rad[b]);
    let radsum = ra + rb;
    let rsq = d.length_squared();
    if rsq >= radsum * radsum {
        if F {
            *shear = DVec3::ZERO;
        }
        if R == ROLL_EPSD2 {
            *roll = DVec3::ZERO;
        }
        return None;
    }
    let r = rsq.sqrt();
    let en = d * (1.0 / r);
    let delta = radsum - r;
    Some(contact::pair_contact::<F, R, C>(
        &coeffs[pr.coeff as usize],
        en,
        delta,
        ra,
        rb,
        pr.r_eff,
        pr.m_eff,
        v[a] - v[b],
        w[a],
        w[b],
        dt,
        shear,
        roll,
    ))
}
