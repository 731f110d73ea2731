//! A heavy sphere landing on a fine that lies on a plate: the rebound of a three-body contact.

use crate::common::*;
use dem::*;

const R_FINE: f64 = 1.4e-3;
const R_ROCK: f64 = 10.3e-3;

/// Rebound speed of a 20.6 mm rock after it lands at `v` on a fixed floor, on a 2.8 mm fine
/// resting there (`fine`: the fine pinned between them) or on the floor itself; restitution
/// `e` for every pair, time step `dt`.
fn rock_rebound(fine: bool, e: f64, v: f64, dt: f64) -> f64 {
    let rock = material(E_STUDY, NU_STUDY, RHO);
    let mut c = cfg(dt, DVec3::new(0.0, 0.0, -9.81));
    c.skin = 0.5 * R_FINE;
    let mut w = World::new(c, table_wall(rock, rock, e, 0.0, 0.0));
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
    let below = if fine { 2.0 * R_FINE } else { 0.0 };
    if fine {
        w.add_particle(ParticleInit::at_rest(1, DVec3::new(0.0, 0.0, R_FINE), R_FINE, 0));
    }
    w.add_particle(ParticleInit {
        id: 2,
        position: DVec3::new(0.0, 0.0, below + R_ROCK + 1e-9),
        velocity: DVec3::new(0.0, 0.0, -v),
        omega: DVec3::ZERO,
        radius: R_ROCK,
        material: 0,
    });
    let rock = w.particles().index_of(2).unwrap();
    let mut left = false;
    for _ in 0..1_000_000 {
        w.step();
        let vz = w.particles().velocities()[rock].z;
        let z = w.particles().positions()[rock].z;
        // it has left once it rises clear of what it landed on
        left |= vz > 0.0 && z > below + R_ROCK + 1e-6;
        if left {
            return vz;
        }
    }
    panic!("the rock never left");
}

/// The Hertz-Mindlin dashpot of a pair scales with sqrt(m*), and a pair's m* with a fine is the
/// fine's: a rock that lands on a fine pinned on the plate meets two contacts damped for the
/// fine's mass, and keeps most of its speed. The damping ratio of the rock's bounce is the
/// pair's, -ln e / sqrt(ln^2 e + pi^2) = 0.358 at e = 0.3, scaled by about sqrt(m_fine / m_rock)
/// = (1.4 / 10.3)^1.5 = 0.050: 0.018, an effective restitution exp(-pi 0.018) = 0.95, where the
/// same rock on the bare plate bounces with 0.3. The series springs of the two contacts shift
/// that estimate by a factor of order one in the damping ratio: asserted between 0.9 and 0.99.
/// It is the contact model's, not the step's: the rebound is the same to 1e-4 at dt / 16 (the
/// fine's own contacts are resolved in tens of steps at the study's 5e-6 s).
#[test]
fn a_rock_on_a_pinned_fine_rebounds_almost_elastically() {
    let bare = rock_rebound(false, 0.3, 1.48, 5e-6) / 1.48;
    assert!((bare - 0.3).abs() < 0.005, "bare plate: e = {bare}");
    let coarse = rock_rebound(true, 0.3, 1.48, 5e-6) / 1.48;
    let fine_step = rock_rebound(true, 0.3, 1.48, 5e-6 / 16.0) / 1.48;
    assert!(coarse > 0.9 && coarse < 0.99, "on the fine: e = {coarse}");
    assert!((coarse - fine_step).abs() < 1e-4, "dt: {coarse}, dt / 16: {fine_step}");
}
