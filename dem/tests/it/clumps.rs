//! Rigid multi-sphere bodies (docs/validation.md §2, §6 T14, T15): a one-sphere body is a sphere,
//! torque-free rotation, the dumbbell drop, static friction on an incline, no intra-body
//! contact, thread-count determinism.

use crate::common::*;
use crate::neighbor::Rng;
use dem::*;

const R: f64 = 2e-3;
const G: f64 = 9.81;

/// A floor world: particle material 0, wall material 1 (same rock), interaction (e, μ, μr).
fn floor_world(dt: f64, gravity: DVec3, e: f64, mu: f64, mu_r: f64, rolling: RollingModel) -> World {
    let m = material(E_STUDY, NU_STUDY, RHO);
    let mut c = cfg(dt, gravity);
    c.model.rolling = rolling;
    let mut w = World::new(c, table_wall(m, m, e, mu, mu_r));
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
    w
}

/// Two equal spheres of radius r touching at the centre of mass, along the body x axis.
/// Mass 2 m_s; I_x = 2 · 2/5 m_s r², I_y = I_z = 2 (2/5 m_s r² + m_s r²) (parallel axes).
pub fn dumbbell(id: u64, x: DVec3, v: DVec3, q: DQuat, r: f64) -> BodyInit {
    let ms = sphere_mass(r, RHO);
    let i0 = 0.4 * ms * r * r;
    BodyInit {
        id,
        position: x,
        velocity: v,
        omega: DVec3::ZERO,
        orientation: q,
        mass: 2.0 * ms,
        inertia: DVec3::new(2.0 * i0, 2.0 * (i0 + ms * r * r), 2.0 * (i0 + ms * r * r)),
        spheres: vec![(DVec3::new(-r, 0.0, 0.0), r), (DVec3::new(r, 0.0, 0.0), r)],
        material: 0,
    }
}

/// Three equal touching spheres of radius r in the body x–y plane (an equilateral triangle of
/// side 2r, circumradius ρ = 2r/√3). Mass 3 m_s; I_z = 3 (2/5 m_s r² + m_s ρ²),
/// I_x = I_y = 3 · 2/5 m_s r² + m_s · 3ρ²/2 (Σ x_k² = Σ y_k² = 3ρ²/2).
pub fn triangle(id: u64, x: DVec3, v: DVec3, q: DQuat, r: f64) -> BodyInit {
    let ms = sphere_mass(r, RHO);
    let rho = 2.0 * r / 3f64.sqrt();
    let i0 = 0.4 * ms * r * r;
    let spheres = (0..3)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 3.0;
            (DVec3::new(rho * a.cos(), rho * a.sin(), 0.0), r)
        })
        .collect();
    BodyInit {
        id,
        position: x,
        velocity: v,
        omega: DVec3::ZERO,
        orientation: q,
        mass: 3.0 * ms,
        inertia: DVec3::new(
            3.0 * i0 + 1.5 * ms * rho * rho,
            3.0 * i0 + 1.5 * ms * rho * rho,
            3.0 * (i0 + ms * rho * rho),
        ),
        spheres,
        material: 0,
    }
}

