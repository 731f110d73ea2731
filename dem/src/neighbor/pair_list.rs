//! Verlet half pair list with per-pair contact history.
//!
//! Pairs are generated in a fixed order (by sorted index of the searching particle, then
//! level and cell order), in parallel chunks concatenated in chunk order, so the list is the
//! same on any number of threads. Each pair is stored with the smaller id first.
//! Per pair: indices, image shift code, R*, m* (precomputed at build, m* = 1/(1/m_a + 1/m_b)
//! so a fixed partner gives m* = m_other), and the index of the material pair constants.

use glam::DVec3;
use rayon::prelude::*;

use super::{Blocks, MultiLevelGrid, Periodicity, Units};
use crate::body::NO_BODY;

/// One listed pair (12 bytes: what the per-step distance test streams).
/// `d = x[a] − x[b] + shift[shift_code]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Pair {
    /// First particle (smaller id).
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Image shift code (see [`Periodicity::shift_table`]).
    pub shift: u8,
}

/// Constants of a listed pair, read only when it touches (24 bytes, `repr(C)`: the 4-lane
/// kernel gathers `r_eff` and `m_eff` as f64 elements 3k and 3k + 1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct PairConst {
    /// Effective radius R*.
    pub r_eff: f64,
    /// Effective mass m*.
    pub m_eff: f64,
    /// Index into the material table's pair constants.
    pub coeff: u32,
}

const _: () = assert!(std::mem::size_of::<PairConst>() == 24);

/// History of a contact in transit between two lists (indices in the new numbering).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Carried {
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Tangential displacement.
    pub shear: DVec3,
    /// Rolling (EPSD2) torque.
    pub roll: DVec3,
}

/// The pair list and its history columns.
#[derive(Clone, Debug, Default)]
pub struct PairList {
    /// Pairs.
    pub pairs: Vec<Pair>,
    /// Their constants.
    pub consts: Vec<PairConst>,
    /// Tangential history per pair (zero when not in contact).
    pub shear: Vec<DVec3>,
    /// Rolling history per pair.
    pub roll: Vec<DVec3>,
    /// 1 while a pair may hold history (set when it touches, cleared with its history when it
    /// separates): lets the per-step distance test skip the history of pairs that stay apart.
    pub has_hist: Vec<u8>,
    /// Pairs of group g (see [`Blocks`]) are `group_start[g]..group_start[g+1]`.
    pub group_start: Vec<usize>,
    chunk_out: Vec<Vec<(Pair, PairConst)>>,
    tmp: Vec<(Pair, PairConst)>,
}

/// Particle columns the builder needs (sorted order).
pub struct BuildInput<'a> {
    /// Positions (wrapped).
    pub pos: &'a [DVec3],
    /// Radii.
    pub radius: &'a [f64],
    /// Radius plus the sphere's own half skin minus half the skin: the list's cut is
    /// reach_a + reach_b + skin.
    pub reach: &'a [f64],
    /// Inverse masses.
    pub inv_mass: &'a [f64],
    /// Ids.
    pub id: &'a [u64],
    /// Materials.
    pub material: &'a [u16],
    /// Number of materials (pair constant index = mi * n + mj).
    pub n_materials: usize,
    /// Block of each particle.
    pub block: &'a [u16],
    /// The search units of a world with rigid bodies, binned (`None` in a world without
    /// any): the coarse search then runs over bodies and free spheres, see [`PairList::build`].
    pub units: Option<&'a Units>,
}

const BUILD_CHUNK: usize = 1024;

impl PairList {
    /// Build the pairs within `reach_a + reach_b + skin` (`BuildInput::reach`).
    /// Pairs are grouped by [`Blocks::group`] (stable: generation order within a group).
    ///
    /// Without bodies, every particle searches `grid` (binned over the particles). With
    /// bodies, the coarse pass runs over units, each body (its bounding sphere: the largest
    /// `|offset| + reach` of its members) and each free sphere, in a grid of their own; only the
    /// members of two units whose bounding spheres come within the skin are tested. That
    /// misses no pair: two members within `reach_i + reach_j + skin` have centres within
    /// `R_u + R_v + skin` (triangle inequality), and a body is binned once instead of once
    /// per sub-sphere, with no same-body candidates to reject.
    pub fn build(
        &mut self,
        grid: &MultiLevelGrid,
        inp: &BuildInput<'_>,
        skin: f64,
        per: &Periodicity,
        blocks: &Blocks,
    ) {
        if let Some(units) = inp.units {
            self.build_units(inp, units, skin, per);
        } else {
            self.build_spheres(grid, inp, skin, per);
        }
        self.group(inp, blocks);
    }

