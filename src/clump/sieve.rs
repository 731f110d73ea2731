//! The sieve size of a clump: the side of the smallest square opening (in a thin sheet) that
//! the clump can pass through straight, in some orientation. For a direction of travel n and an
//! angle psi of the square about n, the clump fits when both extents of its projection, along
//! the square's sides u and v, are at most the side: the sieve size is the minimum over n and
//! psi of max(extent_u, extent_v). Extents of a union of spheres are exact: max(c.u + r) -
//! min(c.u - r). The minimum is searched deterministically: a Fibonacci set of directions on
//! the half sphere and psi every degree, then a local refinement around the best.
//! A sphere's sieve size is its diameter; a flat particle can pass with its sides along the
//! square's diagonal, below its intermediate dimension.

use glam::DVec3;

use crate::clump::template::Template;

/// Directions of travel tried on the half sphere.
pub const DIRECTIONS: usize = 2000;

fn extent(t: &Template, axis: DVec3) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (c, r) in t.centres.iter().zip(&t.radii) {
        let s = c.dot(axis);
        lo = lo.min(s - r);
        hi = hi.max(s + r);
    }
    hi - lo
}

/// Side of the square needed for direction `n` (unit) and angle `psi` about it.
fn opening(t: &Template, n: DVec3, psi: f64) -> f64 {
    let (u0, v0) = n.any_orthonormal_pair();
    let (s, c) = psi.sin_cos();
    let u = u0 * c + v0 * s;
    let v = v0 * c - u0 * s;
    extent(t, u).max(extent(t, v))
}

fn direction(theta: f64, phi: f64) -> DVec3 {
    DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
}

pub fn sieve_size(t: &Template) -> f64 {
    // coarse search: Fibonacci directions on the upper half sphere, psi every degree
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
    for k in 0..DIRECTIONS {
        let z = 1.0 - (k as f64 + 0.5) / DIRECTIONS as f64;
        let theta = z.acos();
        let phi = golden * k as f64;
        let n = direction(theta, phi);
        for degree in 0..90 {
            let psi = (degree as f64).to_radians();
            let s = opening(t, n, psi);
            if s < best.0 {
                best = (s, theta, phi, psi);
            }
        }
    }
    // refinement: pattern search in (theta, phi, psi) with halving steps
    let (mut s, mut theta, mut phi, mut psi) = best;
    let mut step = 0.05;
    while step > 1e-7 {
        let mut improved = false;
        for (dt, dp, dq) in
            [(1.0, 0.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, -1.0)]
        {
            let (th, ph, ps) = (theta + dt * step, phi + dp * step, psi + dq * step);
            let candidate = opening(t, direction(th, ph), ps);
            if candidate < s {
                (s, theta, phi, psi) = (candidate, th, ph, ps);
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_passes_at_its_diameter() {
        let t = Template::new("s", vec![DVec3::new(1.0, 2.0, 3.0)], vec![0.5]).unwrap();
        assert!((sieve_size(&t) - 1.0).abs() < 1e-12);
    }

    /// A dumbbell passes end first: its sieve size is a sphere's diameter, whatever its length.
    #[test]
    fn a_dumbbell_passes_end_first() {
        let t = Template::new("d", vec![DVec3::ZERO, DVec3::new(1.5, 0.3, -0.2)], vec![0.5, 0.5]).unwrap();
        assert!((sieve_size(&t) - 1.0).abs() < 1e-6, "{}", sieve_size(&t));
    }

    /// A flat plate of 5 x 3 touching spheres (radius 0.5, centres 1 apart) in a plane:
    /// 5 long, 3 wide, 1 thick. Travelling along its length, its cross-section is a stadium of
    /// centre span 2 and radius 0.5; square to the stadium it needs max(3, 1) = 3, its
    /// intermediate dimension, but with the square turned 45 degrees both extents are
    /// 2 cos 45 + 1 = 1 + sqrt(2) = 2.414: the diagonal passage.
    #[test]
    fn a_flat_particle_passes_diagonally_below_its_intermediate_dimension() {
        let mut centres = Vec::new();
        for i in 0..5 {
            for j in 0..3 {
                centres.push(DVec3::new(i as f64, j as f64, 0.0));
            }
        }
        let t = Template::new("plate", centres.clone(), vec![0.5; centres.len()]).unwrap();
        let s = sieve_size(&t);
        let diagonal = 1.0 + 2f64.sqrt();
        assert!(s <= 3.0 && (s - diagonal).abs() < 1e-3, "{s}");
    }
}
