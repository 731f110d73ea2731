//! Irregular rock-like templates from a few numbers, deterministic in their seed.
//!
//! The rock is an ellipsoid of semi-axes (elongation, 1, flatness) x 0.5 (so its intermediate
//! dimension is 1) filled by `spheres` spheres: one at the centre with the smallest semi-axis
//! as radius, the others centred at random points of the inner half of the ellipsoid, each as
//! large as fits inside the ellipsoid there (its distance to the surface along the ellipsoid's
//! own metric, shrunk by a random factor between 0.75 and 1 for an uneven surface).

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::clump::template::Template;

/// The stream of the template generator (the feeder uses another).
pub const GENERATOR_STREAM: u64 = 2;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RockShape {
    pub spheres: usize,
    /// Longest / intermediate dimension, >= 1.
    pub elongation: f64,
    /// Shortest / intermediate dimension, in (0, 1].
    pub flatness: f64,
}

pub fn rock(name: &str, shape: RockShape, seed: u64) -> Result<Template, String> {
    if shape.spheres == 0 {
        return Err("a rock needs at least one sphere".to_string());
    }
    if !(shape.elongation >= 1.0 && shape.elongation.is_finite()) {
        return Err(format!("elongation {} is below 1", shape.elongation));
    }
    if !(shape.flatness > 0.0 && shape.flatness <= 1.0) {
        return Err(format!("flatness {} is outside (0, 1]", shape.flatness));
    }
    let axes = DVec3::new(shape.elongation, 1.0, shape.flatness) * 0.5;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(GENERATOR_STREAM);
    let mut centres = vec![DVec3::ZERO];
    let mut radii = vec![axes.min_element()];
    while centres.len() < shape.spheres {
        // a random point of the unit ball, mapped into the inner half of the ellipsoid
        let u = DVec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>()) * 2.0 - 1.0;
        if u.length_squared() > 1.0 {
            continue;
        }
        let p = u * 0.5 * axes;
        // distance to the surface, approximated by the gap in the ellipsoid's normalised radius
        // times the smallest semi-axis (a sphere that fits in every direction)
        let rho = (p / axes).length();
        let room = (1.0 - rho) * axes.min_element();
        let r = room * (0.75 + 0.25 * rng.random::<f64>());
        if r > 0.05 * axes.min_element() {
            centres.push(p);
            radii.push(r);
        }
    }
    Template::new(name, centres, radii)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clump::{mass_properties, sieve_size};

    #[test]
    fn rocks_are_deterministic_and_as_elongated_as_asked() {
        let shape = RockShape { spheres: 12, elongation: 1.8, flatness: 0.6 };
        let a = rock("r", shape, 5).unwrap();
        assert_eq!(a, rock("r", shape, 5).unwrap());
        assert_ne!(a, rock("r", shape, 6).unwrap());
        assert_eq!(a.centres.len(), 12);
        let (lo, hi) = a.bounds();
        let extent = hi - lo;
        // every sphere lies inside the ellipsoid of axes 1.8 x 1 x 0.6
        assert!(extent.x <= 1.8 + 1e-12 && extent.y <= 1.0 + 1e-12 && extent.z <= 0.6 + 1e-12, "{extent}");
        assert!(extent.x > extent.y && extent.y > extent.z, "{extent}");
        // the sieve size lies between the thickness and the width of the envelope
        let s = sieve_size(&a);
        assert!(s > extent.z && s <= extent.y + 1e-9, "{s} {extent}");
        let p = mass_properties(&a);
        assert!(p.volume > 0.0 && p.volume < std::f64::consts::PI / 6.0 * 1.8 * 0.6);
    }
}
