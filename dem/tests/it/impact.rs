//! Binary normal impacts: §4.0 restitution table, T1, T2, T3, T9, T19, Chung & Ooi tests 1 and 3.

use crate::common::*;
use dem::contact::timestep::hertz_impact;
use dem::*;

const R: f64 = 1.4e-3;

fn study(e: f64) -> MaterialTable {
    table1(material(E_STUDY, NU_STUDY, RHO), e, 0.0, 0.0)
}

/// §4.0: with the sqrt(5/6) Hertz dashpot and the attractive tail allowed (limitForce off), the
/// measured restitution equals the input at any speed. The remaining error is the integrator's, and
/// with the dashpot on half-step velocities (LIGGGHTS order, §1.7) it is FIRST order in dt (the
/// Appendix A script itself: e = 0.3, 1 m/s: −1.69e-3, −0.94e-3, −0.45e-3 ... at 35, 70, 140 steps;
/// e = 0.1: −4.4e-3, −3.2e-3, −1.3e-3 at 44, 89, 177 steps), |error| ≲ 0.3 / N for N steps in
/// contact. So: at >= 50 steps the tolerance is 0.35/N (7e-3 at 50), and at >= 400 steps 1e-3.
#[test]
fn restitution_equals_input_at_any_speed() {
    for &e in &[0.1, 0.3, 0.5, 0.9] {
        for &v in &[1.0, 10.0] {
            for &n in &[50.0, 400.0] {
                let tab = study(e);
                let tc = hertz_pair(&tab, R, R, v).contact_time;
                let imp = head_on(tab, R, R, v, tc / n, false);
                assert!(imp.steps >= n as u64, "{} steps", imp.steps);
                let tol = if n < 400.0 { 0.35 / imp.steps as f64 } else { 1e-3 };
                assert!((imp.e_out - e).abs() < tol, "e = {e}, v = {v}, {} steps: e_out = {}", imp.steps, imp.e_out);
            }
        }
    }
}

/// §4.0, limitForce on (F_n clamped >= 0): e_out = 0.253, 0.397, 0.550, 0.902 for inputs
/// 0.1, 0.3, 0.5, 0.9 (3 printed digits → ±0.5e-3 rounding + 1e-3 integration error at 100 steps).
#[test]
fn clamped_normal_force_raises_restitution() {
    for &(e, expect) in &[(0.1, 0.253), (0.3, 0.397), (0.5, 0.550), (0.9, 0.902)] {
        let tab = study(e);
        let tc = hertz_pair(&tab, R, R, 1.0).contact_time;
        let imp = head_on(tab, R, R, 1.0, tc / 100.0, true);
        assert!((imp.e_out - expect).abs() < 1.5e-3, "e = {e}: e_out = {}, table {expect}", imp.e_out);
    }
}

/// T1: soft spheres, e = 1, dt = 5e-6, v_rel = 1, 5, 10, 20 m/s. δ_max/R = 0.036, 0.129, 0.225,
/// 0.391; t_c = 147, 106, 92.6, 80.6 µs; F_max(1 m/s) = 0.39 N; |e − 1| < 1e-3; finite at 39 %.
/// Tolerances: the peak is sampled at steps, worst (π dt / 2t_c)²/2 = 0.4 % at 17 steps (20 m/s),
/// plus the integration error: 1 % on δ_max, 1.5 % on F_max (∝ δ^1.5); t_c counts steps in contact,
/// so ±1 step (+0.5 % for the integration).
#[test]
fn hertz_elastic_impact_soft_high_speed() {
    let dt = 5e-6;
    let table = [(1.0, 0.036, 147e-6), (5.0, 0.129, 106e-6), (10.0, 0.225, 92.6e-6), (20.0, 0.391, 80.6e-6)];
    for &(v, dr, tc_doc) in &table {
        let tab = study(1.0);
        let h = hertz_pair(&tab, R, R, v);
        // the closed form reproduces docs/validation.md §6 T1 to its printed digits
        assert!((h.delta_max / R - dr).abs() < 0.0006, "{v}: {}", h.delta_max / R);
        assert!(rel(h.contact_time, tc_doc) < 0.004, "{v}: {}", h.contact_time);
        let imp = head_on(tab, R, R, v, dt, false);
        assert!(rel(imp.delta_max, h.delta_max) < 0.01, "v {v}: δ_max {} vs {}", imp.delta_max, h.delta_max);
        assert!(rel(imp.force_max, h.force_max) < 0.015, "v {v}: F_max {} vs {}", imp.force_max, h.force_max);
        assert!(
            (imp.contact_time - h.contact_time).abs() < dt + 0.005 * h.contact_time,
            "v {v}: t_c {} vs {}",
            imp.contact_time,
            h.contact_time
        );
        assert!((imp.e_out - 1.0).abs() < 1e-3, "v {v}: e_out {}", imp.e_out);
        if v == 1.0 {
            assert!((imp.force_max - 0.39).abs() < 0.005, "F_max {}", imp.force_max);
        }
        if v == 20.0 {
            assert!(imp.delta_max / R > 0.385 && imp.e_out.is_finite());
        }
    }
}