/// A one-sphere body (offset 0, I = 2/5 m r² per axis, the mass the world gives the sphere)
/// follows the trajectory of the plain sphere through a frictional, rolling-resistant (EPSD2)
/// oblique impact, the rebound and the next bounces: positions within 1e-12 relative.
/// Not bit-identical: the body integrates L and gets ω = A diag(1/I) Aᵀ L through the rotation
/// matrix of its (turning) orientation, which rounds differently from ω += T dt/(2I) (one ulp
/// per step on ω, carried into positions through friction); the force, the wall contact, m*
/// and the translation are the same operations. Measured: largest difference 2e-16 relative.
#[test]
fn one_sphere_body_is_a_sphere() {
    let dt = 2e-6;
    let g = DVec3::new(0.0, 0.0, -G);
    let mk = || floor_world(dt, g, 0.5, 0.5, 0.05, RollingModel::Epsd2);
    let x0 = DVec3::new(0.0, 0.0, R + 1e-4);
    let (v0, w0) = (DVec3::new(0.3, 0.1, -0.8), DVec3::new(20.0, 5.0, 30.0));
    let mut a = mk();
    a.add_particle(ParticleInit { id: 1, position: x0, velocity: v0, omega: w0, radius: R, material: 0 });
    let m = a.particles().masses()[0];
    let mut b = mk();
    b.add_body(BodyInit {
        id: 1,
        position: x0,
        velocity: v0,
        omega: w0,
        orientation: DQuat::IDENTITY,
        mass: m,
        inertia: DVec3::splat(0.4 * m * R * R),
        spheres: vec![(DVec3::ZERO, R)],
        material: 0,
    });
    let (mut worst_x, mut worst_v, mut contacts, mut bounces, mut was) = (0.0f64, 0.0f64, 0u64, 0, false);
    for _ in 0..60_000 {
        a.step();
        b.step();
        let (pa, pb) = (a.particles(), b.particles());
        let (xa, xb) = (pa.positions()[0], pb.positions()[0]);
        worst_x = worst_x.max((xa - xb).length() / xa.length().max(R));
        worst_v = worst_v.max((pa.velocities()[0] - pb.velocities()[0]).length() / pa.velocities()[0].length());
        assert_eq!(xb.to_array(), b.bodies().positions()[0].to_array(), "sub-sphere at the centre of mass");
        let touching = !a.wall_contacts().is_empty();
        assert_eq!(touching, !b.wall_contacts().is_empty());
        contacts += touching as u64;
        bounces += (touching && !was) as u32;
        was = touching;
    }
    println!(
        "one-sphere body vs sphere: {bounces} impacts, {contacts} contact steps, max |dx|/|x| {worst_x:.2e}, |dv|/|v| {worst_v:.2e}"
    );
    assert!(bounces >= 2 && contacts > 100, "{bounces} impacts, {contacts} contact steps");
    assert!(worst_x < 1e-12, "positions differ by {worst_x:e} relative");
}

/// E_rot = ½ ω·L and |L| with L = A I Aᵀ ω from the reported state of body 0.
fn rot_state(w: &World) -> (f64, DVec3, f64) {
    let b = w.bodies();
    let (q, om, inertia) = (b.orientations()[0], b.omegas()[0], b.inertias()[0]);
    let a = glam::DMat3::from_quat(q);
    let l = a * (inertia * (a.transpose() * om));
    (0.5 * om.dot(l), l, q.length())
}

/// Torque-free asymmetric top spun about the intermediate axis (unstable: it flips), run for
/// the same 4 s at dt and dt/2. Returns (largest |ΔE|/E, largest |Δ|L||/|L|, largest
/// ||q| − 1|, flips of the body y axis).
fn free_top(dt: f64) -> (f64, f64, f64, u32) {
    let mut w = World::new(cfg(dt, DVec3::ZERO), table1(material(E_STUDY, NU_STUDY, RHO), 0.3, 0.5, 0.0));
    // any non-degenerate 3-sphere shape; the mass properties are the caller's (trusted):
    // distinct moments I1 < I2 < I3
    let i0 = 1e-8;
    let q0 = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    w.add_body(BodyInit {
        id: 7,
        position: DVec3::ZERO,
        velocity: DVec3::new(0.01, 0.0, 0.0),
        omega: q0 * DVec3::new(0.02, 20.0, 0.03), // body axis 2, slightly off
        orientation: q0,
        mass: 1e-3,
        inertia: DVec3::new(1.0, 2.0, 3.0) * i0,
        spheres: vec![
            (DVec3::new(3e-3, 0.0, 0.0), 2e-3),
            (DVec3::new(-2e-3, 1e-3, 0.0), 1.5e-3),
            (DVec3::new(-1e-3, -2e-3, 1e-3), 1e-3),
        ],
        material: 0,
    });
    let steps = (4.0 / dt).round() as u64;
    w.step();
    let (e0, l0, _) = rot_state(&w);
    let (mut de, mut dl, mut dq, mut flips) = (0.0f64, 0.0f64, 0.0f64, 0u32);
    let mut sign = (w.bodies().orientations()[0] * DVec3::Y).dot(l0) > 0.0;
    for _ in 1..steps {
        w.step();
        let (e, l, qn) = rot_state(&w);
        de = de.max(((e - e0) / e0).abs());
        dl = dl.max(((l.length() - l0.length()) / l0.length()).abs());
        dq = dq.max((qn - 1.0).abs());
        let s = (w.bodies().orientations()[0] * DVec3::Y).dot(l0) > 0.0;
        flips += (s != sign) as u32;
        sign = s;
    }
    (de, dl, dq, flips)
}

