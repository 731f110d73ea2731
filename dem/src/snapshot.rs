//! Save and restore of a world's full dynamic state, for checkpoint and resume.
//!
//! Promise: a world built the same way as the one that saved (same [`crate::WorldConfig`],
//! material table, walls added in the same order) that restores a snapshot steps on to the same
//! bits as the saving world would have, on any number of threads, whatever step the snapshot
//! was taken at. A snapshot therefore holds what the next steps read, not what a rebuild could
//! recompute: the neighbour list as it stands (pairs, their constants and contact histories,
//! the positions of the last build that decide the next rebuild, the slab blocks its groups
//! were made for), histories carried while the list is stale, the wall contact histories, and
//! the forces of the last evaluation (the next half kick uses them). Wall motions and materials
//! are saved too (`World::wall_mut` may have changed them during the run); wall geometry is the
//! world's. Left out: the grid and the other buffers that are rewritten before they are read,
//! and stage times (the build permutations `perm` and `inv` are rewritten too, but small: kept,
//! so that a restored world is the saving one field for field).
//!
//! Format (little-endian; lengths are u64; a vector is three f64):
//! ```text
//! magic "DEMSNAP\0", version u32
//! header      dt, skin, periodicity, wall count, material count    (must match the world)
//! clock       step u64, forces_ready u8, forces_zeroed u8
//! particles   n, then the columns id, position, velocity, omega, force, torque, radius,
//!             mass, inv_mass, inv_inertia (f64), material (u16), body (u32)
//! bodies      m, then the columns id, position, velocity, omega, angular momentum, inertia,
//!             inv_inertia, force, torque (vectors), orientation (x, y, z, w), mass, inv_mass;
//!             member_start, member (u32), offset, arm (vectors), each with its count
//! walls       per wall: shape kind and built-in geometry (must match), motion, material,
//!             displacement, velocity
//! neighbours  valid, builds, blocks, x_build, half_skin, perm, inv, block_of, pair columns (a, b, shift;
//!             r_eff, m_eff, coeff; shear; roll; has_hist), group_start, carried histories
//! wall hist   per chunk of particles: its contact states, sorted (wall, particle, feature)
//! ```
//! Restore reads and checks the whole buffer before it changes the world: on any error the
//! world is left as it was. Every index the unchecked step kernels follow is checked, so a
//! corrupt buffer gives an error, never a panic or an out-of-bounds access; float contents
//! cannot be checked (checksums are the caller's).

use glam::{DQuat, DVec3};

use crate::body::{BodySet, NO_BODY};
use crate::neighbor::blocks::MAX_BLOCKS;
use crate::neighbor::rebuild::Neighbors;
use crate::neighbor::{Blocks, Carried, Pair, PairConst, PairList, Periodicity};
use crate::parallel::PCHUNK;
use crate::particle::ParticleSet;
use crate::wall::WallState;
use crate::wall::pass::ChunkScratch;
use crate::wall::{AaBox, Motion, Plane, WallShape};
use crate::world::World;

/// First bytes of every snapshot.
pub const SNAPSHOT_MAGIC: [u8; 8] = *b"DEMSNAP\0";
/// Format version written, and the only one read.
pub const SNAPSHOT_VERSION: u32 = 3;

/// Why a snapshot could not be restored (the world is then unchanged).
#[derive(Clone, Debug, PartialEq)]
pub enum SnapshotError {
    /// The buffer does not start with [`SNAPSHOT_MAGIC`].
    NotASnapshot,
    /// Written in another format version.
    Version {
        /// Version in the buffer.
        found: u32,
        /// The version this build reads.
        supported: u32,
    },
    /// The buffer ends inside `section`.
    Truncated {
        /// Part of the snapshot being read.
        section: &'static str,
        /// Length of the buffer.
        len: usize,
    },
    /// The restoring world was not built like the saving one.
    Mismatch {
        /// What differs ("number of walls", "dt", "wall 2 shape" ...).
        what: String,
        /// Its value in the snapshot.
        snapshot: String,
        /// Its value in the restoring world.
        world: String,
    },
    /// Inconsistent contents: an index out of range, lengths that disagree, trailing bytes.
    Corrupt {
        /// Part of the snapshot.
        section: &'static str,
        /// What is wrong.
        detail: String,
    },
}