    /// The pair of particles p and q at `d = x_p − x_q + shift[code]`, stored smaller id first.
    #[inline]
    fn pair(inp: &BuildInput<'_>, p: usize, q: usize, code: u8) -> (Pair, PairConst) {
        let (a, b, code) = if inp.id[p] < inp.id[q] { (p, q, code) } else { (q, p, 8 - code) };
        let (ra, rb) = (inp.radius[a], inp.radius[b]);
        (
            Pair { a: a as u32, b: b as u32, shift: code },
            PairConst {
                r_eff: ra * rb / (ra + rb),
                m_eff: 1.0 / (inp.inv_mass[a] + inp.inv_mass[b]),
                coeff: (inp.material[a] as usize * inp.n_materials + inp.material[b] as usize) as u32,
            },
        )
    }

    fn build_spheres(&mut self, grid: &MultiLevelGrid, inp: &BuildInput<'_>, skin: f64, per: &Periodicity) {
        let n = inp.pos.len();
        let shifts = per.shift_table();
        let nchunks = n.div_ceil(BUILD_CHUNK);
        self.chunk_out.resize_with(nchunks, Vec::new);
        self.chunk_out.par_iter_mut().enumerate().for_each(|(ci, out)| {
            out.clear();
            let end = ((ci + 1) * BUILD_CHUNK).min(n);
            for p in ci * BUILD_CHUNK..end {
                let xp = inp.pos[p];
                let rp = inp.reach[p];
                grid.for_candidates(p, xp, rp, skin, |q, code| {
                    let d = xp - inp.pos[q] + shifts[code as usize];
                    let cut = rp + inp.reach[q] + skin;
                    if d.length_squared() < cut * cut {
                        out.push(Self::pair(inp, p, q, code));
                    }
                });
            }
        });
    }

    fn build_units(&mut self, inp: &BuildInput<'_>, u: &Units, skin: f64, per: &Periodicity) {
        let grid = &u.grid;
        let shifts = per.shift_table();
        let n = u.centre.len();
        let nchunks = n.div_ceil(BUILD_CHUNK);
        self.chunk_out.resize_with(nchunks, Vec::new);
        self.chunk_out.par_iter_mut().enumerate().for_each(|(ci, out)| {
            out.clear();
            let end = ((ci + 1) * BUILD_CHUNK).min(n);
            let mut near_a: Vec<usize> = Vec::new();
            for a in ci * BUILD_CHUNK..end {
                let (xa, ra) = (u.centre[a], u.radius[a]);
                let (sa, ea) = (u.start[a] as usize, u.start[a + 1] as usize);
                grid.for_candidates(a, xa, ra, skin, |b, code| {
                    // each image of unit b near a is visited once: so is each member pair image
                    let rb = u.radius[b];
                    let cut = ra + rb + skin;
                    let sep = xa - u.centre[b] + shifts[code as usize];
                    if sep.length_squared() >= cut * cut {
                        return;
                    }
                    // Only a member within reach of the other unit's bounding sphere can be in a
                    // pair (triangle inequality; a margin for the rounding of its place): the
                    // rest are passed over, and the pairs come in the order of the full search.
                    let near = |m: usize, r_other: f64, d: DVec3| {
                        let c = (inp.reach[u.member[m] as usize] + r_other + skin) * (1.0 + 1e-9) + 1e-12;
                        d.length_squared() < c * c
                    };
                    near_a.clear();
                    near_a.extend((sa..ea).filter(|&mp| near(mp, rb, u.rel[mp] + sep)));
                    if near_a.is_empty() {
                        return;
                    }
                    let (gx, gy) = ((code % 3) as i8 - 1, (code / 3) as i8 - 1);
                    for mq in u.start[b] as usize..u.start[b + 1] as usize {
                        if !near(mq, ra, u.rel[mq] - sep) {
                            continue;
                        }
                        let q = u.member[mq] as usize;
                        for &mp in near_a.iter() {
                            let p = u.member[mp] as usize;
                            // x_p − x_q + s L is this image's separation for s = g − k_p + k_q
                            let sx = gx - u.image[mp][0] + u.image[mq][0];
                            let sy = gy - u.image[mp][1] + u.image[mq][1];
                            if sx.abs() > 1 || sy.abs() > 1 {
                                continue; // farther than a box length: never within the cut
                            }
                            let code = ((sx + 1) + 3 * (sy + 1)) as u8;
                            let d = inp.pos[p] - inp.pos[q] + shifts[code as usize];
                            let cut = inp.reach[p] + inp.reach[q] + skin;
                            if d.length_squared() < cut * cut {
                                out.push(Self::pair(inp, p, q, code));
                            }
                        }
                    }
                });
            }
        });
    }

