//! Friction and rolling: T10, T11, T12, T13.

use crate::common::*;
use dem::*;

const R: f64 = 1.4e-3;
const G: f64 = 9.81;

fn floor_world(dt: f64, gravity: DVec3, e: f64, mu: f64, mu_r: f64, rolling: RollingModel) -> World {
    let m = material(E_STUDY, NU_STUDY, RHO);
    let mut c = cfg(dt, gravity);
    c.model.rolling = rolling;
    let mut w = World::new(c, table_wall(m, m, e, mu, mu_r));
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
    w
}

/// Static overlap of a sphere resting on the floor (wall: R* = R, m* = m).
fn d_static(w: &World, r: f64, g: f64) -> f64 {
    let y = w.materials().pair(0, 1).y_eff;
    (3.0 * sphere_mass(r, RHO) * g / (4.0 * y * r.sqrt())).powf(2.0 / 3.0)
}

fn angular_momentum(w: &World) -> DVec3 {
    let p = w.particles();
    let mut l = DVec3::ZERO;
    for i in 0..p.len() {
        let m = p.masses()[i];
        let inertia = 0.4 * m * p.radii()[i] * p.radii()[i];
        l += p.positions()[i].cross(p.velocities()[i] * m) + p.omegas()[i] * inertia;
    }
    l
}

/// T10: oblique frictional impact of two spheres (different sizes, spinning, μ = 0.5, e = 0.3)
/// conserves Σ(x × m v + I ω) to round-off — the pair torques are −cri (en × Ft) and −crj (en × Ft)
/// with cri + crj = r, and the rolling torques ±M cancel, so velocity Verlet conserves L exactly in
/// exact arithmetic. Tolerance 1e-13 of the scale m v R (a few hundred steps of ~1e-16 round-off).
#[test]
fn oblique_frictional_impact_conserves_angular_momentum() {
    for rolling in [RollingModel::None, RollingModel::Cdt, RollingModel::Epsd2] {
        let m = material(E_STUDY, NU_STUDY, RHO);
        let mut c = cfg(1e-6, DVec3::ZERO);
        c.model.rolling = rolling;
        let mut w = World::new(c, table1(m, 0.3, 0.5, 0.05));
        let (r1, r2) = (1.4e-3, 2.5e-3);
        w.add_particle(ParticleInit {
            id: 1,
            position: DVec3::new(0.0, 0.0, 0.0),
            velocity: DVec3::new(1.0, 0.3, -0.2),
            omega: DVec3::new(50.0, -20.0, 300.0),
            radius: r1,
            material: 0,
        });
        w.add_particle(ParticleInit {
            id: 2,
            position: DVec3::new(r1 + r2 + 1e-6, 1.5e-3, 0.4e-3),
            velocity: DVec3::new(-0.5, 0.0, 0.1),
            omega: DVec3::new(-10.0, 80.0, 0.0),
            radius: r2,
            material: 0,
        });
        let l0 = angular_momentum(&w);
        let p0: DVec3 = (0..2).map(|i| w.particles().velocities()[i] * w.particles().masses()[i]).sum();
        let scale = sphere_mass(r1, RHO) * 1.0 * r2;
        let mut max_dev = 0.0f64;
        let mut contact_steps = 0;
        for _ in 0..2000 {
            w.step();
            if w.contact_stats().pair_contacts > 0 {
                contact_steps += 1;
            }
            max_dev = max_dev.max((angular_momentum(&w) - l0).length());
        }
        let p1: DVec3 = (0..2).map(|i| w.particles().velocities()[i] * w.particles().masses()[i]).sum();
        assert!(contact_steps > 50, "{rolling:?}: contact lasted {contact_steps} steps");
        assert!(max_dev < 1e-13 * scale, "{rolling:?}: |ΔL| = {max_dev:e} (scale {scale:e})");
        assert!((p1 - p0).length() < 1e-14 * sphere_mass(r1, RHO), "{rolling:?}: momentum {:?}", p1 - p0);
    }
}

/// T11: Coulomb with history. A sphere with locked rotation (a "block") on an incline (gravity
/// tilted by α), μ = 0.5. tan α = 0.4 < μ: it sticks — after settling (0.2 s) no creep above 1e-9
/// m/s; tan α = 0.6 > μ: it slides with a = g (sin α − μ cos α), measured between 0.1 and 0.3 s
/// (normal transients gone; F_n = m g cos α then): tolerance 0.2 %.
#[test]
fn incline_stick_and_slide() {
    for &(tan_a, slides) in &[(0.4f64, false), (0.6, true)] {
        let a = tan_a.atan();
        let g = DVec3::new(G * a.sin(), 0.0, -G * a.cos());
        let mut w = floor_world(5e-6, g, 0.3, 0.5, 0.0, RollingModel::None);
        let dz = d_static(&w, R, G * a.cos());
        w.add_particle(ParticleInit::at_rest(1, DVec3::new(0.0, 0.0, R - dz), R, 0));
        w.lock_rotation(0);
        w.run(20_000); // 0.1 s
        let v1 = w.particles().velocities()[0].x;
        let mut vmax = 0.0f64;
        for _ in 0..40_000 {
            w.step();
            vmax = vmax.max(w.particles().velocities()[0].length());
        }
        let v2 = w.particles().velocities()[0].x;
        if slides {
            let acc = (v2 - v1) / 0.2;
            let expect = G * (a.sin() - 0.5 * a.cos());
            assert!(rel(acc, expect) < 2e-3, "a = {acc}, expected {expect}");
        } else {
            assert!(vmax < 1e-9, "creeps at {vmax} m/s");
        }
    }
}

