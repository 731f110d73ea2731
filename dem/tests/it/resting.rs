//! Size ratio and resting contacts: T5, T6, T7.

use crate::common::*;
use dem::*;

const G: f64 = 9.81;

/// T5: small sphere (1.4 mm) on a large one (14 mm), v = 1 m/s, e = 1: R* = 1.2727 mm,
/// m* = 3.10e-5 kg, t_c = 172 µs, δ_max = 58.3 µm; momentum conserved to round-off; energy to the
/// velocity-Verlet error (docs/validation.md §6 T5 asks 1e-6, which dt = 5e-6 (34 steps) cannot
/// give: the Appendix A script gives |e−1| ~ 1e-4 at this resolution, so |ΔE|/E < 5e-4 here and
/// < 1e-6 at dt = t_c/2000). δ_max and t_c tolerances as T1.
#[test]
fn ten_to_one_impact() {
    let (rs, rl): (f64, f64) = (1.4e-3, 14e-3);
    let tab = || table1(material(E_STUDY, NU_STUDY, RHO), 1.0, 0.0, 0.0);
    let h = hertz_pair(&tab(), rs, rl, 1.0);
    assert!(rel(h.contact_time, 172e-6) < 3e-3 && rel(h.delta_max, 58.3e-6) < 1e-3, "{h:?}");
    let (ms, ml) = (sphere_mass(rs, RHO), sphere_mass(rl, RHO));
    assert!(rel(ms * ml / (ms + ml), 3.10e-5) < 2e-3);
    for &(dt, tol) in &[(5e-6, 5e-4), (h.contact_time / 2000.0, 1e-6)] {
        let imp = head_on(tab(), rs, rl, 1.0, dt, false);
        assert!(rel(imp.delta_max, h.delta_max) < 0.01, "δ {} vs {}", imp.delta_max, h.delta_max);
        assert!((imp.contact_time - h.contact_time).abs() < dt + 0.005 * h.contact_time);
        // centre-of-mass frame: energy ratio = e_out²
        assert!((imp.e_out * imp.e_out - 1.0).abs() < tol, "dt {dt}: ΔE/E = {}", imp.e_out * imp.e_out - 1.0);
    }
}

/// T5 (static): the small sphere resting on the fixed large one under gravity, e = 0.3: static
/// overlap δ = (3 m_s g / (4 Y* sqrt(R*)))^{2/3} = 0.347 µm, with no drift over 1e6 steps
/// (equilibrium is exact; tolerance 1e-6 relative, drift between 0.5e6 and 1e6 steps < 1e-9 relative).
#[test]
fn small_sphere_rests_on_large_without_drift() {
    let (rs, rl): (f64, f64) = (1.4e-3, 14e-3);
    let tab = table1(material(E_STUDY, NU_STUDY, RHO), 0.3, 0.5, 0.0);
    let y = tab.pair(0, 0).y_eff;
    let reff = rs * rl / (rs + rl);
    let expect = (3.0 * sphere_mass(rs, RHO) * G / (4.0 * y * reff.sqrt())).powf(2.0 / 3.0);
    assert!(rel(expect, 0.347e-6) < 2e-3, "{expect}");
    let mut w = World::new(cfg(5e-6, DVec3::new(0.0, 0.0, -G)), tab);
    w.add_particle(ParticleInit::at_rest(1, DVec3::ZERO, rl, 0));
    w.add_particle(ParticleInit::at_rest(2, DVec3::new(0.0, 0.0, rl + rs), rs, 0));
    let big = w.particles().index_of(1).unwrap();
    w.set_fixed(big);
    let overlap = |w: &World| {
        let p = w.particles();
        let (a, b) = (p.index_of(1).unwrap(), p.index_of(2).unwrap());
        rl + rs - (p.positions()[a] - p.positions()[b]).length()
    };
    w.run(500_000);
    let d1 = overlap(&w);
    w.run(500_000);
    let d2 = overlap(&w);
    assert!(rel(d2, expect) < 1e-6, "δ = {d2}, expected {expect}");
    assert!(rel(d2, d1) < 1e-9, "drift {d1} → {d2}");
}