/// T2: e = 0.3 at dt = 5e-6: e_out = 0.300 ± 0.005 at every speed, and the Appendix A reference
/// run (velocity Verlet in LIGGGHTS order): 0.2983 / 0.3022 / 0.2987 / 0.3009 in 35 / 25 / 22 / 19
/// steps. Same arithmetic in 3-D as the 1-D script up to round-off, so the printed 4 digits must match
/// (±0.6e-4: rounding of the print + round-off); e = 1 gives 1.0001–1.0005 (script: 0.99990 at 20 m/s).
#[test]
fn hertz_damped_impact_matches_liggghts_order_reference() {
    let dt = 5e-6;
    for &(v, e_ref, n_ref) in &[(1.0, 0.2983, 35u64), (5.0, 0.3022, 25), (10.0, 0.2987, 22), (20.0, 0.3009, 19)] {
        let imp = head_on(study(0.3), R, R, v, dt, false);
        assert!((imp.e_out - 0.3).abs() < 0.005, "v {v}: {}", imp.e_out);
        assert!((imp.e_out - e_ref).abs() < 0.6e-4, "v {v}: e_out {} vs Appendix A {e_ref}", imp.e_out);
        assert_eq!(imp.steps, n_ref, "v {v}: steps");
        // contact time ≈ 1.196 elastic t_c (§4.0), within 1 step + 1 %
        let tc = hertz_pair(&study(1.0), R, R, v).contact_time;
        // (± 2 steps: contact steps are counted at step ends, and the damped end is slow)
        assert!(
            (imp.contact_time - 1.196 * tc).abs() < 2.0 * dt + 0.01 * tc,
            "v {v}: {} vs {}",
            imp.contact_time,
            1.196 * tc
        );
        let el = head_on(study(1.0), R, R, v, dt, false);
        assert!(el.e_out > 0.9998 && el.e_out < 1.0006, "elastic v {v}: {}", el.e_out);
    }
}

/// T3: stiff particles (E = 7e10, T_R = 1.55e-6 s), dt = f T_R. Reference values from the
/// Appendix A script with T_R = 1.55e-6 (re-run here, as listed in docs/validation.md §6 T3; an
/// earlier print gave 0.3003 for f = 0.1 and 0.2996 for f = 0.2 where the script gives 0.30002
/// and 0.29927). Relative tolerance 1e-3: same arithmetic, differences are round-off amplified
/// over few steps.
#[test]
fn stiff_dt_sweep_reproduces_reference_restitution() {
    let tr = 1.55e-6;
    let refs = [
        (0.1, 0.30002, 0.30043),
        (0.2, 0.29927, 0.29607),
        (0.4, 0.30990, 0.29464),
        (1.0, 0.30720, 0.45274),
        (1.5, 0.47184, 2.89104),
        (2.0, 1.72789, 6.18741),
        (3.23, 6.48857, 20.0612),
    ];
    let tab = || table1(material(7e10, NU_STUDY, RHO), 0.3, 0.0, 0.0);
    let m = material(7e10, NU_STUDY, RHO);
    assert!(rel(dem::contact::timestep::rayleigh_time(&m, R), tr) < 0.002);
    for &(f, e1, e10) in &refs {
        let a = head_on(tab(), R, R, 1.0, f * tr, false);
        let b = head_on(tab(), R, R, 10.0, f * tr, false);
        assert!(rel(a.e_out, e1) < 1e-3, "f {f}, 1 m/s: {} vs {e1}", a.e_out);
        assert!(rel(b.e_out, e10) < 1e-3, "f {f}, 10 m/s: {} vs {e10}", b.e_out);
    }
}

