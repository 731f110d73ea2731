//! Neighbour search: multi-level grid ([`multilevel_grid`]) producing a Verlet half pair
//! list with skin ([`pair_list`]), spatial sorting of particles at each rebuild, and contact
//! history carried over rebuilds. With rigid bodies the grid holds units ([`units`]: a body's
//! bounding sphere, or a free sphere) and the sub-sphere pairs come from the unit pairs.
//!
//! * Each particle has its own half skin h_i, set at the build from its speed then: skin/2,
//!   or up to the skin for one fast enough to cross skin/2 in fewer than 60 steps (a body's
//!   sphere by its own velocity, the body's and the turning's). A pair (i, j) is listed when
//!   `|x_i − x_j| < R_i + R_j + h_i + h_j`; the list is rebuilt when any particle has moved
//!   more than its h_i since the last build (then no pair can come into contact unlisted: the
//!   gap shrank by at most h_i + h_j). The
//!   few fast spheres of a screen (thrown, falling) list a little farther instead of making
//!   every sphere rebuild every few dozen steps.
//! * Periodic axes (x and/or y) use a fixed image shift per pair, chosen at build time
//!   (minimum image); positions are wrapped into the box at each rebuild.
//! * Each pair is stored with the particle of smaller **id** first, so its history (a
//!   physical vector in that orientation) stays valid whatever the index order; the history
//!   is found again after a rebuild by matching (a, b) through the old→new index map, with
//!   per-particle buckets (O(pairs), no hashing, deterministic).

pub mod blocks;
pub mod multilevel_grid;
pub mod pair_list;
pub(crate) mod rebuild;
pub mod units;

use glam::DVec3;

pub use blocks::Blocks;
pub use multilevel_grid::MultiLevelGrid;
pub use pair_list::{Carried, Pair, PairConst, PairList};
pub use units::{BodyUnits, Units};

/// Periodic axes of the domain: `Some((lo, hi))` for a periodic x or y.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Periodicity {
    /// x range if periodic.
    pub x: Option<(f64, f64)>,
    /// y range if periodic.
    pub y: Option<(f64, f64)>,
}

impl Periodicity {
    /// Box length of axis 0 (x) or 1 (y), if periodic.
    #[inline]
    pub fn range(&self, axis: usize) -> Option<(f64, f64)> {
        match axis {
            0 => self.x,
            1 => self.y,
            _ => None,
        }
    }

    /// The 9 image shifts, indexed by `(sx + 1) + 3 (sy + 1)` with `sx, sy ∈ {−1, 0, 1}`:
    /// `(sx Lx, sy Ly, 0)`. Code 4 is no shift; the opposite of code c is `8 − c`.
    pub fn shift_table(&self) -> [DVec3; 9] {
        let lx = self.x.map(|(a, b)| b - a).unwrap_or(0.0);
        let ly = self.y.map(|(a, b)| b - a).unwrap_or(0.0);
        let mut t = [DVec3::ZERO; 9];
        for sy in -1i32..=1 {
            for sx in -1i32..=1 {
                t[((sx + 1) + 3 * (sy + 1)) as usize] = DVec3::new(sx as f64 * lx, sy as f64 * ly, 0.0);
            }
        }
        t
    }

    /// Wrap a position into the periodic box.
    #[inline]
    pub fn wrap(&self, mut p: DVec3) -> DVec3 {
        if let Some((lo, hi)) = self.x {
            let l = hi - lo;
            if p.x < lo || p.x >= hi {
                p.x -= l * ((p.x - lo) / l).floor();
                if p.x >= hi {
                    p.x = lo;
                }
            }
        }
        if let Some((lo, hi)) = self.y {
            let l = hi - lo;
            if p.y < lo || p.y >= hi {
                p.y -= l * ((p.y - lo) / l).floor();
                if p.y >= hi {
                    p.y = lo;
                }
            }
        }
        p
    }

    /// The shift `k L` of periodic image `k` (x, y; 0 along an axis that is not periodic).
    #[inline]
    pub fn image_shift(&self, k: [i8; 2]) -> DVec3 {
        let len = |axis: Option<(f64, f64)>| axis.map_or(0.0, |(lo, hi)| hi - lo);
        DVec3::new(f64::from(k[0]) * len(self.x), f64::from(k[1]) * len(self.y), 0.0)
    }

    /// Minimum-image difference `a − b`.
    #[inline]
    pub fn min_image(&self, d: DVec3) -> DVec3 {
        d - self.image_of(d)
    }

    /// The period multiple `k L` nearest to the difference `d` (x, y; 0 along an axis that is
    /// not periodic): `d − image_of(d)` is the minimum image.
    #[inline]
    pub fn image_of(&self, d: DVec3) -> DVec3 {
        // Most differences are well inside a period, where the multiple is 0 (the same bits
        // as d − l·round(d / l)): that test spares the division and `round`, a call into the
        // C library on x86-64 without SSE4.1 (a tenth of the clump bodies' pass).
        let k = |d: f64, axis: Option<(f64, f64)>| match axis {
            Some((lo, hi)) if d.abs() >= 0.25 * (hi - lo) => (hi - lo) * (d / (hi - lo)).round(),
            _ => 0.0,
        };
        DVec3::new(k(d.x, self.x), k(d.y, self.y), 0.0)
    }
}
