//! The world: particles, bodies, walls, materials, the neighbour list, and the step.
//!
//! [`World::step`] is the table of contents of a step (see
//! [`crate::integrate::velocity_verlet`] for the order); each stage lives with its concept:
//! 1. half kick + drift of the spheres (here, parallel over particle chunks), then of the
//!    rigid bodies, which place their sub-spheres ([`crate::integrate::rigid_pass`]); the
//!    largest displacement since the last neighbour build;
//! 2. the neighbour rebuild if a particle moved more than its own half skin (skin/2, or more for
//!    a sphere, free or a body's, that was fast at the last build, see
//!    [`crate::neighbor::rebuild`]) or the particles changed
//!    ([`crate::neighbor::rebuild`]; particles added or removed between steps keep the list:
//!    `World::list_added`, `PairList::drop_removed`);
//! 3. the force evaluation: the pair pass ([`crate::contact::pair_pass`]) in a fixed sequence
//!    of phases whose groups touch disjoint particles, then per chunk of particles the wall
//!    pass ([`crate::wall::pass`]), gravity and the second half kick; on the schedules of
//!    [`crate::parallel`];
//! 4. the bodies sum their sub-spheres' forces and do their second half kick
//!    ([`crate::integrate::rigid_pass`]).
//!
//! The guard ([`World::check`]) is in [`crate::guard`], save and restore in
//! [`crate::snapshot`].
//!
//! Determinism: no float reduction depends on the thread count (sums are per particle in a
//! fixed order; the kinetic energy sums fixed chunks in chunk order; maxima are exact).

mod population;

use std::time::Instant;

use glam::DVec3;
use rayon::prelude::*;

use crate::body::{BodySet, NO_BODY};
use crate::contact::pair_pass::PairPass;
use crate::contact::{ContactModel, MaterialTable, ROLL_CDT, ROLL_EPSD2, ROLL_NONE, RollingModel};
use crate::integrate::{rigid_pass, velocity_verlet};
use crate::neighbor::rebuild::{BuildSettings, Neighbors};
use crate::neighbor::{Pair, Periodicity};
use crate::parallel::{self, PAR_MIN_PARTICLES, PCHUNK, Schedule, SendPtr};
use crate::particle::ParticleSet;
use crate::wall::pass::{ChunkScratch, WallPass};
use crate::wall::{Wall, WallShape, WallState};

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
    /// a displacement beyond a particle's own half skin.
    pub forced_rebuilds: u64,
}

/// A DEM world of spheres.
// The state fields are crate-visible for `crate::snapshot` (save and restore).
pub struct World {
    pub(crate) times: StageTimes,
    pub(crate) cfg: WorldConfig,
    pub(crate) materials: MaterialTable,
    pub(crate) particles: ParticleSet,
    /// Rigid bodies; empty in a sphere-only world, which then runs none of the body code.
    pub(crate) bodies: BodySet,
    pub(crate) walls: Vec<Wall>,
    pub(crate) nb: Neighbors,
    pub(crate) scratch: Vec<ChunkScratch>,
    pub(crate) step: u64,
    pub(crate) forces_ready: bool,
    pub(crate) shifts: [DVec3; 9],
    fric: bool,
    roll: u8,
    pub(crate) forces_zeroed: bool,
    /// Per particle, bit w set when custom wall w (w < 64) may touch it before the next
    /// neighbour build ([`Wall::may_touch`]); the wall pass skips the others. Empty (or of
    /// another length): not known, every particle is tested.
    pub(crate) wall_near: Vec<u64>,
}