    /// Concatenate the chunks' pairs and sort them by group (stable).
    fn group(&mut self, inp: &BuildInput<'_>, blocks: &Blocks) {
        self.tmp.clear();
        for c in &self.chunk_out {
            self.tmp.extend_from_slice(c);
        }
        // Stable counting sort by group.
        let ng = blocks.n_groups();
        let group = |p: &Pair| blocks.group(inp.block[p.a as usize], inp.block[p.b as usize]);
        self.group_start.clear();
        self.group_start.resize(ng + 1, 0);
        for (p, _) in &self.tmp {
            self.group_start[group(p) + 1] += 1;
        }
        for g in 0..ng {
            self.group_start[g + 1] += self.group_start[g];
        }
        let mut fill: Vec<usize> = self.group_start[..ng].to_vec();
        self.pairs.clear();
        self.pairs.resize(self.tmp.len(), Pair::default());
        self.consts.clear();
        self.consts.resize(self.tmp.len(), PairConst::default());
        for (p, c) in &self.tmp {
            let g = group(p);
            self.pairs[fill[g]] = *p;
            self.consts[fill[g]] = *c;
            fill[g] += 1;
        }
        self.shear.clear();
        self.shear.resize(self.pairs.len(), DVec3::ZERO);
        self.roll.clear();
        self.roll.resize(self.pairs.len(), DVec3::ZERO);
        self.has_hist.clear();
        self.has_hist.resize(self.pairs.len(), 0);
    }

