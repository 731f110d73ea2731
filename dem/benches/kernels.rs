//! Micro-benchmarks of the hot loops: the pair contact law and the
//! neighbour rebuild. `cargo bench --bench kernels` (in dem/).

use dem::contact::lanes::V3;
use dem::contact::{Coeffs, PairCoeffs, ROLL_NONE, pair_contact};
use dem::*;

fn main() {
    divan::main();
}

struct Contact {
    en: V3<f64>,
    delta: f64,
    vr: V3<f64>,
    wa: V3<f64>,
    wb: V3<f64>,
    shear: V3<f64>,
}

fn rng(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

fn contacts(n: usize) -> Vec<Contact> {
    let mut s = 12345u64;
    (0..n)
        .map(|_| {
            let mut r = || rng(&mut s) - 0.5;
            let e = V3::new(r(), r(), r());
            let en = e.scale(1.0 / e.length_squared().sqrt());
            Contact {
                en,
                delta: 1e-5 * (1.0 + r()),
                vr: V3::new(r(), r(), r()).scale(0.1),
                wa: V3::new(r(), r(), r()).scale(10.0),
                wb: V3::new(r(), r(), r()).scale(10.0),
                shear: V3::new(r(), r(), r()).scale(1e-6),
            }
        })
        .collect()
}

fn study_coeffs() -> PairCoeffs {
    let m = Material { youngs_modulus: 5e7, poisson_ratio: 0.45, density: 2700.0 };
    PairCoeffs::new(&m, &m, &Interaction { restitution: 0.3, friction: 0.5, rolling_friction: 0.0 })
}

/// Hertz + Mindlin with history, one contact at a time (1024 contacts per iteration).
#[divan::bench]
fn pair_kernel_scalar(b: divan::Bencher) {
    let cs = contacts(1024);
    let c = Coeffs::of(&study_coeffs());
    b.counter(divan::counter::ItemsCount::new(cs.len())).bench_local(|| {
        let mut acc = V3::<f64>::zero();
        for ct in &cs {
            let mut sh = ct.shear;
            let mut ro = V3::zero();
            let f = pair_contact::<f64, true, ROLL_NONE, false>(
                &c, ct.en, ct.delta, 2.35e-3, 2.35e-3, 1.175e-3, 7e-5, ct.vr, ct.wa, ct.wb, 5e-6, &mut sh, &mut ro,
            );
            acc = acc + f.force + f.torque_i;
        }
        divan::black_box(acc)
    });
}

/// An empty world of the study's rock (5e7 Pa, e 0.3, mu 0.5), periodic over an l x l square,
/// dt 5 us.
fn empty_bed(l: f64, skin: f64) -> World {
    let m = Material { youngs_modulus: 5e7, poisson_ratio: 0.45, density: 2700.0 };
    let mut t = MaterialTable::new(vec![m]);
    t.set_interaction(0, 0, Interaction { restitution: 0.3, friction: 0.5, rolling_friction: 0.0 });
    let mut c = WorldConfig::new(5e-6);
    c.periodic = Periodicity { x: Some((0.0, l)), y: Some((0.0, l)) };
    c.skin = skin;
    World::new(c, t)
}

/// Time single steps of `w` on a floor vibrating 4 mm at 25 Hz, after 10 steps (counter: spheres).
fn bench_steps_on_floor(b: divan::Bencher, mut w: World) {
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 0).with_motion(Motion::wiggle(DVec3::Z, 0.004, 25.0)));
    w.run(10);
    b.counter(divan::counter::ItemsCount::new(w.particles().len())).bench_local(|| w.step());
}

/// A settled-like dense bed: jittered lattice of spheres, radii 1.4–4.7 mm (and some 13 mm).
fn bed(n_side: usize, layers: usize) -> World {
    bed_with_skin(n_side, layers, 1e-3)
}

