//! Irregular rock-like templates from a few numbers, deterministic in their seed.
//!
//! The rock is an ellipsoid of semi-axes (elongation, 1, flatness) x 0.5 (so its intermediate
//! dimension is 1) filled by `spheres` spheres: one at the centre with the smallest semi-axis
//! as radius, the others centred at random points of the ellipsoid shrunk to 80 %, each about as
//! large as fits inside the ellipsoid there (its distance to the nearest of 4,000 surface
//! points, shrunk by a random factor between 0.8 and 1 for an uneven surface), kept when its
//! radius is at least `min_radius`.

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
    /// Smallest radius of a sphere, as a fraction of the intermediate dimension. Small spheres
    /// carry the whole clump's mass in their contacts: they set the time step (Rayleigh time) and
    /// overlap deepest on impact, so a soft rock needs them not too small.
    pub min_radius: f64,
}

/// The default smallest sphere: 0.2 of the intermediate dimension (the sphere's diameter is 40 %
/// of it), which keeps the Rayleigh time of the study's rock above 4 x its 5 us time step.
pub const DEFAULT_MIN_RADIUS: f64 = 0.2;

/// Points of the ellipsoid's surface (a Fibonacci set of directions, scaled), to measure the
/// room a sphere has: its nearest surface point, to within the set's spacing.
fn surface_points(axes: DVec3) -> Vec<DVec3> {
    let n = 4000;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let ring = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            DVec3::new(ring * phi.cos(), ring * phi.sin(), z) * axes
        })
        .collect()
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
    if !(shape.min_radius > 0.0 && shape.min_radius <= 0.5 * shape.flatness) {
        return Err(format!(
            "min_radius {} is outside (0, flatness / 2 = {}]: no sphere that large fits",
            shape.min_radius,
            0.5 * shape.flatness
        ));
    }
    let axes = DVec3::new(shape.elongation, 1.0, shape.flatness) * 0.5;
    let surface = surface_points(axes);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(GENERATOR_STREAM);
    let mut centres = vec![DVec3::ZERO];
    let mut radii = vec![axes.min_element()];
    let mut tries = 0;
    while centres.len() < shape.spheres && tries < 100_000 {
        tries += 1;
        // a random point of the unit ball, mapped into the ellipsoid shrunk to 80 %
        let u = DVec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>()) * 2.0 - 1.0;
        if u.length_squared() > 1.0 {
            continue;
        }
        let p = u * 0.8 * axes;
        let room = surface.iter().map(|q| (*q - p).length()).fold(f64::INFINITY, f64::min);
        let r = room * (0.8 + 0.2 * rng.random::<f64>());
        if r >= shape.min_radius {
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
        let shape = RockShape { spheres: 12, elongation: 1.8, flatness: 0.6, min_radius: 0.05 };
        let a = rock("r", shape, 5).unwrap();
        assert_eq!(a, rock("r", shape, 5).unwrap());
        assert_ne!(a, rock("r", shape, 6).unwrap());
        assert_eq!(a.centres.len(), 12);
        let (lo, hi) = a.bounds();
        let extent = hi - lo;
        // inside the ellipsoid 1.8 x 1 x 0.6 (to within the surface sampling), and elongated:
        // with 12 random spheres the envelope reaches most, not all, of it
        for (got, want) in [(extent.x, 1.8), (extent.y, 1.0), (extent.z, 0.6)] {
            assert!(got <= want * 1.02 && got >= want * 0.6, "{extent}");
        }
        assert!(extent.x / extent.y > 1.3 && extent.z <= extent.y, "{extent}");
        // the sieve size lies between the thickness and the width of the envelope
        let s = sieve_size(&a);
        assert!(s > extent.z && s <= extent.y + 1e-9, "{s} {extent}");
        let p = mass_properties(&a);
        assert!(p.volume > 0.0 && p.volume < std::f64::consts::PI / 6.0 * 1.8 * 0.6);
    }
}
