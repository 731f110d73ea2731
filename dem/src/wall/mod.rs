//! Walls: geometry that touches spheres, moved by a prescribed [`Motion`].
//!
//! A geometry answers, for a sphere (centre, radius) in the geometry's own frame, zero or more
//! contacts ([`WallContact`]), each with a **feature key** that is stable in time and distinct
//! among the contacts of one sphere: the key, with the particle and the wall, identifies the
//! tangential (and rolling) history of that contact. A flat plane has one feature; a box has
//! six faces; a perforated deck (later) will return faces, aperture edges and corners.
//!
//! The world moves a geometry by its wall's motion: it asks the geometry about
//! `centre − displacement(t)`, then shifts the contact points back and adds the wall velocity,
//! which enters the relative velocity of the contact (docs/validation.md §5.4, LIGGGHTS
//! `fix move/mesh`). Built-in shapes are an enum (inlined); any other shape plugs in through
//! [`WallGeometry`] as [`WallShape::Custom`].

pub mod aabox;
pub mod motion;
pub(crate) mod pass;
pub mod plane;

use glam::DVec3;

pub use aabox::AaBox;
pub use motion::Motion;
pub use pass::WallState;
pub use plane::Plane;

/// One contact of a sphere with a wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContact {
    /// Stable key of the touched feature (face, edge, corner ...), distinct per sphere.
    pub feature: u64,
    /// Unit normal, pointing from the wall into the particle.
    pub normal: DVec3,
    /// Overlap δ > 0.
    pub overlap: f64,
    /// Contact point on the wall surface.
    pub point: DVec3,
    /// Velocity of the wall surface at the contact point (beyond the wall's own motion).
    pub velocity: DVec3,
}

/// Geometry of a wall in its own (unmoved) frame.
pub trait WallGeometry: Send + Sync {
    /// Append to `out` the contacts (overlap > 0) of the sphere `centre`, `radius`, in order
    /// of increasing feature key. Keys must be distinct within one call.
    fn contacts(&self, centre: DVec3, radius: f64, out: &mut Vec<WallContact>);
    /// Called once per force evaluation, before any `contacts`, with the simulated time.
    fn set_time(&mut self, _t: f64) {}
    /// Whether a sphere of `radius` whose centre is within `margin` of `centre` (in the
    /// geometry's frame, as `contacts` takes it) can touch the geometry. The world asks at each
    /// neighbour build, with `margin` covering what the sphere and the wall can move until the
    /// next one, and skips `contacts` for the spheres it says false for until then: it must be
    /// true wherever `contacts` could find a contact, and give the same answer for a centre
    /// moved by a period of the world's periodic axes. The default: always true.
    fn may_touch(&self, _centre: DVec3, _radius: f64, _margin: f64) -> bool {
        true
    }
}

/// Built-in shapes plus user geometry.
pub enum WallShape {
    /// Infinite plane.
    Plane(Plane),
    /// Inside faces of an axis-aligned box.
    Box(AaBox),
    /// Any geometry implementing [`WallGeometry`].
    Custom(Box<dyn WallGeometry>),
}

impl WallShape {
    #[inline]
    pub(crate) fn contacts(&self, centre: DVec3, radius: f64, out: &mut Vec<WallContact>) {
        match self {
            WallShape::Plane(p) => p.contacts(centre, radius, out),
            WallShape::Box(b) => b.contacts(centre, radius, out),
            WallShape::Custom(g) => {
                let n0 = out.len();
                g.contacts(centre, radius, out);
                // Contract: increasing feature keys (the history merge relies on it).
                if out.len() - n0 > 1 {
                    out[n0..].sort_by_key(|c| c.feature);
                }
            }
        }
    }

    fn set_time(&mut self, t: f64) {
        if let WallShape::Custom(g) = self {
            g.set_time(t);
        }
    }
}

/// A wall: shape, motion and material.
pub struct Wall {
    /// Geometry.
    pub shape: WallShape,
    /// Prescribed motion.
    pub motion: Motion,
    /// Index into the world's material table.
    pub material: u16,
    pub(crate) displacement: DVec3,
    pub(crate) velocity: DVec3,
}

impl Wall {
    /// A static wall.
    pub fn new(shape: WallShape, material: u16) -> Wall {
        Wall { shape, motion: Motion::Static, material, displacement: DVec3::ZERO, velocity: DVec3::ZERO }
    }
    /// Builder: set the motion.
    pub fn with_motion(mut self, motion: Motion) -> Wall {
        self.motion = motion;
        self
    }
    /// Displacement of the wall at the last force evaluation.
    pub fn displacement(&self) -> DVec3 {
        self.displacement
    }
    /// Velocity of the wall at the last force evaluation.
    pub fn velocity(&self) -> DVec3 {
        self.velocity
    }

    pub(crate) fn set_time(&mut self, t: f64) {
        let (d, v) = self.motion.state(t);
        self.displacement = d;
        self.velocity = v;
        self.shape.set_time(t);
    }

    /// [`WallGeometry::may_touch`] of a custom wall at the pose of the last `set_time`, `margin`
    /// grown by the most the wall can move from it; a plane or box: true (their contact test
    /// costs no more).
    pub(crate) fn may_touch(&self, centre: DVec3, radius: f64, margin: f64) -> bool {
        match &self.shape {
            WallShape::Custom(g) => g.may_touch(centre - self.displacement, radius, margin + self.motion.excursion()),
            WallShape::Plane(_) | WallShape::Box(_) => true,
        }
    }

    /// Contacts in world coordinates, at the pose of the last `set_time`.
    #[inline]
    pub(crate) fn contacts(&self, centre: DVec3, radius: f64, out: &mut Vec<WallContact>) {
        let n0 = out.len();
        self.shape.contacts(centre - self.displacement, radius, out);
        for c in &mut out[n0..] {
            c.point += self.displacement;
            c.velocity += self.velocity;
        }
    }
}
