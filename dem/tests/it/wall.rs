//! Sphere–wall tests: T4, T8, T16, Chung & Ooi tests 2 and 4.

use crate::common::*;
use dem::contact::timestep::hertz_impact;
use dem::*;

/// T4: stiff (steel) wall, soft particle: Y* = 6.27e7 Pa; R = 1.4 mm at 1 m/s: t_c = 128 µs (25
/// steps), δ_max/R = 0.031 (1 m/s), 0.075 (3 m/s); e_out = input e. dt = 5e-6 as in the study.
/// Tolerances as T1 (sampling of the peak at ~25 steps: 0.5 %, so 1 % on δ) and T2 (±0.005 on e).
#[test]
fn stiff_wall_soft_particle() {
    let p = material(E_STUDY, NU_STUDY, RHO);
    let steel = material(2e11, 0.3, 7800.0);
    let dt = 5e-6;
    let tab = table_wall(p, steel, 0.3, 0.0, 0.0);
    assert!(rel(tab.pair(0, 1).y_eff, 6.27e7) < 1e-3);
    for &r in &[1.4e-3, 13.3e-3] {
        for &(v, dr) in &[(1.0, 0.031), (3.0, 0.075)] {
            let el = on_wall(table_wall(p, steel, 1.0, 0.0, 0.0), r, v, dt);
            let h = hertz_impact(tab.pair(0, 1).y_eff, r, sphere_mass(r, RHO), v);
            assert!((h.delta_max / r - dr).abs() < 0.0006, "closed form δ/R {}", h.delta_max / r);
            assert!(rel(el.delta_max, h.delta_max) < 0.01, "R {r} v {v}: δ {} vs {}", el.delta_max, h.delta_max);
            if r == 1.4e-3 && v == 1.0 {
                assert!((h.contact_time - 128e-6).abs() < 1e-6, "t_c {}", h.contact_time);
                assert!((el.contact_time - h.contact_time).abs() < 1.5 * dt, "t_c {}", el.contact_time);
            }
            let d = on_wall(table_wall(p, steel, 0.3, 0.0, 0.0), r, v, dt);
            assert!((d.e_out - 0.3).abs() < 0.005, "R {r} v {v}: e_out {}", d.e_out);
        }
    }
}

/// T8: sphere R = 1.4 mm dropped from 0.1 m on a plane, e = 1, μ = 0, dt = 5e-6: the apex after
/// 1000 bounces is within 0.1 % of 0.1 m (docs/validation.md §6 T8). Measured apex heights of the
/// centre minus R (the drop height of the lowest point).
#[test]
fn elastic_bounce_keeps_apex_height() {
    let r = 1.4e-3;
    let h0 = 0.1;
    let tab = table_wall(material(E_STUDY, NU_STUDY, RHO), material(E_STUDY, NU_STUDY, RHO), 1.0, 0.0, 0.0);
    let mut c = cfg(5e-6, DVec3::new(0.0, 0.0, -9.81));
    c.skin = 1e-3;
    let mut w = World::new(c, tab);
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
    w.add_particle(ParticleInit::at_rest(1, DVec3::new(0.0, 0.0, r + h0), r, 0));
    let mut bounces = 0;
    let mut apex = 0.0f64;
    let mut in_contact = false;
    let mut apexes = Vec::new();
    while bounces < 1000 {
        w.step();
        let z = w.particles().positions()[0].z;
        apex = apex.max(z - r);
        let c = z < r;
        if c && !in_contact {
            bounces += 1;
            apexes.push(apex);
            apex = 0.0;
        }
        in_contact = c;
    }
    // the apex of the flight after bounce 1000
    while w.particles().positions()[0].z < r || w.particles().velocities()[0].z > 0.0 {
        w.step();
        apex = apex.max(w.particles().positions()[0].z - r);
    }
    eprintln!("apex after 1 bounce {:.6}, after 1000 {:.6}", apexes[1], apex);
    assert!(rel(apex, h0) < 1e-3, "apex {apex}");
}