/// T9: energy accounting, e = 1, μ = 0: E = KE + U_el, U_el = 8/15 Y* sqrt(R*) δ^{5/2}, constant to
/// O(dt²) during contact and restored after separation. At dt = 5e-6 (30 steps) the in-contact
/// deviation is bounded by 1 % and must drop by > 3x when dt halves (4x for second order, 3 leaves
/// room for the step-phase scatter); after separation |ΔE|/E < 1e-3 (e_out² − 1, T2).
#[test]
fn energy_conserved_through_elastic_contact() {
    fn run(dt: f64) -> (f64, f64) {
        let tab = table1(material(E_STUDY, NU_STUDY, RHO), 1.0, 0.0, 0.0);
        let y = tab.pair(0, 0).y_eff;
        let mut c = cfg(dt, DVec3::ZERO);
        c.skin = 5e-4;
        let mut w = World::new(c, tab);
        w.add_particle(ParticleInit {
            id: 1,
            position: DVec3::new(2.0 * R + 1e-9, 0.0, 0.0),
            velocity: DVec3::new(-0.5, 0.0, 0.0),
            omega: DVec3::ZERO,
            radius: R,
            material: 0,
        });
        w.add_particle(ParticleInit {
            id: 2,
            position: DVec3::ZERO,
            velocity: DVec3::new(0.5, 0.0, 0.0),
            omega: DVec3::ZERO,
            radius: R,
            material: 0,
        });
        let e0 = w.kinetic_energy();
        let mut dev = 0.0f64;
        let mut touched = false;
        loop {
            w.step();
            let p = w.particles();
            let d = 2.0 * R - (p.positions()[0] - p.positions()[1]).length();
            // velocities are full-step after the step: KE and U at the same time level
            let u = if d > 0.0 { 8.0 / 15.0 * y * (R / 2.0).sqrt() * d.powf(2.5) } else { 0.0 };
            let e = w.kinetic_energy() + u;
            if d > 0.0 {
                touched = true;
                dev = dev.max((e - e0).abs() / e0);
            } else if touched {
                return (dev, (e - e0).abs() / e0);
            }
        }
    }
    let (d1, after1) = run(5e-6);
    let (d2, after2) = run(2.5e-6);
    assert!(d1 < 0.01, "deviation {d1}");
    assert!(d1 / d2 > 3.0, "not second order: {d1} then {d2}");
    assert!(after1 < 1e-3 && after2 < 1e-3, "{after1} {after2}");
}

/// T19: time-step convergence for the pair (T1/T2) and the wall (T4). The step phase at contact
/// onset scatters the error, so the order is a least-squares slope of log|error| vs log dt over
/// dt/2^k, k = 0..4 (dt = 5e-6 s). Elastic (e = 1): e_out (exact 1) and F_max (closed form) converge
/// at second order: slope > 1.7. Damped (e = 0.3): docs/validation.md §6 T19 first asked second
/// order too, but the LIGGGHTS order evaluates the dashpot with v_{n+1/2}, an O(dt) lag: e_out
/// converges at FIRST order (the Appendix A script shows the same); slope in 0.7..1.5 — a
/// second-order dashpot would fail it.
#[test]
fn restitution_and_peak_force_converge_in_dt() {
    fn slope(errs: &[(f64, f64)]) -> f64 {
        let n = errs.len() as f64;
        let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
        for &(dt, e) in errs {
            let (x, y) = (dt.ln(), e.abs().max(1e-15).ln());
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
        }
        (n * sxy - sx * sy) / (n * sxx - sx * sx)
    }
    let dts: Vec<f64> = (0..5).map(|k| 5e-6 / 2f64.powi(k)).collect();
    let h = hertz_pair(&study(1.0), R, R, 1.0);
    let wm = material(E_STUDY, NU_STUDY, RHO);
    let wt = |e| table_wall(wm, material(2e11, 0.3, 7800.0), e, 0.0, 0.0);
    let hw = hertz_impact(wt(1.0).pair(0, 1).y_eff, R, sphere_mass(R, RHO), 1.0);
    let mut series: Vec<(&str, Vec<(f64, f64)>, f64, f64)> = Vec::new();
    let col = |f: &dyn Fn(f64) -> f64| dts.iter().map(|&dt| (dt, f(dt))).collect::<Vec<_>>();
    series.push(("pair e_out, e = 1", col(&|dt| head_on(study(1.0), R, R, 1.0, dt, false).e_out - 1.0), 1.7, 9.0));
    series.push((
        "pair F_max, e = 1",
        col(&|dt| head_on(study(1.0), R, R, 1.0, dt, false).force_max / h.force_max - 1.0),
        1.7,
        9.0,
    ));
    series.push(("wall e_out, e = 1", col(&|dt| on_wall(wt(1.0), R, 1.0, dt).e_out - 1.0), 1.7, 9.0));
    series.push((
        "wall F_max, e = 1",
        col(&|dt| on_wall(wt(1.0), R, 1.0, dt).force_max / hw.force_max - 1.0),
        1.7,
        9.0,
    ));
    series.push(("pair e_out, e = 0.3", col(&|dt| head_on(study(0.3), R, R, 1.0, dt, false).e_out - 0.3), 0.7, 1.5));
    series.push(("wall e_out, e = 0.3", col(&|dt| on_wall(wt(0.3), R, 1.0, dt).e_out - 0.3), 0.7, 1.5));
    for (name, e, lo, hi) in &series {
        let s = slope(e);
        eprintln!("{name}: errors {:?}, order {s:.2}", e.iter().map(|x| x.1).collect::<Vec<_>>());
        assert!(s > *lo && s < *hi, "{name}: order {s:.2}, errors {e:?}");
    }
}

