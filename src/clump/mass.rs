//! Mass properties of a clump (the union of its spheres, overlaps counted once), computed
//! deterministically by column integration: on a square grid in x and y (midpoint rule), the
//! spheres over each grid point cut the vertical line in intervals whose union is integrated in
//! z exactly (length, first and second moments). The x^2 and y^2 moments carry the midpoint
//! rule's cell correction h^2/12. With 40 grid cells per radius of the smallest sphere the
//! volume of a single sphere is within 0.02 % (docs/validation.md §2.2 asks for < 0.1 %).
//! Principal moments and axes come from nalgebra's symmetric eigen-decomposition.

use glam::{DMat3, DVec3};
use nalgebra::{Matrix3, SymmetricEigen};

use crate::clump::template::Template;

/// Grid cells per radius of the smallest sphere.
pub const CELLS_PER_RADIUS: f64 = 40.0;
/// Cap on the grid size per direction (a very elongated template is integrated less finely).
pub const MAX_CELLS: usize = 4000;

#[derive(Debug, Clone, PartialEq)]
pub struct MassProperties {
    /// Volume of the union of the spheres, m3 (template units cubed).
    pub volume: f64,
    /// Centre of mass in the template frame.
    pub centre_of_mass: DVec3,
    /// Inertia tensor about the centre of mass per unit density (multiply by rho).
    pub inertia_per_density: DMat3,
    /// Principal moments per unit density, ascending.
    pub principal_moments_per_density: DVec3,
    /// Principal axes as columns (right-handed), matching the moments.
    pub principal_axes: DMat3,
    /// Largest distance from the centre of mass to the clump's surface.
    pub bounding_radius: f64,
    /// Radius of the sphere of equal volume.
    pub equivalent_radius: f64,
}

pub fn mass_properties(t: &Template) -> MassProperties {
    let r_min = t.radii.iter().copied().fold(f64::INFINITY, f64::min);
    let (lo, hi) = t.bounds();
    let extent = hi - lo;
    let h = (r_min / CELLS_PER_RADIUS).max(extent.x.max(extent.y) / MAX_CELLS as f64);
    let nx = (extent.x / h).ceil() as usize;
    let ny = (extent.y / h).ceil() as usize;
    let (hx, hy) = (extent.x / nx as f64, extent.y / ny as f64);
    let cell = hx * hy;

    // moments: 1, x, y, z, xx, yy, zz, xy, xz, yz
    let mut m = [0.0f64; 10];
    let mut intervals: Vec<(f64, f64)> = Vec::with_capacity(t.radii.len());
    for i in 0..nx {
        let x = lo.x + (i as f64 + 0.5) * hx;
        for j in 0..ny {
            let y = lo.y + (j as f64 + 0.5) * hy;
            intervals.clear();
            for (c, r) in t.centres.iter().zip(&t.radii) {
                let rho2 = (x - c.x).powi(2) + (y - c.y).powi(2);
                if rho2 < r * r {
                    let half = (r * r - rho2).sqrt();
                    intervals.push((c.z - half, c.z + half));
                }
            }
            if intervals.is_empty() {
                continue;
            }
            intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (mut length, mut z1, mut z2) = (0.0, 0.0, 0.0);
            let mut current = intervals[0];
            let mut add = |(a, b): (f64, f64)| {
                length += b - a;
                z1 += 0.5 * (b * b - a * a);
                z2 += (b * b * b - a * a * a) / 3.0;
            };
            for &next in &intervals[1..] {
                if next.0 <= current.1 {
                    current.1 = current.1.max(next.1);
                } else {
                    add(current);
                    current = next;
                }
            }
            add(current);
            m[0] += length;
            m[1] += x * length;
            m[2] += y * length;
            m[3] += z1;
            m[4] += (x * x + hx * hx / 12.0) * length;
            m[5] += (y * y + hy * hy / 12.0) * length;
            m[6] += z2;
            m[7] += x * y * length;
            m[8] += x * z1;
            m[9] += y * z1;
        }
    }
    for v in &mut m {
        *v *= cell;
    }
    let volume = m[0];
    let c = DVec3::new(m[1], m[2], m[3]) / volume;
    // second moments about the centre of mass
    let xx = m[4] - volume * c.x * c.x;
    let yy = m[5] - volume * c.y * c.y;
    let zz = m[6] - volume * c.z * c.z;
    let xy = m[7] - volume * c.x * c.y;
    let xz = m[8] - volume * c.x * c.z;
    let yz = m[9] - volume * c.y * c.z;
    let inertia =
        DMat3::from_cols(DVec3::new(yy + zz, -xy, -xz), DVec3::new(-xy, xx + zz, -yz), DVec3::new(-xz, -yz, xx + yy));
    let (moments, axes) = principal(&inertia);
    let bounding_radius = t.centres.iter().zip(&t.radii).map(|(p, r)| (*p - c).length() + r).fold(0.0, f64::max);
    MassProperties {
        volume,
        centre_of_mass: c,
        inertia_per_density: inertia,
        principal_moments_per_density: moments,
        principal_axes: axes,
        bounding_radius,
        equivalent_radius: (3.0 * volume / (4.0 * std::f64::consts::PI)).cbrt(),
    }
}