/// T14: |L| conserved to 1e-12 relative (L is integrated in the space frame: without torque it
/// is exact; what is measured here is L rebuilt from ω and the orientation, so round-off only);
/// |q| = 1 to 1e-12; the E_rot error is O(dt²) (docs/validation.md §2.4) or better: each halving
/// of dt (4e-4, 2e-4, 1e-4 s; ω dt ≤ 8e-3) shrinks the largest relative error over the run at
/// least 3.5×. Measured: 8.0× both times, i.e. O(dt³) for this torque-free tumbling top (the
/// Richardson extrapolation cancels the leading orientation error term; with L exact, the
/// energy sees only what is left), one order better than the scheme guarantees.
#[test]
fn free_asymmetric_top_conserves_l_energy_second_order() {
    let runs: Vec<_> = [4e-4, 2e-4, 1e-4].iter().map(|&dt| (dt, free_top(dt))).collect();
    for &(dt, (de, dl, dq, flips)) in &runs {
        println!("T14: dt {dt:e}: max |dE|/E {de:.3e}, |d|L||/|L| {dl:.1e}, ||q|-1| {dq:.1e}, {flips} flips");
        assert!(flips >= 2, "the top should tumble: {flips} flips at dt {dt}");
        assert!(dl < 1e-12, "|L| drifts {dl:e} at dt {dt}");
        assert!(dq < 1e-12, "|q| − 1 = {dq:e} at dt {dt}");
    }
    for k in 0..2 {
        let ratio = runs[k].1.0 / runs[k + 1].1.0;
        println!(
            "T14: E_rot error ratio dt {:e} / {:e}: {ratio:.3} (order {:.2})",
            runs[k].0,
            runs[k + 1].0,
            ratio.log2()
        );
        assert!(ratio > 3.5, "E_rot error shrinks only {ratio}x when dt halves (expected at least 4)");
    }
}

/// A dumbbell of radius-R spheres dropped flat with speed v onto the floor, no gravity (the
/// impact alone), orientation `q`, dt = T_c/n with T_c the elastic Hertz contact time of the
/// pair of contacts (mass M on two springs = M/2 on one). Returns (effective restitution =
/// COM rebound speed / impact speed, largest tilt of the axis, largest relative difference of
/// the two contacts' overlaps).
fn dumbbell_drop(q: DQuat, n: f64) -> (f64, f64, f64) {
    let v = 2.0;
    let probe = floor_world(1e-6, DVec3::ZERO, 0.3, 0.5, 0.0, RollingModel::None);
    let y = probe.materials().pair(0, 1).y_eff;
    let tc = dem::contact::timestep::hertz_impact(y, R, sphere_mass(R, RHO), v).contact_time;
    let mut w = floor_world(tc / n, DVec3::ZERO, 0.3, 0.5, 0.0, RollingModel::None);
    w.add_body(dumbbell(1, DVec3::new(0.0, 0.0, R + 1e-9), DVec3::new(0.0, 0.0, -v), q, R));
    let (mut touched, mut tilt, mut asym) = (false, 0.0f64, 0.0f64);
    for _ in 0..100_000 {
        w.step();
        let (p, b) = (w.particles(), w.bodies());
        let m = b.members(0);
        let d = p.positions()[m[1] as usize] - p.positions()[m[0] as usize];
        tilt = tilt.max((d.z / d.length()).abs().asin());
        let c = w.wall_contacts();
        if !c.is_empty() {
            touched = true;
            assert_eq!(c.len(), 2, "both spheres touch together");
            asym = asym.max((c[0].overlap - c[1].overlap).abs() / c[0].overlap.max(c[1].overlap));
        } else if touched {
            return (b.velocities()[0].z / v, tilt, asym);
        }
    }
    panic!("no rebound");
}