/// What a force evaluation is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Evaluation {
    /// The forces of the state as it stands, before the first step or after a change between
    /// steps: the pair histories are left as they were (LIGGGHTS' setup) and nothing is kicked.
    Setup,
    /// The end of a step: the histories advance and the second half kick follows.
    Step,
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
            wall_near: Vec::new(),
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
        self.wall_near.clear();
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
        self.wall_contact_states().copied().collect()
    }

    /// The current particle–wall contact states, in the order of [`Self::wall_contacts`],
    /// without copying them.
    pub fn wall_contact_states(&self) -> impl Iterator<Item = &WallState> {
        self.scratch.iter().flat_map(|sc| sc.hist.iter())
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

    fn invalidate_list(&mut self) {
        self.nb.invalidate();
    }

    /// What a neighbour build reads of the settings.
    fn build_settings(&self) -> BuildSettings {
        BuildSettings {
            periodic: self.cfg.periodic,
            skin: self.cfg.skin,
            sort_particles: self.cfg.sort_particles,
            n_materials: self.materials.len(),
            dt: self.cfg.dt,
        }
    }

    /// Rebuild the neighbour list now (normally automatic).
    pub fn rebuild(&mut self) {
        self.ensure_scratch();
        let s = self.build_settings();
        self.nb.rebuild(s, &mut self.particles, &mut self.bodies, &mut self.scratch);
        self.wall_near.clear();
    }

    /// Lists the pairs of the particles from `first` on, just added (see
    /// [`Neighbors::list_added`]).
    fn list_added(&mut self, first: usize) {
        let s = self.build_settings();
        self.nb.list_added(s, &self.particles, first);
        if self.nb.valid && self.wall_near.len() == first {
            let near: Vec<u64> = (first..self.particles.len()).map(|i| self.walls_near(i)).collect();
            self.wall_near.extend(near);
        } else {
            self.wall_near.clear();
        }
    }

    /// Which custom walls may touch particle `i` before the next neighbour build (bit w for wall
    /// w; walls from 64 on are always tested): from its position at the last build, which it
    /// stays within its own half skin of until then, with room for rounding.
    fn walls_near(&self, i: usize) -> u64 {
        let margin = self.nb.half_skin[i] * (1.0 + 1e-9) + 1e-9;
        let (x, r) = (self.nb.x_build[i], self.particles.radius[i]);
        self.walls
            .iter()
            .take(64)
            .enumerate()
            .fold(0, |bits, (w, wall)| bits | (u64::from(wall.may_touch(x, r, margin)) << w))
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
            self.eval_forces(Evaluation::Setup);
            if !self.bodies.is_empty() {
                rigid_pass::sum_forces(&mut self.bodies, &mut self.particles, self.cfg.dt, self.cfg.gravity, false);
            }
            self.forces_ready = true;
        }
        let t0 = Instant::now();
        let max_d2 = self.initial_integrate();
        self.step += 1;
        let t1 = Instant::now();
        self.times.integrate += (t1 - t0).as_secs_f64();
        // max_d2: the largest squared displacement in units of each particle's own half skin
        if !self.nb.valid || max_d2 > 1.0 {
            self.times.forced_rebuilds += u64::from(!self.nb.valid);
            self.rebuild();
            self.times.rebuild += t1.elapsed().as_secs_f64();
        }
        self.eval_forces(Evaluation::Step);
        if !self.bodies.is_empty() {
            let t2 = Instant::now();
            rigid_pass::sum_forces(&mut self.bodies, &mut self.particles, self.cfg.dt, self.cfg.gravity, true);
            self.times.bodies += t2.elapsed().as_secs_f64();
        }
    }

    pub(crate) fn ensure_scratch(&mut self) -> usize {
        let nchunks = self.particles.len().div_ceil(PCHUNK);
        if self.scratch.len() < nchunks {
            self.scratch.resize_with(nchunks, ChunkScratch::default);
        }
        nchunks
    }

    /// Half kick and drift of every particle (and body); returns the largest squared
    /// displacement of a particle since the last neighbour build (0 when the list is stale).
    fn initial_integrate(&mut self) -> f64 {
        let nchunks = self.ensure_scratch();
        let dt = self.cfg.dt;
        let p = &mut self.particles;
        let (inv_mass, inv_inertia) = (&p.inv_mass, &p.inv_inertia);
        let x_build = &self.nb.x_build;
        let half_skin = &self.nb.half_skin;
        // with bodies, the displacement is measured after the body pass has placed the sub-spheres
        let valid = self.nb.valid && x_build.len() == p.position.len() && self.bodies.is_empty();
        // the body pass places every sub-sphere: without free spheres there is nothing to drift
        let drift = self.bodies.member.len() < p.position.len();
        let drift_chunk = |c: usize,
                           pos: &mut [DVec3],
                           vel: &mut [DVec3],
                           om: &mut [DVec3],
                           f: &mut [DVec3],
                           t: &mut [DVec3],
                           sc: &mut ChunkScratch| {
            let s = c * PCHUNK;
            let e = s + pos.len();
            let xb = if valid { Some((&x_build[s..e], &half_skin[s..e])) } else { None };
            if drift {
                sc.max_d2 =
                    velocity_verlet::initial_integrate(dt, pos, vel, om, f, t, &inv_mass[s..e], &inv_inertia[s..e], xb);
            }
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
                .for_each(|(c, (pos, vel, om, f, t, sc))| drift_chunk(c, pos, vel, om, f, t, sc));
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
                drift_chunk(c, pos, vel, om, f, t, sc);
            }
        }
        self.forces_zeroed = true;
        if self.bodies.is_empty() {
            return self.scratch[..nchunks].iter().fold(0.0f64, |m, s| m.max(s.max_d2));
        }
        let (xb, h) = (&self.nb.x_build, &self.nb.half_skin);
        let valid = self.nb.valid && xb.len() == self.particles.len();
        let from_build = valid.then_some((&xb[..], &h[..]));
        let members_d2 =
            rigid_pass::initial_integrate(&mut self.bodies, &mut self.particles, dt, self.cfg.periodic, from_build);
        let x = &self.particles.position;
        if !valid {
            return 0.0;
        }
        if self.bodies.member.len() == x.len() {
            return members_d2; // no free sphere
        }
        // the free spheres too, in a pass over all: an exact maximum, the same on any thread count
        let d2 = |((x, y), h): ((&DVec3, &DVec3), &f64)| (*x - *y).length_squared() / (h * h);
        if rayon::current_num_threads() > 1 && x.len() >= PAR_MIN_PARTICLES {
            x.par_iter().zip(xb).zip(h).map(d2).reduce(|| 0.0, f64::max)
        } else {
            x.iter().zip(xb).zip(h).map(d2).fold(0.0, f64::max)
        }
    }

    /// The force evaluation, monomorphised for the contact options in use (friction, rolling
    /// model, force limit), so that the kernels carry no branch on them.
    fn eval_forces(&mut self, ev: Evaluation) {
        match (self.fric, self.roll, self.cfg.model.limit_force) {
            (false, ROLL_NONE, false) => self.eval_impl::<false, ROLL_NONE, false>(ev),
            (false, ROLL_NONE, true) => self.eval_impl::<false, ROLL_NONE, true>(ev),
            (true, ROLL_NONE, false) => self.eval_impl::<true, ROLL_NONE, false>(ev),
            (true, ROLL_NONE, true) => self.eval_impl::<true, ROLL_NONE, true>(ev),
            (false, ROLL_CDT, false) => self.eval_impl::<false, ROLL_CDT, false>(ev),
            (false, ROLL_CDT, true) => self.eval_impl::<false, ROLL_CDT, true>(ev),
            (true, ROLL_CDT, false) => self.eval_impl::<true, ROLL_CDT, false>(ev),
            (true, ROLL_CDT, true) => self.eval_impl::<true, ROLL_CDT, true>(ev),
            (false, _, false) => self.eval_impl::<false, ROLL_EPSD2, false>(ev),
            (false, _, true) => self.eval_impl::<false, ROLL_EPSD2, true>(ev),
            (true, _, false) => self.eval_impl::<true, ROLL_EPSD2, false>(ev),
            (true, _, true) => self.eval_impl::<true, ROLL_EPSD2, true>(ev),
        }
    }

    fn eval_impl<const F: bool, const R: u8, const C: bool>(&mut self, ev: Evaluation) {
        let t = self.time();
        for w in &mut self.walls {
            w.set_time(t);
        }
        // a setup evaluation must leave the pair histories as they were: a copy to put back
        let saved = (ev == Evaluation::Setup)
            .then(|| (self.nb.list.shear.clone(), self.nb.list.roll.clone(), self.nb.list.has_hist.clone()));
        assert!(self.nb.valid && self.nb.x_build.len() == self.particles.len(), "pair list out of date");
        let custom_walls = self.walls.iter().any(|w| matches!(w.shape, WallShape::Custom(_)));
        if custom_walls && self.wall_near.len() != self.particles.len() {
            self.wall_near = (0..self.particles.len()).map(|i| self.walls_near(i)).collect();
        }
        debug_assert!(
            self.nb
                .list
                .pairs
                .iter()
                .all(|p| (p.a as usize) < self.particles.len() && (p.b as usize) < self.particles.len())
        );
        let schedule = Schedule::choose(self.nb.list.pairs.len(), self.particles.len(), self.cfg.exclusive_pool);
        let dt = self.cfg.dt;
        let t_start = Instant::now();
        let nchunks = self.ensure_scratch();
        let p = &mut self.particles;
        if !self.forces_zeroed {
            p.force.fill(DVec3::ZERO);
            p.torque.fill(DVec3::ZERO);
        }
        self.forces_zeroed = false;
        // Raw pointers to everything written during the evaluation (the pair phases write
        // forces, torques and pair histories; the particle pass writes forces, torques,
        // velocities, angular velocities and its chunk's scratch). Disjointness is by
        // construction: see `PairPass::run_group` and the chunks below.
        let fptr = SendPtr(p.force.as_mut_ptr());
        let tptr = SendPtr(p.torque.as_mut_ptr());
        let vptr = SendPtr(p.velocity.as_mut_ptr());
        let wptr = SendPtr(p.omega.as_mut_ptr());
        let scptr = SendPtr(self.scratch.as_mut_ptr());
        let n = p.position.len();
        let list = &mut self.nb.list;
        let pairs = PairPass {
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
        let walls = WallPass {
            walls: &self.walls,
            materials: &self.materials,
            x: &p.position,
            radius: &p.radius,
            mass: &p.mass,
            material: &p.material,
            near: if custom_walls { &self.wall_near } else { &[] },
            dt,
        };
        let (gravity, kick) = (self.cfg.gravity, ev == Evaluation::Step);
        let (mass, inv_mass, inv_inertia) = (&p.mass, &p.inv_mass, &p.inv_inertia);
        let body_of: &[u32] = if self.bodies.is_empty() { &[] } else { &p.body };
        // SAFETY: chunk c covers the particles c·PCHUNK.. of one chunk only and is taken by
        // exactly one thread; the pair phases are over before the first chunk starts.
        let particle_chunk = |c: usize| unsafe {
            let (s, len) = (c * PCHUNK, PCHUNK.min(n - c * PCHUNK));
            let e = s + len;
            let force = std::slice::from_raw_parts_mut(fptr.get().add(s), len);
            let torque = std::slice::from_raw_parts_mut(tptr.get().add(s), len);
            let vel = std::slice::from_raw_parts_mut(vptr.get().add(s), len);
            let om = std::slice::from_raw_parts_mut(wptr.get().add(s), len);
            walls.run_chunk::<F, R, C>(s, force, torque, vel, om, &mut *scptr.get().add(c));
            velocity_verlet::gravity_and_kick(
                dt,
                gravity,
                kick,
                force,
                torque,
                vel,
                om,
                &mass[s..e],
                &inv_mass[s..e],
                &inv_inertia[s..e],
                if body_of.is_empty() { body_of } else { &body_of[s..e] },
            );
        };
        let phases = self.nb.blocks.phases();
        // SAFETY: the groups of one phase touch disjoint particles and pairs (neighbor::blocks)
        let group = |g: usize| unsafe { pairs.run_group::<F, R, C>(g) };
        let t_pairs = parallel::run_evaluation(schedule, phases, nchunks, group, particle_chunk);
        self.times.pairs += (t_pairs - t_start).as_secs_f64();
        self.times.particles += t_pairs.elapsed().as_secs_f64();
        match saved {
            None => {
                for sc in &mut self.scratch[..nchunks] {
                    std::mem::swap(&mut sc.hist, &mut sc.new_hist);
                }
            }
            Some((s, r, h)) => {
                self.nb.list.shear = s;
                self.nb.list.roll = r;
                self.nb.list.has_hist = h;
            }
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
}