impl std::fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SnapshotError::NotASnapshot => write!(f, "not a dem snapshot (no magic tag at the start)"),
            SnapshotError::Version { found, supported } => {
                write!(f, "snapshot format version {found}, this build reads version {supported}")
            }
            SnapshotError::Truncated { section, len } => {
                write!(f, "snapshot truncated: its {len} bytes end inside the {section}")
            }
            SnapshotError::Mismatch { what, snapshot, world } => {
                write!(
                    f,
                    "snapshot does not fit this world: {what} is {snapshot} in the snapshot, {world} in the world"
                )
            }
            SnapshotError::Corrupt { section, detail } => write!(f, "corrupt snapshot ({section}): {detail}"),
        }
    }
}

impl std::error::Error for SnapshotError {}

type Result<T> = std::result::Result<T, SnapshotError>;

impl World {
    /// The full dynamic state as bytes (see [`crate::snapshot`] for what it holds). Any step.
    pub fn save_state(&self) -> Vec<u8> {
        let p = &self.particles;
        let nb = &self.nb;
        let n_hist: usize = self.scratch.iter().map(|c| c.hist.len()).sum();
        let mut w = Writer(Vec::with_capacity(256 + 200 * p.len() + 80 * nb.list.pairs.len() + 72 * n_hist));
        w.0.extend_from_slice(&SNAPSHOT_MAGIC);
        w.u32(SNAPSHOT_VERSION);

        let cfg = self.config();
        w.f64(cfg.dt);
        w.f64(cfg.skin);
        w.periodicity(&cfg.periodic);
        w.len(self.walls.len());
        w.len(self.materials().len());

        w.u64(self.step);
        w.bool(self.forces_ready);
        w.bool(self.forces_zeroed);

        w.len(p.len());
        w.items(&p.id, |w, &v| w.u64(v));
        for col in [&p.position, &p.velocity, &p.omega, &p.force, &p.torque] {
            w.items(col, |w, &v| w.vec3(v));
        }
        for col in [&p.radius, &p.mass, &p.inv_mass, &p.inv_inertia] {
            w.items(col, |w, &v| w.f64(v));
        }
        w.items(&p.material, |w, &v| w.u16(v));
        w.items(&p.body, |w, &v| w.u32(v));

        let b = &self.bodies;
        w.len(b.len());
        w.items(&b.id, |w, &v| w.u64(v));
        for col in [&b.position, &b.velocity, &b.omega, &b.angmom, &b.inertia, &b.inv_inertia, &b.force, &b.torque] {
            w.items(col, |w, &v| w.vec3(v));
        }
        w.items(&b.orientation, |w, q| {
            for v in [q.x, q.y, q.z, q.w] {
                w.f64(v);
            }
        });
        for col in [&b.mass, &b.inv_mass] {
            w.items(col, |w, &v| w.f64(v));
        }
        w.column(&b.member_start, |w, &v| w.u32(v));
        w.column(&b.member, |w, &v| w.u32(v));
        w.column(&b.offset, |w, &v| w.vec3(v));
        w.column(&b.arm, |w, &v| w.vec3(v));

        for wall in &self.walls {
            w.shape(&ShapeKey::of(&wall.shape));
            w.motion(&wall.motion);
            w.u16(wall.material);
            w.vec3(wall.displacement);
            w.vec3(wall.velocity);
        }

        w.bool(nb.valid);
        w.u64(nb.builds);
        w.len(nb.blocks.n);
        w.bool(nb.blocks.periodic);
        w.f64(nb.blocks.lo);
        w.f64(nb.blocks.width);
        w.column(&nb.x_build, |w, &v| w.vec3(v));
        w.column(&nb.half_skin, |w, &v| w.f64(v));
        w.column(&nb.perm, |w, &v| w.u32(v));
        w.column(&nb.inv, |w, &v| w.u32(v));
        w.column(&nb.block_of, |w, &v| w.u16(v));
        let list = &nb.list;
        w.len(list.pairs.len());
        w.items(&list.pairs, |w, pr| {
            w.u32(pr.a);
            w.u32(pr.b);
            w.u8(pr.shift);
        });
        w.items(&list.consts, |w, c| {
            w.f64(c.r_eff);
            w.f64(c.m_eff);
            w.u32(c.coeff);
        });
        w.items(&list.shear, |w, &v| w.vec3(v));
        w.items(&list.roll, |w, &v| w.vec3(v));
        w.items(&list.has_hist, |w, &v| w.u8(v));
        w.column(&list.group_start, |w, &v| w.len(v));
        w.column(&nb.carried, |w, c| {
            w.u32(c.a);
            w.u32(c.b);
            w.vec3(c.shear);
            w.vec3(c.roll);
        });

        w.len(self.scratch.len());
        for chunk in &self.scratch {
            w.column(&chunk.hist, |w, s| {
                w.u32(s.particle);
                w.u32(s.wall);
                w.u64(s.feature);
                w.vec3(s.shear);
                w.vec3(s.roll);
                w.f64(s.overlap);
            });
        }
        w.0
    }