/// T15: the flat dumbbell drop (two simultaneous contacts, each with m* = the body mass as
/// LIGGGHTS, e = 0.3 input). Effective e converges with dt (differences shrink from T_c/50 to
/// T_c/200); the rebound stays flat (tilt < 1e-9 rad) with both contacts identical (overlaps
/// to 1e-9 relative); turned 90° about z (axis along y) it gives the same e to 1e-9 relative.
/// The effective e is not the input (Kruggel-Emden et al. 2008): each contact's dashpot uses
/// m* = M while it carries M/2, so the damping ratio is √2 that of a sphere and e < 0.3.
#[test]
fn dumbbell_flat_drop_symmetric_and_converged() {
    let turned = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2);
    let mut es = Vec::new();
    for n in [50.0, 100.0, 200.0] {
        let (e, tilt, asym) = dumbbell_drop(DQuat::IDENTITY, n);
        let (e90, tilt90, asym90) = dumbbell_drop(turned, n);
        println!(
            "T15: dt = T_c/{n}: e_eff = {e:.6} (turned 90°: {e90:.6}), tilt {tilt:.1e} / {tilt90:.1e} rad, contact asymmetry {asym:.1e} / {asym90:.1e}"
        );
        assert!(tilt < 1e-9 && tilt90 < 1e-9, "tilts {tilt:e}, {tilt90:e}");
        assert!(asym < 1e-9 && asym90 < 1e-9, "contacts differ by {asym:e}, {asym90:e}");
        assert!(rel(e90, e) < 1e-9, "orientation: e = {e} vs {e90}");
        es.push(e);
    }
    let (d1, d2) = ((es[1] - es[0]).abs(), (es[2] - es[1]).abs());
    assert!(d2 < d1, "not converging: e = {es:?}");
    assert!(es[2] > 0.1 && es[2] < 0.3, "effective e {} (expected below the input 0.3)", es[2]);
}

/// A triangle clump (three R = 2 mm spheres) resting flat on a 10° incline (gravity tilted),
/// μ = 0.5 > tan 10° = 0.176, e = 0.3, rolling resistance EPSD2 μr = 0.02: after 0.2 s of
/// settling its centre of mass moves less than 1e-9 m along the slope in the next 0.5 s. The
/// bound: the whole elastic tangential deflection of a contact is F_t/k_t = m_s g sin α /
/// (8 G* √(R δ)) ≈ 1e-7 m (δ ≈ 0.6 µm static overlap); 1 % of it in 0.5 s is < 2e-9 m/s, the
/// T11 criterion.
#[test]
fn clump_on_incline_does_not_creep() {
    let a = 10f64.to_radians();
    let g = DVec3::new(G * a.sin(), 0.0, -G * a.cos());
    let mut w = floor_world(1e-5, g, 0.3, 0.5, 0.02, RollingModel::Epsd2);
    w.add_body(triangle(1, DVec3::new(0.0, 0.0, R), DVec3::ZERO, DQuat::from_rotation_z(0.3), R));
    w.run(20_000);
    let x1 = w.bodies().positions()[0];
    let mut vmax = 0.0f64;
    for _ in 0..50_000 {
        w.step();
        vmax = vmax.max(w.bodies().velocities()[0].length());
    }
    let dx = w.bodies().positions()[0] - x1;
    println!(
        "clump on a 10° incline: COM moved {:.2e} m along the slope in 0.5 s, max speed {vmax:.2e} m/s, {} contacts",
        dx.x,
        w.wall_contacts().len()
    );
    assert_eq!(w.wall_contacts().len(), 3);
    assert!(dx.x.abs() < 1e-9, "creeps {} m", dx.x);
}

/// Two sub-spheres of one body overlapping by 0.8 R exert no force on each other: the pair is
/// not listed, the free body (no gravity, no walls) stays exactly at rest (same bits).
#[test]
fn overlapping_spheres_of_one_body_do_not_interact() {
    let mut w = World::new(cfg(5e-6, DVec3::ZERO), table1(material(E_STUDY, NU_STUDY, RHO), 0.3, 0.5, 0.01));
    let mut b = dumbbell(3, DVec3::new(0.01, 0.02, 0.03), DVec3::ZERO, DQuat::from_rotation_y(0.4), R);
    b.spheres = vec![(DVec3::new(-0.6 * R, 0.0, 0.0), R), (DVec3::new(0.6 * R, 0.0, 0.0), R)];
    w.add_body(b);
    let x0: Vec<_> = w.particles().positions().to_vec();
    let c0 = w.bodies().positions()[0];
    w.run(2000);
    assert_eq!(w.listed_pairs(), 0);
    let p = w.particles();
    assert!(p.forces().iter().chain(p.velocities()).all(|v| *v == DVec3::ZERO));
    assert_eq!(w.bodies().positions()[0], c0);
    let moved = p.positions().iter().zip(&x0).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
    assert!(moved < 1e-18, "sub-spheres moved {moved:e} m");
}

/// A small bed of bodies: `n` dumbbells and triangles of R = 1.5–2 mm, random orientations,
/// velocities and spins, plus a few free spheres, in a box periodic in y on a floor vibrating
/// at 0.5 g, friction and EPSD2 rolling resistance.
pub fn clump_bed(nx: usize, ny: usize, layers: usize) -> World {
    clump_bed_stirred(nx, ny, layers, 0.1)
}