/// [`bed`] with another Verlet skin.
fn bed_with_skin(n_side: usize, layers: usize, skin: f64) -> World {
    let mut s = 99u64;
    let h = 9.6e-3;
    let mut w = empty_bed(n_side as f64 * h, skin);
    let mut id = 0;
    for k in 0..layers {
        for j in 0..n_side {
            for i in 0..n_side {
                id += 1;
                let r = if id % 97 == 0 { 4.7e-3 } else { 1.4e-3 + 3.3e-3 * rng(&mut s) };
                let x = DVec3::new((i as f64 + 0.5) * h, (j as f64 + 0.5) * h, (k as f64 + 0.5) * h);
                w.add_particle(ParticleInit::at_rest(id, x, r, 0));
            }
        }
    }
    w
}

/// Full neighbour rebuild (wrap, multi-level binning, sort, pair list, history carry-over)
/// of a 20,000-sphere polydisperse bed.
#[divan::bench(sample_count = 20)]
fn neighbor_rebuild_20k(b: divan::Bencher) {
    let mut w = bed(50, 8);
    w.rebuild();
    b.counter(divan::counter::ItemsCount::new(w.particles().len())).bench_local(|| w.rebuild());
}

/// One full step of a 2,000-sphere bed (pairs, walls, integration; no rebuild in most steps).
#[divan::bench(sample_count = 20)]
fn step_2k(b: divan::Bencher) {
    bench_steps_on_floor(b, bed(16, 8));
}

/// A bed of rigid clumps (7 spheres each: a core and six lobes, radii 1.0–3.3 mm), on the same
/// lattice as [`bed`] and in the same box, with random orientations.
fn clump_bed(n_side: usize, layers: usize) -> World {
    let mut s = 77u64;
    let h = 9.6e-3;
    let mut w = empty_bed(n_side as f64 * h, 0.49e-3);
    let mut id = 0;
    for k in 0..layers {
        for j in 0..n_side {
            for i in 0..n_side {
                id += 1;
                let r = 1.4e-3 + 1.9e-3 * rng(&mut s);
                let lobes = [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z, DVec3::NEG_Z];
                let mut spheres = vec![(DVec3::ZERO, r)];
                spheres.extend(lobes.iter().map(|&d| (d * (0.6 * r), 0.7 * r)));
                let mass = 2700.0 * 4.0 / 3.0 * std::f64::consts::PI * (1.3 * r).powi(3);
                let axis = DVec3::new(rng(&mut s) - 0.5, rng(&mut s) - 0.5, rng(&mut s) - 0.5).normalize();
                w.add_body(BodyInit {
                    id,
                    position: DVec3::new((i as f64 + 0.5) * h, (j as f64 + 0.5) * h, (k as f64 + 0.5) * h),
                    velocity: DVec3::ZERO,
                    omega: DVec3::ZERO,
                    orientation: DQuat::from_axis_angle(axis, 6.0 * rng(&mut s)),
                    mass,
                    inertia: DVec3::splat(0.4 * mass * (1.3 * r).powi(2)),
                    spheres,
                    material: 0,
                });
            }
        }
    }
    w
}

/// One full step of 700 clumps (4,900 spheres) on a vibrating floor: the cost of clumps per
/// sphere-step against [`step_sphere_bed_4900`] (counters: spheres).
#[divan::bench(sample_count = 20)]
fn step_clump_bed_4900_spheres(b: divan::Bencher) {
    bench_steps_on_floor(b, clump_bed(10, 7));
}

/// One full step of 4,900 free spheres (the bed of [`bed`], 10 x 10 x 49 lattice sites) on the
/// same floor. Skins as screenflow chooses them (half the smallest radius, at most 1 mm): 0.7 mm
/// here, 0.49 mm for the clumps. Both beds start apart on their lattices: few contacts, so
/// these two measure the per-step bookkeeping (integration, lists, walls, the body passes).
#[divan::bench(sample_count = 20)]
fn step_sphere_bed_4900(b: divan::Bencher) {
    bench_steps_on_floor(b, bed_with_skin(10, 49, 0.7e-3));
}