    /// Replace the whole dynamic state (all particles included) by a snapshot of
    /// [`Self::save_state`]. This world must be built like the saving one: dt, skin,
    /// periodicity, the number of materials and the walls (number, order, built-in geometry)
    /// are checked; the rest of the configuration and the material table are trusted. On `Err`
    /// the world is unchanged.
    pub fn restore_state(&mut self, bytes: &[u8]) -> std::result::Result<(), SnapshotError> {
        let s = Saved::read(bytes, self)?;
        s.check(self)?;
        self.step = s.step;
        self.forces_ready = s.forces_ready;
        self.forces_zeroed = s.forces_zeroed;
        self.particles = s.particles;
        self.bodies = s.bodies;
        for (wall, sw) in self.walls.iter_mut().zip(s.walls) {
            wall.motion = sw.motion;
            wall.material = sw.material;
            wall.displacement = sw.displacement;
            wall.velocity = sw.velocity;
        }
        self.nb = s.nb;
        // the reach is the radius and the own half skin, as the build made it
        let skin = self.cfg.skin;
        let (radius, h) = (&self.particles.radius, &self.nb.half_skin);
        self.nb.reach = radius.iter().zip(h).map(|(&r, &h)| crate::neighbor::rebuild::reach_of(r, h, skin)).collect();
        self.scratch = s.scratch;
        self.wall_near.clear();
        Ok(())
    }
}

/// A parsed snapshot, not yet applied.
struct Saved {
    step: u64,
    forces_ready: bool,
    forces_zeroed: bool,
    particles: ParticleSet,
    bodies: BodySet,
    walls: Vec<SavedWall>,
    nb: Neighbors,
    scratch: Vec<ChunkScratch>,
}

/// The per-wall state (the geometry stays the world's: only checked).
struct SavedWall {
    motion: Motion,
    material: u16,
    displacement: DVec3,
    velocity: DVec3,
}

/// Wall shapes as saved: built-in geometry is compared, custom geometry cannot be.
#[derive(Debug, PartialEq)]
enum ShapeKey {
    Plane(Plane),
    Box(AaBox),
    Custom,
}

impl ShapeKey {
    fn of(shape: &WallShape) -> ShapeKey {
        match shape {
            WallShape::Plane(p) => ShapeKey::Plane(*p),
            WallShape::Box(b) => ShapeKey::Box(*b),
            WallShape::Custom(_) => ShapeKey::Custom,
        }
    }
}

fn mismatch(what: impl Into<String>, snapshot: impl std::fmt::Debug, world: impl std::fmt::Debug) -> SnapshotError {
    SnapshotError::Mismatch { what: what.into(), snapshot: format!("{snapshot:?}"), world: format!("{world:?}") }
}