/// T6: small sphere squeezed between two fixed large ones, 1 % pre-overlap on each side, released
/// with a small push (amplitude 1 % of the pre-overlap): it oscillates with K_eff = 2 S_n(δ0),
/// S_n = 2 Y* sqrt(R* δ0): T = 2π sqrt(m_s / K_eff). Tolerance 0.5 % (VV frequency error
/// (ω dt)²/24 = 6e-4 at dt = 5e-6; Hertz anharmonicity O(1e-4) at this amplitude). No tunnelling,
/// energy bounded.
#[test]
fn small_sphere_squeezed_between_two_large() {
    let (rs, rl): (f64, f64) = (1.4e-3, 14e-3);
    let tab = table1(material(E_STUDY, NU_STUDY, RHO), 1.0, 0.0, 0.0);
    let y = tab.pair(0, 0).y_eff;
    let reff = rs * rl / (rs + rl);
    let d0 = 0.01 * rs;
    let sn = 2.0 * y * (reff * d0).sqrt();
    let ms = sphere_mass(rs, RHO);
    let period = 2.0 * std::f64::consts::PI * (ms / (2.0 * sn)).sqrt();
    let amp = 0.01 * d0;
    let v_push = amp * 2.0 * std::f64::consts::PI / period;
    let mut w = World::new(cfg(5e-6, DVec3::ZERO), tab);
    let xl = rl + rs - d0;
    w.add_particle(ParticleInit::at_rest(1, DVec3::new(-xl, 0.0, 0.0), rl, 0));
    w.add_particle(ParticleInit::at_rest(2, DVec3::new(xl, 0.0, 0.0), rl, 0));
    w.add_particle(ParticleInit {
        id: 3,
        position: DVec3::ZERO,
        velocity: DVec3::new(v_push, 0.0, 0.0),
        omega: DVec3::ZERO,
        radius: rs,
        material: 0,
    });
    for id in [1, 2] {
        let i = w.particles().index_of(id).unwrap();
        w.set_fixed(i);
    }
    let mut crossings = Vec::new();
    let mut last_v = v_push;
    let mut xmax = 0.0f64;
    for _ in 0..20_000 {
        w.step();
        let p = w.particles();
        let i = p.index_of(3).unwrap();
        let v = p.velocities()[i].x;
        xmax = xmax.max(p.positions()[i].x.abs());
        if last_v > 0.0 && v <= 0.0 {
            // linear interpolation of the zero crossing
            crossings.push(w.time() - w.config().dt * v / (v - last_v));
        }
        last_v = v;
    }
    let n = crossings.len() - 1;
    let measured = (crossings[n] - crossings[0]) / n as f64;
    assert!(rel(measured, period) < 5e-3, "period {measured} vs {period}");
    assert!(xmax < 1.5 * amp, "amplitude grew to {xmax} (push amplitude {amp})");
}

/// T7: resting column of 10 spheres (R = 1.4 mm, e = 0.3) on a floor: KE → 0 (below 1e-12 J after
/// 0.5 s, never growing after settling); overlaps (3 k m g/(4 Y* sqrt(R*)))^{2/3} with k the
/// weights above: top pair (k = 1, R* = R/2) 0.423 µm. docs/validation.md §6 T7 gives 1.96 µm
/// "bottom", which is k = 10 with the pair R* = R/2; the floor contact of a LIGGGHTS wall has
/// R* = R (§1.1), i.e. 1.56 µm, and the lowest pair contact (k = 9) 1.83 µm: those are asserted.
/// Equilibrium is exact: tolerance 1e-5 relative.
#[test]
fn resting_stack_settles_with_hertz_overlaps() {
    let r = 1.4e-3;
    let m = material(E_STUDY, NU_STUDY, RHO);
    let tab = table_wall(m, m, 0.3, 0.0, 0.0);
    let y = tab.pair(0, 0).y_eff;
    let mut w = World::new(cfg(5e-6, DVec3::new(0.0, 0.0, -G)), tab);
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
    for k in 0..10 {
        w.add_particle(ParticleInit::at_rest(k + 1, DVec3::new(0.0, 0.0, r + 2.0 * r * k as f64), r, 0));
    }
    let mut samples = Vec::new();
    for _ in 0..10 {
        w.run(10_000);
        samples.push(w.kinetic_energy());
    }
    let ke = w.kinetic_energy();
    assert!(ke < 1e-12, "KE after 0.5 s: {ke}");
    for s in samples.windows(2).skip(2) {
        assert!(s[1] <= s[0] || s[1] < 1e-20, "KE grew: {samples:?}");
    }
    let mg = sphere_mass(r, RHO) * G;
    let od = |k: f64, reff: f64| (3.0 * k * mg / (4.0 * y * reff.sqrt())).powf(2.0 / 3.0);
    let p = w.particles();
    let z = |id: u64| p.positions()[p.index_of(id).unwrap()].z;
    let top = 2.0 * r - (z(10) - z(9));
    let low_pair = 2.0 * r - (z(2) - z(1));
    let floor = r - z(1);
    assert!(rel(od(1.0, r / 2.0), 0.423e-6) < 2e-3 && rel(od(10.0, r / 2.0), 1.96e-6) < 3e-3);
    assert!(rel(top, od(1.0, r / 2.0)) < 1e-5, "top {top}");
    assert!(rel(low_pair, od(9.0, r / 2.0)) < 1e-5, "lowest pair {low_pair}");
    assert!(rel(floor, od(10.0, r)) < 1e-5, "floor {floor}");
}
