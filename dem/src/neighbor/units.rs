//! Search units of a world with rigid bodies: every free sphere and every body, each with a
//! bounding sphere, binned in a multi-level grid of their own. The coarse pass of the pair
//! list runs over them ([`super::PairList::build`]) and the particles are sorted by them, so
//! that the sub-spheres of a body are neighbours in memory (the body passes then stream).

use glam::DVec3;

use super::{Blocks, MultiLevelGrid, Periodicity};
use crate::body::NO_BODY;

/// What the units are gathered from (current particle numbering).
pub struct BodyUnits<'a> {
    /// Positions of the particles (wrapped).
    pub pos: &'a [DVec3],
    /// What each particle's radius counts for in the pair list's cut: the radius and what its
    /// own half skin adds (`reach_of`).
    pub reach: &'a [f64],
    /// Body of each particle ([`NO_BODY`] for a free sphere).
    pub body_of: &'a [u32],
    /// Centre of mass of each body (wrapped).
    pub centre: &'a [DVec3],
    /// Members of body b: `member[member_start[b]..member_start[b + 1]]` (particle indices).
    pub member_start: &'a [u32],
    /// Particle index of each member.
    pub member: &'a [u32],
    /// Offset of each member from its body's centre, space frame (`member` order).
    pub arm: &'a [DVec3],
}

/// The units of one neighbour build: free spheres first (by particle index), then bodies (by
/// body index).
#[derive(Clone, Debug, Default)]
pub struct Units {
    /// Centre of each unit's bounding sphere (a body's centre of mass).
    pub(crate) centre: Vec<DVec3>,
    /// Bounding radius: the largest `|arm| + reach` of the members (reach: the radius and what
    /// the member's own half skin adds, see `Neighbors::reach`).
    pub(crate) radius: Vec<f64>,
    /// Members of unit u: `member[start[u]..start[u + 1]]`.
    pub(crate) start: Vec<u32>,
    /// Particle index of each member.
    pub(crate) member: Vec<u32>,
    /// Periodic image each member is in relative to its unit's centre: members are wrapped into
    /// the box one by one, so a member sits at centre + arm + k L (k per periodic axis x, y).
    pub(crate) image: Vec<[i8; 2]>,
    /// Each member's place relative to its unit's centre, its image taken off: x − centre − k L.
    pub(crate) rel: Vec<DVec3>,
    /// The units binned (cell order indexes units).
    pub(crate) grid: MultiLevelGrid,
    perm: Vec<u32>,
}

impl Units {
    /// Gather the units and bin them.
    pub fn gather(&mut self, b: &BodyUnits<'_>, skin: f64, per: &Periodicity) {
        let image = |x: DVec3, c: DVec3| -> [i8; 2] {
            let k = |axis: Option<(f64, f64)>, d: f64| {
                axis.map_or(0, |(lo, hi)| (d / (hi - lo)).round().clamp(-9.0, 9.0) as i8)
            };
            let d = x - c;
            [k(per.x, d.x), k(per.y, d.y)]
        };
        self.centre.clear();
        self.radius.clear();
        self.start.clear();
        self.member.clear();
        self.image.clear();
        self.rel.clear();
        self.start.push(0);
        for (i, &body) in b.body_of.iter().enumerate() {
            if body == NO_BODY {
                self.centre.push(b.pos[i]);
                self.radius.push(b.reach[i]);
                self.member.push(i as u32);
                self.image.push([0, 0]);
                self.rel.push(DVec3::ZERO);
                self.start.push(self.member.len() as u32);
            }
        }
        for (k, &c) in b.centre.iter().enumerate() {
            let mut r = 0.0f64;
            for m in b.member_start[k] as usize..b.member_start[k + 1] as usize {
                let i = b.member[m] as usize;
                let arm = b.arm[m];
                r = r.max(arm.length() + b.reach[i]);
                let k = image(b.pos[i], c + arm);
                self.member.push(i as u32);
                self.image.push(k);
                self.rel.push(b.pos[i] - c - per.image_shift(k));
            }
            self.centre.push(c);
            self.radius.push(r);
            self.start.push(self.member.len() as u32);
        }
        self.grid.bin(&self.centre, &self.radius, skin, per, &mut self.perm);
    }

    /// The particle order these units give: units by the block of their centre, then in grid
    /// (level, cell) order, each unit's members together in member order (a stable counting sort
    /// by block, as the sphere order of [`crate::World`]'s rebuild). `out[k]` = the particle
    /// to put at index k.
    pub fn particle_order(&self, blocks: &Blocks, out: &mut Vec<u32>) {
        let mut start = vec![0usize; blocks.n + 1];
        for (u, &c) in self.centre.iter().enumerate() {
            start[blocks.block_of(c) as usize + 1] += self.len_of(u);
        }
        for k in 0..blocks.n {
            start[k + 1] += start[k];
        }
        out.clear();
        out.resize(self.member.len(), 0);
        for &u in &self.perm {
            let u = u as usize;
            let b = blocks.block_of(self.centre[u]) as usize;
            let members = &self.member[self.start[u] as usize..self.start[u + 1] as usize];
            out[start[b]..start[b] + members.len()].copy_from_slice(members);
            start[b] += members.len();
        }
    }

    /// The particles were renumbered: old index `o` is now `inv[o]`.
    pub fn remap(&mut self, inv: &[u32]) {
        for m in &mut self.member {
            *m = inv[*m as usize];
        }
    }

    fn len_of(&self, u: usize) -> usize {
        (self.start[u + 1] - self.start[u]) as usize
    }
}