impl Saved {
    /// Parse `bytes`; the header is compared with `world` first (a snapshot of another set-up
    /// says so rather than failing somewhere inside).
    fn read(bytes: &[u8], world: &World) -> Result<Saved> {
        let mut r = Reader { buf: bytes, pos: 0, section: "magic tag" };
        if r.take(SNAPSHOT_MAGIC.len())? != SNAPSHOT_MAGIC {
            return Err(SnapshotError::NotASnapshot);
        }
        r.section = "version";
        let version = r.u32()?;
        if version != SNAPSHOT_VERSION {
            return Err(SnapshotError::Version { found: version, supported: SNAPSHOT_VERSION });
        }

        r.section = "header";
        let cfg = world.config();
        let (dt, skin, periodic) = (r.f64()?, r.f64()?, r.periodicity()?);
        let (n_walls, n_materials) = (r.len()?, r.len()?);
        if n_walls != world.walls.len() {
            return Err(mismatch("the number of walls", n_walls, world.walls.len()));
        }
        if n_materials != world.materials().len() {
            return Err(mismatch("the number of materials", n_materials, world.materials().len()));
        }
        if dt.to_bits() != cfg.dt.to_bits() {
            return Err(mismatch("dt", dt, cfg.dt));
        }
        // The saved pair list holds the pairs within this skin, with image shifts of this box.
        if skin.to_bits() != cfg.skin.to_bits() {
            return Err(mismatch("the skin", skin, cfg.skin));
        }
        if periodic != cfg.periodic {
            return Err(mismatch("the periodicity", periodic, cfg.periodic));
        }

        r.section = "clock";
        let (step, forces_ready, forces_zeroed) = (r.u64()?, r.bool()?, r.bool()?);

        r.section = "particles";
        let n = r.len()?;
        let mut p = ParticleSet::default();
        p.id = r.items(n, 8, Reader::u64)?;
        for col in [&mut p.position, &mut p.velocity, &mut p.omega, &mut p.force, &mut p.torque] {
            *col = r.items(n, 24, Reader::vec3)?;
        }
        for col in [&mut p.radius, &mut p.mass, &mut p.inv_mass, &mut p.inv_inertia] {
            *col = r.items(n, 8, Reader::f64)?;
        }
        p.material = r.items(n, 2, Reader::u16)?;
        p.body = r.items(n, 4, Reader::u32)?;

        r.section = "bodies";
        let m = r.len()?;
        let mut b = BodySet::default();
        b.id = r.items(m, 8, Reader::u64)?;
        for col in [
            &mut b.position,
            &mut b.velocity,
            &mut b.omega,
            &mut b.angmom,
            &mut b.inertia,
            &mut b.inv_inertia,
            &mut b.force,
            &mut b.torque,
        ] {
            *col = r.items(m, 24, Reader::vec3)?;
        }
        b.orientation = r.items(m, 32, |r| Ok(DQuat::from_xyzw(r.f64()?, r.f64()?, r.f64()?, r.f64()?)))?;
        for col in [&mut b.mass, &mut b.inv_mass] {
            *col = r.items(m, 8, Reader::f64)?;
        }
        b.member_start = r.column(4, Reader::u32)?;
        b.member = r.column(4, Reader::u32)?;
        b.offset = r.column(24, Reader::vec3)?;
        b.arm = r.column(24, Reader::vec3)?;

        r.section = "walls";
        let mut walls = Vec::with_capacity(n_walls);
        for (i, wall) in world.walls.iter().enumerate() {
            let shape = r.shape()?;
            let here = ShapeKey::of(&wall.shape);
            if shape != here {
                return Err(mismatch(format!("the shape of wall {i}"), shape, here));
            }
            walls.push(SavedWall {
                motion: r.motion()?,
                material: r.u16()?,
                displacement: r.vec3()?,
                velocity: r.vec3()?,
            });
        }

        r.section = "neighbour list";
        let mut nb = Neighbors::default();
        nb.valid = r.bool()?;
        nb.builds = r.u64()?;
        nb.blocks = Blocks { n: r.len()?, periodic: r.bool()?, lo: r.f64()?, width: r.f64()? };
        nb.x_build = r.column(24, Reader::vec3)?;
        nb.half_skin = r.column(8, Reader::f64)?;
        nb.perm = r.column(4, Reader::u32)?;
        nb.inv = r.column(4, Reader::u32)?;
        nb.block_of = r.column(2, Reader::u16)?;
        let mut list = PairList::default();
        let n_pairs = r.len()?;
        list.pairs = r.items(n_pairs, 9, |r| Ok(Pair { a: r.u32()?, b: r.u32()?, shift: r.u8()? }))?;
        list.consts = r.items(n_pairs, 20, |r| Ok(PairConst { r_eff: r.f64()?, m_eff: r.f64()?, coeff: r.u32()? }))?;
        list.shear = r.items(n_pairs, 24, Reader::vec3)?;
        list.roll = r.items(n_pairs, 24, Reader::vec3)?;
        list.has_hist = r.items(n_pairs, 1, Reader::u8)?;
        list.group_start = r.column(8, Reader::len)?;
        nb.list = list;
        nb.carried = r.column(56, |r| Ok(Carried { a: r.u32()?, b: r.u32()?, shear: r.vec3()?, roll: r.vec3()? }))?;

        r.section = "wall contact histories";
        let n_chunks = r.len()?;
        if n_chunks > r.remaining() / 8 {
            return Err(r.truncated());
        }
        let mut scratch = Vec::with_capacity(n_chunks);
        for _ in 0..n_chunks {
            let mut chunk = ChunkScratch::default();
            chunk.hist = r.column(72, |r| {
                Ok(WallState {
                    particle: r.u32()?,
                    wall: r.u32()?,
                    feature: r.u64()?,
                    shear: r.vec3()?,
                    roll: r.vec3()?,
                    overlap: r.f64()?,
                })
            })?;
            scratch.push(chunk);
        }
        if r.remaining() != 0 {
            return Err(SnapshotError::Corrupt {
                section: "end",
                detail: format!("{} bytes after the last section", r.remaining()),
            });
        }
        Ok(Saved { step, forces_ready, forces_zeroed, particles: p, bodies: b, walls, nb, scratch })
    }