/// [`clump_bed`] with random velocities of up to `speed` / 2 per component.
pub fn clump_bed_stirred(nx: usize, ny: usize, layers: usize, speed: f64) -> World {
    let s = 9e-3;
    let (lx, ly) = (nx as f64 * s, ny as f64 * s);
    let m = material(E_STUDY, NU_STUDY, RHO);
    let mut c = cfg(5e-6, DVec3::new(0.0, 0.0, -G));
    c.periodic = Periodicity { x: None, y: Some((0.0, ly)) };
    c.model.rolling = RollingModel::Epsd2;
    c.skin = 0.5e-3;
    let mut w = World::new(c, table_wall(m, m, 0.3, 0.5, 0.02));
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1).with_motion(Motion::wiggle(DVec3::Z, 2e-4, 25.0)));
    w.add_wall(Wall::new(WallShape::Box(AaBox::new(DVec3::new(0.0, -1.0, -1.0), DVec3::new(lx, 1.0, 1.0))), 1));
    let mut rng = Rng(5);
    let mut id = 0u64;
    for k in 0..layers {
        for j in 0..ny {
            for i in 0..nx {
                id += 1;
                let x = DVec3::new((i as f64 + 0.5) * s, (j as f64 + 0.5) * s, 4.5e-3 + k as f64 * s);
                let v = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * speed;
                let axis = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5).normalize();
                let q = DQuat::from_axis_angle(axis, 6.0 * rng.next());
                let r = 1.5e-3 + 0.5e-3 * rng.next();
                let om = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 30.0;
                match id % 5 {
                    0 => w.add_particle(ParticleInit {
                        id: 10_000 + id,
                        position: x,
                        velocity: v,
                        omega: om,
                        radius: r,
                        material: 0,
                    }),
                    1 | 3 => {
                        let mut b = triangle(id, x, v, q, r);
                        b.omega = om;
                        w.add_body(b);
                        0
                    }
                    _ => {
                        let mut b = dumbbell(id, x, v, q, r);
                        b.omega = om;
                        w.add_body(b);
                        0
                    }
                };
            }
        }
    }
    w
}

/// Every bit of the state (the snapshot: particles, bodies, list, histories, walls), the
/// kinetic energy and the contact counts after `steps` steps on a pool of `threads`.
fn run_on(
    threads: usize,
    mk: impl Fn() -> World + Send + Sync,
    steps: u64,
) -> (Vec<u8>, f64, ContactStats, usize, usize) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut w = mk();
        w.run(steps);
        (w.save_state(), w.kinetic_energy(), w.contact_stats(), w.bodies().len(), w.particles().len())
    })
}

/// Determinism: a bed of 40 bodies (and 10 spheres) on a vibrating floor gives the same bits
/// on 1 and 2 threads after 12,000 steps (60 ms: it has fallen onto the floor, 30 contacts);
/// and a stirred bed of 1,640 bodies (4,500 particles: the particle passes run in parallel;
/// random speeds up to 1.7 m/s) after 2,000 steps (neighbours collide: over 50 contacts at the end).
#[test]
fn clump_bed_same_bits_on_one_and_two_threads() {
    for (nx, ny, layers, speed, steps, min_contacts) in [(5, 5, 2, 0.1, 12_000, 20), (16, 16, 8, 2.0, 2000, 50)] {
        let mk = || clump_bed_stirred(nx, ny, layers, speed);
        let (s1, e1, st, nb, np) = run_on(1, mk, steps);
        let (s2, e2, _, _, _) = run_on(2, mk, steps);
        println!(
            "clump bed {nx}x{ny}x{layers}: {nb} bodies, {np} particles, KE after {steps} steps {e1:.6e} J, {st:?}"
        );
        assert!(st.pair_contacts + st.wall_contacts > min_contacts, "bed not in contact: {st:?}");
        assert_eq!(e1.to_bits(), e2.to_bits(), "kinetic energies differ");
        assert!(s1 == s2, "states differ on 1 and 2 threads");
    }
}