/// Chung & Ooi (2011) test 1: elastic impact of identical spheres, R = 0.01 m, ±10 m/s
/// (v_rel = 20). Glass: F_max = 10.70 kN, δ_max = 274.1 µm, t_c = 40.3 µs; limestone: 7.11 kN,
/// 368.3 µm, 54.2 µs (docs/validation.md §4.1, from Hertz). dt = t_c/200: sampling error
/// < 0.01 %, tolerance 0.2 % on F and δ (covers the printed digits), t_c within one step + 0.3 %.
#[test]
fn chung_ooi_1_elastic_sphere_sphere() {
    for &(e, nu, rho, f, d, t) in
        &[(4.8e10, 0.20, 2800.0, 10.70e3, 274.1e-6, 40.3e-6), (2.0e10, 0.25, 2500.0, 7.11e3, 368.3e-6, 54.2e-6)]
    {
        let tab = table1(material(e, nu, rho), 1.0, 0.0, 0.0);
        let dt = t / 200.0;
        let imp = head_on(tab, 0.01, 0.01, 20.0, dt, false);
        assert!(rel(imp.force_max, f) < 0.002, "F {} vs {f}", imp.force_max);
        assert!(rel(imp.delta_max, d) < 0.002, "δ {} vs {d}", imp.delta_max);
        assert!((imp.contact_time - t).abs() < dt + 0.003 * t, "t_c {} vs {t}", imp.contact_time);
        assert!((imp.e_out - 1.0).abs() < 1e-4);
    }
}

/// Chung & Ooi (2011) test 3: normal impact on a (near-)rigid plane with different e,
/// R = 2.5 mm, v = 3.9 m/s, Al oxide and cast iron; the wall is 1000× stiffer than the sphere as in
/// the YADE/Kratos scripts. v_out/v_in = e (exact for the LIGGGHTS law, §4.0); tolerance 0.25/N at N
/// steps in contact (first-order dashpot error, see `restitution_equals_input_at_any_speed`), here
/// N >= 100. e = 0 is outside the LIGGGHTS range (0.05 < e ≤ 1) and is left out.
#[test]
fn chung_ooi_3_restitution_sphere_wall() {
    for &(e_mod, nu, rho) in &[(3.8e11, 0.23, 4000.0), (1.0e11, 0.25, 7000.0)] {
        for &e in &[0.2, 0.4, 0.6, 0.8, 1.0] {
            let sp = material(e_mod, nu, rho);
            let wl = material(1000.0 * e_mod, nu, rho);
            let tab = table_wall(sp, wl, e, 0.0, 0.0);
            let h = hertz_impact(tab.pair(0, 1).y_eff, 2.5e-3, sphere_mass(2.5e-3, rho), 3.9);
            let imp = on_wall(tab, 2.5e-3, 3.9, h.contact_time / 100.0);
            assert!(
                (imp.e_out - e).abs() < 0.25 / imp.steps as f64,
                "E {e_mod}, e {e}: {} ({} steps)",
                imp.e_out,
                imp.steps
            );
        }
    }
}

/// §3.2: the study's dt = 5e-6 s is 8.6 % of T_R for R = 1.4 mm and gives ~29 steps per 1 m/s
/// contact; for E = 7e10 it is 323 % of T_R (unstable) and 1.6 steps per contact — the numbers a
/// `check` command prints before running.
#[test]
fn timestep_figures_flag_stiff_materials() {
    let soft = table1(material(E_STUDY, NU_STUDY, RHO), 0.3, 0.5, 0.0);
    let s = dem::contact::timestep::stability(&soft, &[0], 1.4e-3, 1.0, 5e-6);
    assert!(rel(s.rayleigh_time, 5.79e-5) < 2e-3 && (s.dt_over_rayleigh - 0.086).abs() < 1e-3, "{s:?}");
    assert!((s.steps_per_contact - 29.3).abs() < 0.5, "{s:?}");
    let stiff = table1(material(7e10, NU_STUDY, RHO), 0.3, 0.5, 0.0);
    let s = dem::contact::timestep::stability(&stiff, &[0], 1.4e-3, 1.0, 5e-6);
    assert!((s.dt_over_rayleigh - 3.23).abs() < 0.01 && (s.steps_per_contact - 1.6).abs() < 0.1, "{s:?}");
}