/// T16: sphere (R = 5 mm) resting on a plate z = A sin ωt, A = 4 mm, f = 25 Hz (Γ = Aω²/g =
/// 10.06). A rigid contact lets go when the plate's acceleration reaches −g, at ωt = asin(1/Γ) =
/// 5.70°. A compliant contact lets go later: after that instant the plate pulls away with relative
/// acceleration ≈ Γ g ω (t − t0), and the sphere stays in contact until the gap opened equals the
/// static overlap δ_s, i.e. a lag of at most ω Δt = (6 δ_s / A)^{1/3} (free-fall bound; the spring
/// still pushes, so less). So the measured phase must lie in [5.70°, 5.70° + lag] and approach 5.70°
/// as the contact stiffens: E = 5e7 (the study, δ_s = 2.8 µm, lag bound 9.2°), 5e9, 5e11 (within 1°).
/// With Γ = 0.5 the sphere never leaves the plate and gains no energy (relative speed < 1 mm/s).
#[test]
fn vibrating_plate_first_lift_off_phase() {
    let f = 25.0;
    let om = 2.0 * std::f64::consts::PI * f;
    let g = 9.81;
    let r = 5e-3;
    let run = |e_mod: f64, amp: f64, steps: u64, dt: f64| -> (Option<f64>, f64, f64) {
        let m_ = material(e_mod, NU_STUDY, RHO);
        let tab = table_wall(m_, m_, 0.3, 0.5, 0.0);
        let y = tab.pair(0, 1).y_eff;
        let m = sphere_mass(r, RHO);
        let d_static = (3.0 * m * g / (4.0 * y * r.sqrt())).powf(2.0 / 3.0);
        let mut w = World::new(cfg(dt, DVec3::new(0.0, 0.0, -g)), tab);
        w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1).with_motion(Motion::sinusoidal(
            DVec3::Z,
            amp,
            f,
            0.0,
        )));
        w.add_particle(ParticleInit {
            id: 1,
            position: DVec3::new(0.0, 0.0, r - d_static),
            velocity: DVec3::new(0.0, 0.0, amp * om),
            omega: DVec3::ZERO,
            radius: r,
            material: 0,
        });
        let mut max_rel_speed = 0.0f64;
        for _ in 0..steps {
            w.step();
            let t = w.time();
            if w.wall_contacts().is_empty() {
                return (Some((om * t).to_degrees()), max_rel_speed, d_static);
            }
            let vp = amp * om * (om * t).cos();
            max_rel_speed = max_rel_speed.max((w.particles().velocities()[0].z - vp).abs());
        }
        (None, max_rel_speed, d_static)
    };
    let gamma = 0.004 * om * om / g;
    assert!((gamma - 10.06).abs() < 0.01);
    let expect = (1.0 / gamma).asin().to_degrees();
    let mut last = f64::INFINITY;
    for &(e_mod, dt) in &[(5e7, 5e-6), (5e9, 1e-6), (5e11, 2e-7)] {
        let (phase, _, ds) = run(e_mod, 0.004, (0.01 / dt) as u64, dt);
        let phase = phase.expect("no lift-off");
        let lag = (6.0 * ds / 0.004f64).cbrt().to_degrees();
        eprintln!("E {e_mod:e}: lift-off at {phase:.3}°, rigid {expect:.3}°, lag bound {lag:.2}°");
        assert!(
            phase > expect && phase < expect + lag,
            "E {e_mod}: lift-off at {phase}°, expected in [{expect}, {}]",
            expect + lag
        );
        assert!(phase < last, "lift-off phase does not approach the rigid value as E grows");
        last = phase;
    }
    assert!(last - expect < 1.0, "stiff contact lifts off at {last}°");
    let (phase, vrel, _) = run(5e7, 0.004 * 0.5 / gamma, 80_000, 5e-6);
    assert!(phase.is_none(), "lifted off at {phase:?} with Γ = 0.5");
    assert!(vrel < 1e-3, "relative speed {vrel}");
}

/// Chung & Ooi (2011) test 2: elastic sphere–rigid plane, R = 0.1 m, v = 0.2 m/s. Al alloy:
/// F_max = 11.37 kN, δ_max = 49.7 µm, t_c = 732 µs; Mg alloy: 7.23 kN, 52.1 µm, 767 µs (rigid
/// wall: Y* = E/(1−ν²)). dt = t_c/200; tolerance 0.2 % (printed digits), t_c one step + 0.3 %.
#[test]
fn chung_ooi_2_elastic_sphere_rigid_plane() {
    for &(e, nu, rho, f, d, t) in
        &[(7.0e10, 0.30, 2699.0, 11.37e3, 49.7e-6, 732e-6), (4.0e10, 0.35, 1800.0, 7.23e3, 52.1e-6, 767e-6)]
    {
        let rigid = material(f64::INFINITY, 0.3, 7800.0);
        let tab = table_wall(material(e, nu, rho), rigid, 1.0, 0.0, 0.0);
        assert!(rel(tab.pair(0, 1).y_eff, e / (1.0 - nu * nu)) < 1e-12);
        let dt = t / 200.0;
        let imp = on_wall(tab, 0.1, 0.2, dt);
        assert!(rel(imp.force_max, f) < 0.002, "F {} vs {f}", imp.force_max);
        assert!(rel(imp.delta_max, d) < 0.002, "δ {} vs {d}", imp.delta_max);
        assert!((imp.contact_time - t).abs() < dt + 0.003 * t, "t_c {} vs {t}", imp.contact_time);
    }
}