/// After rebuilds the bodies are stored in the order of their sub-spheres, each body's spheres
/// consecutive (the body passes then stream through both). The stirred bed mixes the spheres
/// out of their insertion order within 2,000 steps, so a body order left as inserted fails.
#[test]
fn bodies_follow_their_spheres_in_memory() {
    let mut w = clump_bed_stirred(16, 16, 8, 2.0);
    let ids: std::collections::BTreeSet<u64> = w.bodies().ids().iter().copied().collect();
    w.run(2000);
    assert!(w.neighbor_builds() > 2, "the run rebuilt ({} builds)", w.neighbor_builds());
    let b = w.bodies();
    let first: Vec<u32> = (0..b.len()).map(|k| b.members(k)[0]).collect();
    for k in 0..b.len() {
        let m = b.members(k);
        assert!(m.windows(2).all(|p| p[1] == p[0] + 1), "body {k}: spheres {m:?} not consecutive");
        assert!(
            m.iter().all(|&i| w.particles().body_indices()[i as usize] == k as u32),
            "body {k}: its spheres name another body"
        );
        assert!(
            m.iter().all(|&i| w.particles().ids()[i as usize] == b.ids()[k]),
            "body {k}: its spheres carry another id"
        );
    }
    assert!(first.windows(2).all(|p| p[0] < p[1]), "bodies not in the order of their spheres");
    let after: std::collections::BTreeSet<u64> = b.ids().iter().copied().collect();
    assert_eq!(ids, after, "the same bodies");
}

/// A spinning dumbbell crossing the periodic y boundary several times (no gravity, no walls):
/// its sub-spheres stay rigidly 2R apart (minimum image, to 1e-15 m), the centre of mass stays
/// in the box after each rebuild, and rebuilds come only from motion (about one per skin/2 of
/// travel of the fastest sub-sphere), not at every step from an image jump.
#[test]
fn body_crosses_periodic_boundary() {
    let ly = 0.02;
    let mut c = cfg(1e-5, DVec3::ZERO);
    c.periodic = Periodicity { x: None, y: Some((0.0, ly)) };
    let mut w = World::new(c, table1(material(E_STUDY, NU_STUDY, RHO), 0.3, 0.5, 0.0));
    let mut b = dumbbell(1, DVec3::new(0.0, 0.018, 0.0), DVec3::new(0.0, 1.0, 0.0), DQuat::IDENTITY, R);
    b.omega = DVec3::new(0.0, 0.0, 50.0);
    w.add_body(b);
    let per = w.config().periodic;
    let mut worst = 0.0f64;
    for _ in 0..10_000 {
        w.step();
        let p = w.particles();
        let d = per.min_image(p.positions()[1] - p.positions()[0]);
        worst = worst.max((d.length() - 2.0 * R).abs());
    }
    let y = w.bodies().positions()[0].y;
    // 0.1 s at 1 m/s = 5 box lengths; fastest sub-sphere 1 + 50 · 2 mm = 1.1 m/s over skin/2 = 0.5 mm
    let builds = w.neighbor_builds();
    println!("periodic crossing: |d| − 2R up to {worst:.1e} m, {builds} rebuilds, COM y {y:.4}");
    assert!(worst < 1e-15, "sub-spheres {worst:e} m off their rigid distance");
    assert!(builds < 300, "{builds} rebuilds for 0.11 m of travel");
    assert!(y > -0.001 && y < ly + 0.001, "COM y = {y} outside the box");
}

/// The guard names a body by its id: a non-finite body state (here a NaN spin, which its
/// sub-spheres inherit) and an overlap of a sub-sphere with the floor beyond the limit.
#[test]
fn guard_reports_bodies_by_id() {
    let limits = GuardLimits { max_overlap_fraction: 0.05, max_speed: 50.0 };
    let mut w = floor_world(1e-5, DVec3::ZERO, 0.3, 0.5, 0.0, RollingModel::None);
    w.add_body(triangle(5, DVec3::new(0.0, 0.0, 0.01), DVec3::ZERO, DQuat::IDENTITY, R));
    let mut bad = triangle(6, DVec3::new(0.02, 0.0, 0.01), DVec3::ZERO, DQuat::IDENTITY, R);
    bad.omega = DVec3::new(f64::NAN, 0.0, 0.0);
    w.add_body(bad);
    w.step();
    let v = w.check(&limits).unwrap_err();
    assert_eq!(v.particle_id, 6);
    assert!(matches!(v.cause, GuardCause::NonFinite { .. }), "{v}");
    let mut w = floor_world(1e-5, DVec3::ZERO, 0.3, 0.5, 0.0, RollingModel::None);
    w.add_body(triangle(7, DVec3::new(0.0, 0.0, 0.9 * R), DVec3::ZERO, DQuat::IDENTITY, R));
    w.step();
    let v = w.check(&limits).unwrap_err();
    assert_eq!(v.particle_id, 7);
    assert!(matches!(v.cause, GuardCause::Overlap { partner: None, .. }), "{v}");
}