    /// The invariants the step relies on without checking (indices into particles, pairs and
    /// material pairs; groups that touch disjoint particles), as a fresh build makes them.
    fn check(&self, world: &World) -> Result<()> {
        let n = self.particles.len();
        let n_mat = world.materials().len();
        let corrupt = |section: &'static str, detail: String| Err(SnapshotError::Corrupt { section, detail });
        if let Some(i) = self.particles.material.iter().position(|&m| m as usize >= n_mat) {
            return corrupt(
                "particles",
                format!("particle {i} has material {} of {n_mat}", self.particles.material[i]),
            );
        }
        self.check_bodies(n).map_err(|detail| SnapshotError::Corrupt { section: "bodies", detail })?;
        for (i, w) in self.walls.iter().enumerate() {
            if w.material as usize >= n_mat {
                return corrupt("walls", format!("wall {i} has material {} of {n_mat}", w.material));
            }
        }
        // Histories are kept in the numbering of the current particles, list valid or not.
        if let Some(c) = self.nb.carried.iter().find(|c| c.a as usize >= n || c.b as usize >= n) {
            return corrupt("neighbour list", format!("carried history of particles ({}, {}) of {n}", c.a, c.b));
        }
        for (k, chunk) in self.scratch.iter().enumerate() {
            for s in &chunk.hist {
                if s.particle as usize >= n || s.particle as usize / PCHUNK != k || s.wall as usize >= self.walls.len()
                {
                    return corrupt(
                        "wall contact histories",
                        format!("state of particle {}, wall {} in chunk {k}", s.particle, s.wall),
                    );
                }
            }
        }
        // A stale list is never read: it is rebuilt before the next force evaluation.
        if self.nb.valid {
            self.check_list(n, n_mat * n_mat)
                .map_err(|detail| SnapshotError::Corrupt { section: "neighbour list", detail })?;
        }
        Ok(())
    }

