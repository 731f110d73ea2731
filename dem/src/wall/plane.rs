//! Infinite plane wall: points `p` with `(p − origin)·n = 0`, particles on the side `n`
//! points to. Overlap `δ = R − (c − origin)·n`, normal `n`, contact point the projection of
//! the centre on the plane, one feature (key 0).

use glam::DVec3;

use super::{WallContact, WallGeometry};

/// Infinite plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point of the plane.
    pub origin: DVec3,
    /// Unit normal, pointing into the particles' side.
    pub normal: DVec3,
}

impl Plane {
    /// Plane through `origin` with normal `normal` (normalised here).
    pub fn new(origin: DVec3, normal: DVec3) -> Plane {
        Plane { origin, normal: normal.normalize() }
    }
    /// The plane z = `z`, facing +z.
    pub fn floor(z: f64) -> Plane {
        Plane { origin: DVec3::new(0.0, 0.0, z), normal: DVec3::Z }
    }
}

impl WallGeometry for Plane {
    #[inline]
    fn contacts(&self, centre: DVec3, radius: f64, out: &mut Vec<WallContact>) {
        let d = (centre - self.origin).dot(self.normal);
        let overlap = radius - d;
        if overlap > 0.0 {
            out.push(WallContact {
                feature: 0,
                normal: self.normal,
                overlap,
                point: centre - self.normal * d,
                velocity: DVec3::ZERO,
            });
        }
    }
}