    /// Appends to the far group (the last group, run by one thread after the others) the pairs
    /// of particles `new`, just added at the end, with every earlier particle within
    /// `reach_p + reach_q + skin` of the positions in `inp.pos`: the build positions, the new
    /// particles' own being where they were added (with half the skin as their own). So the
    /// list stays complete until the next rebuild by the usual argument (no particle moves
    /// more than its own half skin from its build position). A
    /// brute-force search (a few particles at a time, between rebuilds) over the earlier
    /// particles with an image in the new ones' bounding box grown by the largest cut (the
    /// feed box is far from most of the bed: those are few). Spheres of one body (`body`,
    /// [`NO_BODY`] for a free sphere) are never paired.
    pub fn add_to_far_group(
        &mut self,
        inp: &BuildInput<'_>,
        new: std::ops::Range<usize>,
        skin: f64,
        per: &Periodicity,
        body: &[u32],
    ) {
        let shifts = per.shift_table();
        let span = |periodic: bool| if periodic { -1i32..=1 } else { 0..=0 };
        let codes: Vec<u8> = span(per.y.is_some())
            .flat_map(|sy| span(per.x.is_some()).map(move |sx| ((sx + 1) + 3 * (sy + 1)) as u8))
            .collect();
        if new.is_empty() {
            return;
        }
        if new.len() == 1 {
            // one particle: the box test would cost what the search does
            self.list_new(inp, new.start, 0..new.start, &codes, &shifts, skin, body);
            return;
        }
        // The earlier particles with an image that may come within a cut of a new one, in
        // index order (the pairs are listed in the order of a search over all).
        let (mut lo, mut hi, mut r_new) = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0.0f64);
        for p in new.clone() {
            (lo, hi, r_new) = (lo.min(inp.pos[p]), hi.max(inp.pos[p]), r_new.max(inp.reach[p]));
        }
        let near: Vec<usize> = (0..new.start)
            .filter(|&q| {
                let m = DVec3::splat((r_new + inp.reach[q] + skin) * (1.0 + 1e-9));
                codes.iter().any(|&code| {
                    let image = inp.pos[q] - shifts[code as usize];
                    image.cmpgt(lo - m).all() && image.cmplt(hi + m).all()
                })
            })
            .collect();
        for p in new.clone() {
            self.list_new(inp, p, near.iter().copied().chain(new.start..p), &codes, &shifts, skin, body);
        }
    }

    /// Lists the pairs of new particle `p` with the particles `earlier` (the far group's end).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn list_new(
        &mut self,
        inp: &BuildInput<'_>,
        p: usize,
        earlier: impl Iterator<Item = usize>,
        codes: &[u8],
        shifts: &[DVec3; 9],
        skin: f64,
        body: &[u32],
    ) {
        let (xp, rp) = (inp.pos[p], inp.reach[p]);
        for q in earlier {
            if body[p] != NO_BODY && body[p] == body[q] {
                continue;
            }
            for &code in codes {
                let d = xp - inp.pos[q] + shifts[code as usize];
                let cut = rp + inp.reach[q] + skin;
                if d.length_squared() < cut * cut {
                    let (pair, c) = Self::pair(inp, p, q, code);
                    self.pairs.push(pair);
                    self.consts.push(c);
                    self.shear.push(DVec3::ZERO);
                    self.roll.push(DVec3::ZERO);
                    self.has_hist.push(0);
                    *self.group_start.last_mut().expect("a built list has its groups") += 1;
                }
            }
        }
    }

    /// Drops the pairs of removed particles and renumbers the others (`map`: old index to new,
    /// `u32::MAX` for a removed one); the order of the pairs and their groups are kept.
    pub fn drop_removed(&mut self, map: &[u32]) {
        let mut w = 0;
        let mut start = 0;
        for g in 0..self.group_start.len() - 1 {
            let end = self.group_start[g + 1];
            self.group_start[g] = w;
            for k in start..end {
                let p = self.pairs[k];
                let (a, b) = (map[p.a as usize], map[p.b as usize]);
                if a == u32::MAX || b == u32::MAX {
                    continue;
                }
                self.pairs[w] = Pair { a, b, shift: p.shift };
                self.consts[w] = self.consts[k];
                self.shear[w] = self.shear[k];
                self.roll[w] = self.roll[k];
                self.has_hist[w] = self.has_hist[k];
                w += 1;
            }
            start = end;
        }
        *self.group_start.last_mut().expect("a built list has its groups") = w;
        self.pairs.truncate(w);
        self.consts.truncate(w);
        self.shear.truncate(w);
        self.roll.truncate(w);
        self.has_hist.truncate(w);
    }

    /// Pairs in the far group (the last).
    pub fn far_pairs(&self) -> usize {
        let n = self.group_start.len();
        if n < 2 { 0 } else { self.group_start[n - 1] - self.group_start[n - 2] }
    }

    /// Pairs with a non-zero history, in the current numbering.
    pub fn extract_history(&self, out: &mut Vec<Carried>) {
        out.clear();
        for (k, p) in self.pairs.iter().enumerate() {
            let (s, r) = (self.shear[k], self.roll[k]);
            if s != DVec3::ZERO || r != DVec3::ZERO {
                out.push(Carried { a: p.a, b: p.b, shear: s, roll: r });
            }
        }
    }

    /// Put carried histories back on the matching pairs of a freshly built list
    /// (`n` particles). Contacts whose pair is no longer listed are dropped (they had separated).
    pub fn attach_history(&mut self, carried: &[Carried], n: usize) {
        if carried.is_empty() {
            return;
        }
        // Bucket the carried contacts by a (counting sort, stable).
        let mut start = vec![0u32; n + 1];
        for c in carried {
            start[c.a as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut bucket = vec![0u32; carried.len()];
        for (k, c) in carried.iter().enumerate() {
            bucket[fill[c.a as usize] as usize] = k as u32;
            fill[c.a as usize] += 1;
        }
        for (k, p) in self.pairs.iter().enumerate() {
            let (s, e) = (start[p.a as usize] as usize, start[p.a as usize + 1] as usize);
            for &ci in &bucket[s..e] {
                let c = &carried[ci as usize];
                if c.b == p.b {
                    self.shear[k] = c.shear;
                    self.roll[k] = c.roll;
                    self.has_hist[k] = 1;
                    break;
                }
            }
        }
    }
}