/// Chung & Ooi (2011) test 4: oblique impact of an Al oxide sphere (R = 2.5 mm) on an Al alloy
/// plane, |V| = 3.9 m/s at θ from the normal, e = 0.98, μ = 0.092. Expected
/// (docs/validation.md §4.1, rigid-body/Coulomb): gross sliding for θ > θ_c = 32.5°:
/// e_t = 1 − μ(1+e)/tanθ, ω' = 5/2 μ(1+e) V_n / R, tan θ'_patch = (tanθ − 3.5 μ(1+e))/e;
/// sticking below: e_t → 5/7, ω' = 5/7 V_t / R, patch angle ≤ 0. Kratos compares with the
/// paper's curves at 1.6–2.5 % aggregate relative error; those curves are not in this repository,
/// so: in gross sliding (θ ≥ 40°) the Coulomb limit holds through the contact and the rigid-body
/// values are exact, 2 % on e_t and ω' and 1° on the patch angle (measured: < 0.3 %); in the
/// sticking regime (10–30°) the tangential compliance reverses the contact-point velocity, so
/// e_t < 5/7 < ... and a negative rebound angle (the shape of Maw et al. 1976 and of the Kharaz
/// data), which a code without tangential elasticity (or with a wrong lever arm) fails.
#[test]
fn chung_ooi_4_oblique_impact_rebound() {
    let sp = material(3.8e11, 0.23, 4000.0);
    let pl = material(7.0e10, 0.33, 2700.0);
    let (r, v, e, mu) = (2.5e-3, 3.9, 0.98, 0.092);
    let table = [
        (5.0, 0.714, 97.0),
        (10.0, 0.714, 194.0),
        (20.0, 0.714, 381.0),
        (30.0, 0.714, 557.0),
        (40.0, 0.783, 544.0),
        (50.0, 0.847, 457.0),
        (60.0, 0.895, 355.0),
        (70.0, 0.934, 243.0),
        (80.0, 0.968, 123.0),
        (85.0, 0.984, 62.0),
    ];
    for &(theta, et_tab, w_tab) in &table {
        let th = f64::to_radians(theta);
        let (vn, vt) = (v * th.cos(), v * th.sin());
        let tab = table_wall(sp, pl, e, mu, 0.0);
        let h = hertz_impact(tab.pair(0, 1).y_eff, r, sphere_mass(r, 4000.0), vn);
        let dt = h.contact_time / 200.0;
        let mut c = cfg(dt, DVec3::ZERO);
        c.skin = 0.5 * r;
        let mut w = World::new(c, tab);
        w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
        w.add_particle(ParticleInit {
            id: 1,
            position: DVec3::new(0.0, 0.0, r + 1e-12),
            velocity: DVec3::new(vt, 0.0, -vn),
            omega: DVec3::ZERO,
            radius: r,
            material: 0,
        });
        let mut touched = false;
        loop {
            w.step();
            let c = !w.wall_contacts().is_empty();
            touched |= c;
            if touched && !c {
                break;
            }
        }
        let p = w.particles();
        let (vel, om) = (p.velocities()[0], p.omegas()[0]);
        let et = vel.x / vt;
        let wy = om.y;
        let v_patch = vel.x - wy * r;
        let patch = (v_patch / vel.z).atan().to_degrees();
        let sliding = theta > 32.5;
        // closed forms, recomputed
        let et_exact = if sliding { 1.0 - mu * (1.0 + e) / th.tan() } else { 5.0 / 7.0 };
        let w_exact = if sliding { 2.5 * mu * (1.0 + e) * vn / r } else { 5.0 / 7.0 * vt / r };
        assert!((et_exact - et_tab).abs() < 6e-4 && rel(w_exact, w_tab) < 0.01, "table row {theta}");
        eprintln!("θ {theta}: e_t {et:.4} ({et_exact:.4}), ω' {wy:.1} ({w_exact:.1}), patch {patch:.2}°");
        if sliding {
            let patch_exact = ((th.tan() - 3.5 * mu * (1.0 + e)) / e).atan().to_degrees();
            assert!(rel(et, et_exact) < 0.02, "θ {theta}: e_t {et} vs {et_exact}");
            assert!(rel(wy, w_exact) < 0.02, "θ {theta}: ω' {wy} vs {w_exact}");
            assert!((patch - patch_exact).abs() < 1.0, "θ {theta}: patch {patch} vs {patch_exact}");
        } else if theta >= 10.0 {
            // Mindlin compliance: the contact point's velocity reverses (negative rebound
            // angle) and e_t falls below the rigid 5/7 (Maw, Barber & Fawcett 1976; Kharaz 2001).
            assert!(patch < 0.0 && et < 5.0 / 7.0 && et > 0.55, "θ {theta}: e_t {et}, patch {patch}");
            assert!(wy > w_exact, "θ {theta}: ω' {wy} below the rigid {w_exact}");
        } else {
            // nearly normal impact: the tangential oscillation is not finished at separation
            assert!(et > 0.6 && et < 1.0 && wy > 0.0, "θ {theta}: e_t {et}, ω' {wy}");
        }
    }
}
