//! Shared set-ups for the physics tests.

use dem::contact::timestep::{HertzImpact, hertz_impact};
use dem::*;

pub const E_STUDY: f64 = 5e7;
pub const NU_STUDY: f64 = 0.45;
pub const RHO: f64 = 2700.0;

pub fn material(e: f64, nu: f64, rho: f64) -> Material {
    Material { youngs_modulus: e, poisson_ratio: nu, density: rho }
}

/// One material with interaction (e, μ, μr).
pub fn table1(m: Material, e: f64, mu: f64, mu_r: f64) -> MaterialTable {
    let mut t = MaterialTable::new(vec![m]);
    t.set_interaction(0, 0, Interaction { restitution: e, friction: mu, rolling_friction: mu_r });
    t
}

/// Particle material 0 and wall material 1, particle–wall interaction (e, μ, μr).
pub fn table_wall(p: Material, w: Material, e: f64, mu: f64, mu_r: f64) -> MaterialTable {
    let mut t = MaterialTable::new(vec![p, w]);
    let it = Interaction { restitution: e, friction: mu, rolling_friction: mu_r };
    t.set_interaction(0, 0, it);
    t.set_interaction(0, 1, it);
    t
}

pub fn sphere_mass(r: f64, rho: f64) -> f64 {
    rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

pub fn cfg(dt: f64, gravity: DVec3) -> WorldConfig {
    let mut c = WorldConfig::new(dt);
    c.gravity = gravity;
    c
}

/// Measured quantities of one binary impact.
#[derive(Debug, Clone, Copy)]
pub struct Impact {
    pub e_out: f64,
    pub steps: u64,
    pub delta_max: f64,
    pub force_max: f64,
    pub contact_time: f64,
}

/// Head-on impact of two spheres along x starting 1e-12 m apart (as the Appendix A script),
/// relative speed v; steps until they separate. Returns restitution, steps, δ_max, F_max.
pub fn head_on(tab: MaterialTable, r1: f64, r2: f64, v: f64, dt: f64, limit_force: bool) -> Impact {
    let mut c = cfg(dt, DVec3::ZERO);
    c.model.limit_force = limit_force;
    c.skin = 0.5 * r1.min(r2);
    let mut w = World::new(c, tab);
    let m1 = sphere_mass(r1, w.materials().material(0).density);
    let m2 = sphere_mass(r2, w.materials().material(0).density);
    // centre-of-mass frame: v1 m1 = −v2 m2, v1 − v2 = −v (approaching)
    let v1 = -v * m2 / (m1 + m2);
    let v2 = v * m1 / (m1 + m2);
    let gap = 1e-12;
    w.add_particle(ParticleInit {
        id: 1,
        position: DVec3::new(r1 + r2 + gap, 0.0, 0.0),
        velocity: DVec3::new(v1, 0.0, 0.0),
        omega: DVec3::ZERO,
        radius: r1,
        material: 0,
    });
    w.add_particle(ParticleInit {
        id: 2,
        position: DVec3::ZERO,
        velocity: DVec3::new(v2, 0.0, 0.0),
        omega: DVec3::ZERO,
        radius: r2,
        material: 0,
    });
    let (mut touched, mut dmax, mut fmax, mut csteps) = (false, 0.0f64, 0.0f64, 0u64);
    for n in 1..10_000_000u64 {
        w.step();
        let p = w.particles();
        let i1 = p.index_of(1).unwrap();
        let i2 = p.index_of(2).unwrap();
        let d = (p.positions()[i1] - p.positions()[i2]).length();
        let delta = r1 + r2 - d;
        if delta > 0.0 {
            touched = true;
            csteps += 1;
            dmax = dmax.max(delta);
            fmax = fmax.max(p.forces()[i1].length());
        } else if touched {
            let vrel = p.velocities()[i1].x - p.velocities()[i2].x;
            return Impact {
                e_out: vrel / v,
                steps: n,
                delta_max: dmax,
                force_max: fmax,
                contact_time: csteps as f64 * dt,
            };
        }
    }
    panic!("no separation");
}

/// Sphere of radius r dropped on the plane z = 0 (wall material 1) with normal speed v from
/// just above contact, no gravity. Returns rebound measures.
pub fn on_wall(tab: MaterialTable, r: f64, v: f64, dt: f64) -> Impact {
    let mut c = cfg(dt, DVec3::ZERO);
    c.skin = 0.5 * r;
    let mut w = World::new(c, tab);
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
    w.add_particle(ParticleInit {
        id: 1,
        position: DVec3::new(0.0, 0.0, r + 1e-12),
        velocity: DVec3::new(0.0, 0.0, -v),
        omega: DVec3::ZERO,
        radius: r,
        material: 0,
    });
    let (mut touched, mut dmax, mut fmax, mut csteps) = (false, 0.0f64, 0.0f64, 0u64);
    for n in 1..10_000_000u64 {
        w.step();
        let p = w.particles();
        let delta = r - p.positions()[0].z;
        if delta > 0.0 {
            touched = true;
            csteps += 1;
            dmax = dmax.max(delta);
            fmax = fmax.max(p.forces()[0].length());
        } else if touched {
            return Impact {
                e_out: p.velocities()[0].z / v,
                steps: n,
                delta_max: dmax,
                force_max: fmax,
                contact_time: csteps as f64 * dt,
            };
        }
    }
    panic!("no separation");
}

/// Closed-form elastic impact for a pair of materials of `tab` (0,0) with radii r1, r2.
pub fn hertz_pair(tab: &MaterialTable, r1: f64, r2: f64, v: f64) -> HertzImpact {
    let rho = tab.material(0).density;
    let (m1, m2) = (sphere_mass(r1, rho), sphere_mass(r2, rho));
    hertz_impact(tab.pair(0, 0).y_eff, r1 * r2 / (r1 + r2), m1 * m2 / (m1 + m2), v)
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
