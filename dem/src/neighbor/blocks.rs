//! Spatial blocks for deterministic parallel force accumulation.
//!
//! The domain is cut into `n` slabs along x (at least one interaction range wide; their number
//! depends on the geometry only, never on the thread count). Each listed pair falls in a
//! **group**: internal to a block, on the boundary between block i and i+1 (mod n when x is
//! periodic), or "far" (blocks further apart: rare, only when a particle moved a lot since the
//! build). Groups run in a fixed sequence of phases — all internal groups, then the even
//! boundaries, then the odd boundaries, then the far pairs — and within a phase the groups touch
//! disjoint sets of particles, so a phase runs in parallel with each pair adding its force
//! straight into its two particles. Every particle therefore receives its pair contributions in
//! the same order on any number of threads: bit-identical results without per-pair slots.

use glam::DVec3;

use super::Periodicity;
use crate::rounding::floor;

/// The slabs of one neighbour build.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Blocks {
    /// Number of blocks (>= 1).
    pub n: usize,
    /// x is periodic (boundary n−1 joins block n−1 and block 0).
    pub periodic: bool,
    /// Lower x of block 0.
    pub lo: f64,
    /// Block width.
    pub width: f64,
}

/// Most blocks (enough for load balance on a few cores, few enough to keep boundaries small).
pub const MAX_BLOCKS: usize = 16;

impl Blocks {
    /// Plan blocks at least `min_width` wide over the particles' x range (or the periodic box).
    pub fn plan(pos: &[DVec3], min_width: f64, per: &Periodicity) -> Blocks {
        let (lo, hi, periodic) = match per.x {
            Some((lo, hi)) => (lo, hi, true),
            None => {
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for p in pos {
                    lo = lo.min(p.x);
                    hi = hi.max(p.x);
                }
                if !(lo < hi) {
                    return Blocks { n: 1, periodic: false, lo: 0.0, width: f64::INFINITY };
                }
                (lo, hi, false)
            }
        };
        let mut n = ((hi - lo) / min_width).floor() as usize;
        n = n.clamp(1, MAX_BLOCKS);
        if periodic && n > 2 && n % 2 == 1 {
            n -= 1; // ring colouring of the boundaries needs an even count
        }
        Blocks { n, periodic, lo, width: (hi - lo) / n as f64 }
    }

    /// Block of a position.
    #[inline]
    pub fn block_of(&self, x: DVec3) -> u16 {
        if self.n == 1 {
            return 0;
        }
        ((floor((x.x - self.lo) / self.width).max(0.0) as usize).min(self.n - 1)) as u16
    }

    /// Number of boundaries.
    pub fn n_boundaries(&self) -> usize {
        if self.n == 1 {
            0
        } else if self.periodic {
            self.n
        } else {
            self.n - 1
        }
    }

    /// Number of groups: internal, even boundaries, odd boundaries, far.
    pub fn n_groups(&self) -> usize {
        self.n + self.n_boundaries() + 1
    }

    /// Group ranges of the phases, in execution order: internal, even, odd, far.
    pub fn phases(&self) -> [std::ops::Range<usize>; 4] {
        let nb = self.n_boundaries();
        let ne = nb.div_ceil(2);
        let e0 = self.n;
        let o0 = e0 + ne;
        let f0 = e0 + nb;
        [0..self.n, e0..o0, o0..f0, f0..f0 + 1]
    }

    /// Group of a pair whose particles are in blocks `ba`, `bb`.
    #[inline]
    pub fn group(&self, ba: u16, bb: u16) -> usize {
        let (ba, bb) = (ba as usize, bb as usize);
        let nb = self.n_boundaries();
        let far = self.n + nb;
        let boundary = if ba == bb {
            return ba;
        } else if bb == ba + 1 || (self.periodic && ba == self.n - 1 && bb == 0) {
            ba
        } else if ba == bb + 1 || (self.periodic && bb == self.n - 1 && ba == 0) {
            bb
        } else {
            return far;
        };
        let ne = nb.div_ceil(2);
        if boundary % 2 == 0 { self.n + boundary / 2 } else { self.n + ne + boundary / 2 }
    }
}