/// T12: sliding to rolling. v0 = 1 m/s, ω0 = 0, μ = 0.5 on a plane: dv/dt = −μg while sliding,
/// rolling from t* = 2 v0/(7 μ g) = 58.3 ms at v_f = 5/7 v0. The rolling condition holds at the
/// lever arm cr = R − δ/2 (δ/R ≈ 1e-3), which shifts v_f by < 0.05 %: tolerance 0.2 % on v_f and
/// 1 % on t* (detected when the contact slip falls below 1 % of v0).
#[test]
fn sliding_sphere_starts_rolling() {
    let mut w = floor_world(5e-6, DVec3::new(0.0, 0.0, -G), 0.3, 0.5, 0.0, RollingModel::None);
    let dz = d_static(&w, R, G);
    w.add_particle(ParticleInit {
        id: 1,
        position: DVec3::new(0.0, 0.0, R - dz),
        velocity: DVec3::X,
        omega: DVec3::ZERO,
        radius: R,
        material: 0,
    });
    let t_star = 2.0 / (7.0 * 0.5 * G);
    let mut t_roll = None;
    while w.time() < 0.12 {
        w.step();
        let p = w.particles();
        let slip = p.velocities()[0].x - p.omegas()[0].y * R;
        if t_roll.is_none() && slip < 0.01 {
            t_roll = Some(w.time());
        }
    }
    let vf = w.particles().velocities()[0].x;
    assert!(rel(vf, 5.0 / 7.0) < 2e-3, "v_f = {vf}");
    let t = t_roll.expect("never rolled");
    // slip falls linearly at (7/2) μ g: 1 % of v0 is reached 1 % before t*
    assert!(rel(t, 0.99 * t_star) < 0.01, "t* = {t}, expected {}", t_star);
}

/// T13: rolling resistance. A sphere rolling at 0.1 m/s on a plane, μ = 0.5, μr = 0.01.
/// CDT on a wall: M = μr k_n δ cr, so a = M cr/(I + m cr²) = (5/7) μr g (1 − O(δ/R));
/// docs/validation.md §6 T13 writes ×(1 − δ/2R); both are 0.0700 m/s² to 1e-3 here
/// (δ/R = 1.1e-3). Tolerance 0.5 %.
/// At rest CDT chatters: its torque flips sign every step (the half-step ω flips; the full-step ω
/// stays below μr m g R dt / I), while EPSD2 (spring, limit μr|F_n|R) decelerates the same way while
/// rolling and then stops without chatter.
#[test]
fn rolling_friction_cdt_and_epsd2() {
    let v0 = 0.1;
    let expect = 5.0 / 7.0 * 0.01 * G;
    for model in [RollingModel::Cdt, RollingModel::Epsd2] {
        let mut w = floor_world(5e-6, DVec3::new(0.0, 0.0, -G), 0.3, 0.5, 0.01, model);
        let dz = d_static(&w, R, G);
        w.add_particle(ParticleInit {
            id: 1,
            position: DVec3::new(0.0, 0.0, R - dz),
            velocity: DVec3::new(v0, 0.0, 0.0),
            omega: DVec3::new(0.0, v0 / (R - dz / 2.0), 0.0),
            radius: R,
            material: 0,
        });
        w.run(20_000); // 0.1 s
        let v1 = w.particles().velocities()[0].x;
        w.run(40_000); // to 0.3 s
        let v2 = w.particles().velocities()[0].x;
        let acc = (v1 - v2) / 0.2;
        assert!(rel(acc, expect) < 5e-3, "{model:?}: deceleration {acc}, expected {expect}");
        // stops at v0/a ≈ 1.43 s; look at it from 1.6 s to 1.7 s
        while w.time() < 1.6 {
            w.step();
        }
        let m = sphere_mass(R, RHO);
        let inertia = 0.4 * m * R * R;
        let jitter = 0.01 * m * G * R * 5e-6 / inertia;
        let (mut wmax, mut flips, mut last) = (0.0f64, 0, 0.0f64);
        for _ in 0..20_000 {
            w.step();
            let wy = w.particles().omegas()[0].y;
            let ty = w.particles().torques()[0].y;
            wmax = wmax.max(wy.abs());
            if ty * last < 0.0 {
                flips += 1;
            }
            last = ty;
        }
        let v = w.particles().velocities()[0].length();
        eprintln!("{model:?}: at rest |ω| max {wmax:e} (bound {jitter:e}), sign flips {flips}, v {v:e}");
        match model {
            RollingModel::Cdt => {
                assert!(wmax <= 1.01 * jitter && flips > 1000, "CDT: |ω| {wmax} > {jitter} or no chatter ({flips})")
            }
            // EPSD2: a decaying elastic oscillation (a few hundred sign changes over 20000 steps,
            // not one per step) at round-off amplitude
            _ => assert!(wmax < 1e-9 * jitter && flips < 1000 && v < 1e-12, "EPSD2: |ω| {wmax}, {flips} flips, v {v}"),
        }
    }
}
