//! Promise: the same input gives bit-identical results on 1 and 2 threads.

use crate::common::*;
use crate::neighbor::Rng;
use dem::*;

/// Dense polydisperse bed (radii 1.6–2.1 mm plus 8 mm spheres, compressed lattice with overlaps
/// up to ~5 %, random velocities and spins) in a periodic box on a wiggling floor, friction and
/// rolling resistance: 3000 steps on a 1-thread and a 2-thread pool must give the same bits for
/// every position, velocity, angular velocity, and the same kinetic energy.
fn bed(rolling: RollingModel) -> World {
    bed_on_pool(rolling, true)
}

fn bed_on_pool(rolling: RollingModel, exclusive: bool) -> World {
    let mut rng = Rng(7);
    let (lx, ly) = (0.12, 0.12);
    let m = material(E_STUDY, NU_STUDY, RHO);
    let mut c = cfg(5e-6, DVec3::new(0.0, 0.0, -9.81));
    c.periodic = Periodicity { x: Some((0.0, lx)), y: Some((0.0, ly)) };
    c.model.rolling = rolling;
    c.exclusive_pool = exclusive;
    let mut w = World::new(c, table_wall(m, m, 0.3, 0.5, 0.02));
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1).with_motion(Motion::wiggle(DVec3::Z, 0.004, 25.0)));
    let s = 4.0e-3;
    let mut id = 0;
    for k in 0..8 {
        for j in 0..30 {
            for i in 0..30 {
                id += 1;
                let big = k == 4 && i % 5 == 0 && j % 5 == 0;
                if k == 4 && !big && (i % 5 <= 1) && (j % 5 <= 1) {
                    continue; // room for the big ones
                }
                let r = if big { 4e-3 } else { 1.6e-3 + 0.5e-3 * rng.next() };
                let x = DVec3::new((i as f64 + 0.5) * s, (j as f64 + 0.5) * s, 2.2e-3 + k as f64 * s);
                let v = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 0.2;
                let om = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 50.0;
                w.add_particle(ParticleInit {
                    id: 100_000 - id,
                    position: x,
                    velocity: v,
                    omega: om,
                    radius: r,
                    material: 0,
                });
            }
        }
    }
    w
}

fn state_bits(w: &World) -> Vec<u64> {
    let p = w.particles();
    let mut b: Vec<u64> = p.ids().to_vec();
    for v in p.positions().iter().chain(p.velocities()).chain(p.omegas()) {
        b.extend(v.to_array().map(f64::to_bits));
    }
    b.push(w.kinetic_energy().to_bits());
    b
}

#[test]
fn thread_count_determinism_dense_bed() {
    for rolling in [RollingModel::None, RollingModel::Epsd2, RollingModel::Cdt] {
        let steps = if rolling == RollingModel::None { 2000 } else { 600 };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut w = bed(rolling);
                w.run(1);
                let pairs0 = w.listed_pairs();
                w.run(steps - 1);
                (state_bits(&w), pairs0, w.neighbor_builds(), w.particles().len())
            })
        };
        let (a, pairs, builds, n) = run(1);
        let (b, _, builds2, _) = run(2);
        // and the work-stealing variant (several worlds sharing a pool), two worlds at once
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let both: Vec<Vec<u64>> = pool.install(|| {
            use rayon::prelude::*;
            (0..2)
                .into_par_iter()
                .map(|_| {
                    let mut w = bed_on_pool(rolling, false);
                    w.run(steps);
                    state_bits(&w)
                })
                .collect()
        });
        assert!(both.iter().all(|s| *s == a), "{rolling:?}: work-stealing variant differs");
        assert!(
            pairs > 16_384 && n > 4096,
            "bed too small to exercise the parallel paths: {pairs} pairs, {n} particles"
        );
        assert!(builds > 3, "no neighbour rebuilds happened ({builds})");
        assert_eq!(builds, builds2);
        assert!(a == b, "{rolling:?}: 1 and 2 threads differ");
    }
}