    /// Member lists and particle body indices agree: each body lists distinct particles that
    /// name it, every sub-sphere is listed by its body.
    fn check_bodies(&self, n: usize) -> std::result::Result<(), String> {
        let b = &self.bodies;
        let m = b.len();
        let ms = &b.member_start;
        let nm = b.member.len();
        let starts_ok = if m == 0 {
            ms.is_empty()
        } else {
            ms.len() == m + 1 && ms[0] == 0 && ms.windows(2).all(|w| w[0] < w[1]) && ms[m] as usize == nm
        };
        if !starts_ok || b.offset.len() != nm || b.arm.len() != nm {
            return Err(format!(
                "{m} bodies, {} member starts, {nm} members, {} offsets, {} arms",
                ms.len(),
                b.offset.len(),
                b.arm.len()
            ));
        }
        let mut listed = vec![false; n];
        for k in 0..m {
            for &i in &b.member[ms[k] as usize..ms[k + 1] as usize] {
                let i = i as usize;
                if i >= n || listed[i] || self.particles.body[i] as usize != k {
                    return Err(format!("body {k} lists particle {i} of {n}"));
                }
                listed[i] = true;
            }
        }
        for (i, &bi) in self.particles.body.iter().enumerate() {
            if bi != NO_BODY && !listed[i] {
                return Err(format!("particle {i} has body {bi} of {m} but is not listed by it"));
            }
        }
        Ok(())
    }

    fn check_list(&self, n: usize, n_coeffs: usize) -> std::result::Result<(), String> {
        let (nb, list) = (&self.nb, &self.nb.list);
        if nb.x_build.len() != n || nb.block_of.len() != n || nb.half_skin.len() != n {
            return Err(format!(
                "{} build positions, {} half skins and {} blocks for {n} particles",
                nb.x_build.len(),
                nb.half_skin.len(),
                nb.block_of.len()
            ));
        }
        if let Some(h) = nb.half_skin.iter().find(|h| !(h.is_finite() && **h > 0.0)) {
            return Err(format!("a half skin of {h} m"));
        }
        if !(1..=MAX_BLOCKS).contains(&nb.blocks.n) {
            return Err(format!("{} blocks", nb.blocks.n));
        }
        if nb.block_of.iter().any(|&b| b as usize >= nb.blocks.n) {
            return Err(format!("a particle outside the {} blocks", nb.blocks.n));
        }
        let gs = &list.group_start;
        let monotone = gs.windows(2).all(|w| w[0] <= w[1]);
        if gs.len() != nb.blocks.n_groups() + 1 || gs[0] != 0 || !monotone || gs[gs.len() - 1] != list.pairs.len() {
            return Err(format!("group starts {gs:?} for {} pairs", list.pairs.len()));
        }
        for g in 0..gs.len() - 1 {
            for k in gs[g]..gs[g + 1] {
                let (pr, c) = (&list.pairs[k], &list.consts[k]);
                let (a, b) = (pr.a as usize, pr.b as usize);
                if a >= n || b >= n || pr.shift >= 9 || c.coeff as usize >= n_coeffs {
                    return Err(format!(
                        "pair {k}: particles ({a}, {b}) of {n}, shift {}, coefficients {}",
                        pr.shift, c.coeff
                    ));
                }
                // the parallel phases rely on it: a pair runs in the group of its particles'
                // blocks, or in the far group (the last: one thread runs it alone)
                if g != gs.len() - 2 && nb.blocks.group(nb.block_of[a], nb.block_of[b]) != g {
                    return Err(format!("pair {k} in group {g}, not its blocks' group"));
                }
            }
        }
        Ok(())
    }
}

/// Little-endian writer.
struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    fn u16(&mut self, v: u16) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn len(&mut self, v: usize) {
        self.u64(v as u64);
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn vec3(&mut self, v: DVec3) {
        self.f64(v.x);
        self.f64(v.y);
        self.f64(v.z);
    }
    /// Items without their count (columns of a count written once).
    fn items<T>(&mut self, v: &[T], put: impl Fn(&mut Self, &T)) {
        for x in v {
            put(self, x);
        }
    }
    /// Count, then items.
    fn column<T>(&mut self, v: &[T], put: impl Fn(&mut Self, &T)) {
        self.len(v.len());
        self.items(v, put);
    }
    fn range(&mut self, r: Option<(f64, f64)>) {
        self.bool(r.is_some());
        let (lo, hi) = r.unwrap_or((0.0, 0.0));
        self.f64(lo);
        self.f64(hi);
    }
    fn periodicity(&mut self, p: &Periodicity) {
        self.range(p.x);
        self.range(p.y);
    }
    fn shape(&mut self, s: &ShapeKey) {
        match s {
            ShapeKey::Plane(p) => {
                self.u8(0);
                self.vec3(p.origin);
                self.vec3(p.normal);
            }
            ShapeKey::Box(b) => {
                self.u8(1);
                self.vec3(b.lo);
                self.vec3(b.hi);
            }
            ShapeKey::Custom => self.u8(2),
        }
    }
    fn motion(&mut self, m: &Motion) {
        match *m {
            Motion::Static => self.u8(0),
            Motion::Sinusoidal { direction, amplitude, omega, phase, offset } => {
                self.u8(1);
                self.vec3(direction);
                for v in [amplitude, omega, phase, offset] {
                    self.f64(v);
                }
            }
        }
    }
}