/// Ascending principal moments and right-handed axes (columns) of a symmetric tensor.
fn principal(inertia: &DMat3) -> (DVec3, DMat3) {
    let a = inertia.to_cols_array_2d();
    let matrix = Matrix3::from_fn(|r, c| a[c][r]);
    let eigen = SymmetricEigen::new(matrix);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    let column = |k: usize| {
        let v = eigen.eigenvectors.column(order[k]);
        DVec3::new(v[0], v[1], v[2])
    };
    let (e0, e1) = (column(0), column(1));
    // right-handed: the third axis is the cross product of the first two
    let e2 = e0.cross(e1);
    let moments = DVec3::new(eigen.eigenvalues[order[0]], eigen.eigenvalues[order[1]], eigen.eigenvalues[order[2]]);
    (moments, DMat3::from_cols(e0, e1, e2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn template(spheres: &[([f64; 3], f64)]) -> Template {
        Template::new(
            "test",
            spheres.iter().map(|(c, _)| DVec3::from(*c)).collect(),
            spheres.iter().map(|(_, r)| *r).collect(),
        )
        .unwrap()
    }

    /// A single sphere: V = 4/3 pi R^3, I = 2/5 m R^2 on every axis, centred.
    #[test]
    fn one_sphere_clump_is_the_sphere() {
        let p = mass_properties(&template(&[([0.1, -0.2, 0.3], 0.5)]));
        let v = 4.0 / 3.0 * PI * 0.125;
        assert!((p.volume / v - 1.0).abs() < 2e-4, "{}", p.volume / v);
        assert!((p.centre_of_mass - DVec3::new(0.1, -0.2, 0.3)).length() < 1e-6);
        let i = 0.4 * v * 0.25;
        for k in 0..3 {
            // within 0.1 %, the accuracy docs/validation.md §2.2 asks of mass properties
            assert!(
                (p.principal_moments_per_density[k] / i - 1.0).abs() < 1e-3,
                "{:?}",
                p.principal_moments_per_density
            );
        }
        assert!((p.bounding_radius - 0.5).abs() < 1e-12);
    }

    /// docs/validation.md §6 T18: two spheres of radius R with centres d = R apart:
    /// V = 2 (4/3) pi R^3 - pi (4R + d)(2R - d)^2 / 12 = 7.0686 R^3.
    #[test]
    fn two_overlapping_spheres_count_the_lens_once() {
        let r = 1.0;
        let d = 1.0;
        let p = mass_properties(&template(&[([0.0, 0.0, 0.0], r), ([d, 0.0, 0.0], r)]));
        let exact = 2.0 * 4.0 / 3.0 * PI * r.powi(3) - PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
        assert!((exact - 7.0686).abs() < 1e-4);
        assert!((p.volume / exact - 1.0).abs() < 1e-3, "{} vs {exact}", p.volume);
        assert!((p.centre_of_mass - DVec3::new(0.5, 0.0, 0.0)).length() < 1e-6);
        // the long axis (smallest moment) is x
        assert!(p.principal_axes.col(0).x.abs() > 0.999_999);
        assert!((p.principal_axes.determinant() - 1.0).abs() < 1e-12);
    }
}
