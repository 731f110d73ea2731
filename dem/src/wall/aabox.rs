//! Inside faces of an axis-aligned box `[lo, hi]`: six planes facing inwards, feature keys
//! 0..6 = (−x, +x, −y, +y, −z, +z). A sphere in a corner touches several faces, each a
//! contact of its own (concave corners need no edge contacts).

use glam::DVec3;

use super::{WallContact, WallGeometry};

/// Axis-aligned box, particles inside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AaBox {
    /// Lower corner.
    pub lo: DVec3,
    /// Upper corner.
    pub hi: DVec3,
}

impl AaBox {
    /// Box `[lo, hi]`.
    pub fn new(lo: DVec3, hi: DVec3) -> AaBox {
        assert!(lo.cmplt(hi).all(), "box needs lo < hi");
        AaBox { lo, hi }
    }
}

impl WallGeometry for AaBox {
    #[inline]
    fn contacts(&self, c: DVec3, radius: f64, out: &mut Vec<WallContact>) {
        for axis in 0..3 {
            let lo = c[axis] - self.lo[axis];
            if radius - lo > 0.0 {
                let mut n = DVec3::ZERO;
                n[axis] = 1.0;
                let mut p = c;
                p[axis] = self.lo[axis];
                out.push(WallContact {
                    feature: 2 * axis as u64,
                    normal: n,
                    overlap: radius - lo,
                    point: p,
                    velocity: DVec3::ZERO,
                });
            }
            let hi = self.hi[axis] - c[axis];
            if radius - hi > 0.0 {
                let mut n = DVec3::ZERO;
                n[axis] = -1.0;
                let mut p = c;
                p[axis] = self.hi[axis];
                out.push(WallContact {
                    feature: 2 * axis as u64 + 1,
                    normal: n,
                    overlap: radius - hi,
                    point: p,
                    velocity: DVec3::ZERO,
                });
            }
        }
    }
}