/// Bounds-checked little-endian reader; `section` names the part read, for errors.
struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
    section: &'static str,
}

impl<'a> Reader<'a> {
    fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }
    fn truncated(&self) -> SnapshotError {
        SnapshotError::Truncated { section: self.section, len: self.buf.len() }
    }
    fn corrupt(&self, detail: String) -> SnapshotError {
        SnapshotError::Corrupt { section: self.section, detail }
    }
    fn take(&mut self, k: usize) -> Result<&'a [u8]> {
        if k > self.remaining() {
            return Err(self.truncated());
        }
        let s = &self.buf[self.pos..self.pos + k];
        self.pos += k;
        Ok(s)
    }
    fn array<const K: usize>(&mut self) -> Result<[u8; K]> {
        Ok(self.take(K)?.try_into().expect("take returns K bytes"))
    }
    fn u8(&mut self) -> Result<u8> {
        Ok(self.array::<1>()?[0])
    }
    fn bool(&mut self) -> Result<bool> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(self.corrupt(format!("flag byte {v}"))),
        }
    }
    fn u16(&mut self) -> Result<u16> {
        Ok(u16::from_le_bytes(self.array()?))
    }
    fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    fn len(&mut self) -> Result<usize> {
        let v = self.u64()?;
        usize::try_from(v).map_err(|_| self.corrupt(format!("length {v}")))
    }
    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn vec3(&mut self) -> Result<DVec3> {
        Ok(DVec3::new(self.f64()?, self.f64()?, self.f64()?))
    }
    /// `n` items of `size` bytes each; a count larger than the rest of the buffer is an error
    /// before anything is allocated.
    fn items<T>(&mut self, n: usize, size: usize, get: impl Fn(&mut Self) -> Result<T>) -> Result<Vec<T>> {
        if n > self.remaining() / size {
            return Err(self.truncated());
        }
        (0..n).map(|_| get(self)).collect()
    }
    /// Count, then items.
    fn column<T>(&mut self, size: usize, get: impl Fn(&mut Self) -> Result<T>) -> Result<Vec<T>> {
        let n = self.len()?;
        self.items(n, size, get)
    }
    fn range(&mut self) -> Result<Option<(f64, f64)>> {
        let (some, lo, hi) = (self.bool()?, self.f64()?, self.f64()?);
        Ok(some.then_some((lo, hi)))
    }
    fn periodicity(&mut self) -> Result<Periodicity> {
        Ok(Periodicity { x: self.range()?, y: self.range()? })
    }
    fn shape(&mut self) -> Result<ShapeKey> {
        match self.u8()? {
            0 => Ok(ShapeKey::Plane(Plane { origin: self.vec3()?, normal: self.vec3()? })),
            1 => Ok(ShapeKey::Box(AaBox { lo: self.vec3()?, hi: self.vec3()? })),
            2 => Ok(ShapeKey::Custom),
            k => Err(self.corrupt(format!("wall shape kind {k}"))),
        }
    }
    fn motion(&mut self) -> Result<Motion> {
        match self.u8()? {
            0 => Ok(Motion::Static),
            1 => Ok(Motion::Sinusoidal {
                direction: self.vec3()?,
                amplitude: self.f64()?,
                omega: self.f64()?,
                phase: self.f64()?,
                offset: self.f64()?,
            }),
            k => Err(self.corrupt(format!("wall motion kind {k}"))),
        }
    }
}
