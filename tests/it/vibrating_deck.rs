//! A single sphere on the vibrating inclined deck: it leaves the deck when the deck's
//! acceleration normal to its surface first exceeds gravity's normal component (the throw
//! number, docs/validation.md §6 T16), and it is carried along the deck.

use dem::{DVec3, Interaction, Material, MaterialTable, ParticleInit, World, WorldConfig};
use screenflow::deck::ApertureLattice;
use screenflow::deck::ApertureShape;
use screenflow::deck::DeckFrame;
use screenflow::scene::model::{Deck, Vibration};
use screenflow::sim::screen::deck_wall;

const G: f64 = 9.81;

/// Six 150 mm panels of 10 x 10 mm holes, inclined 10 degrees.
fn deck(incline_deg: f64) -> Deck {
    let lattice =
        ApertureLattice::from_count(ApertureShape::Square, (0.010, 0.010), (0.15, 0.15), (5, 5), None).unwrap();
    Deck {
        material: 1,
        incline_rad: incline_deg.to_radians(),
        panels_along: 6,
        panels_across: 1,
        panel_length_m: 0.15,
        panel_width_m: 0.15,
        thickness_m: 0.010,
        panels: vec![lattice; 6],
        side_wall_height_m: 0.2,
        back_wall_height_m: 0.2,
        periodic_across: false,
    }
}

/// 4 mm at 25 Hz along `angle_deg` from the downstream horizontal, starting at rest at its
/// lowest point (phase -90 degrees): X(t) = -A d cos(w t), acceleration A w^2 d cos(w t).
fn vibration(angle_deg: f64) -> Vibration {
    let angle = angle_deg.to_radians();
    Vibration {
        amplitude_m: 0.004,
        frequency_hz: 25.0,
        angle_rad: angle,
        phase_rad: -std::f64::consts::FRAC_PI_2,
        direction_world: [angle.cos(), 0.0, angle.sin()],
    }
}

fn world(dt: f64, particle_youngs: f64) -> World {
    let rock = Material { youngs_modulus: particle_youngs, poisson_ratio: 0.45, density: 2700.0 };
    let steel = Material { youngs_modulus: 2e11, poisson_ratio: 0.3, density: 7800.0 };
    let mut table = MaterialTable::new(vec![rock, steel]);
    for (i, j) in [(0, 0), (0, 1)] {
        table.set_interaction(i, j, Interaction { restitution: 0.3, friction: 0.5, rolling_friction: 0.0 });
    }
    World::new(WorldConfig::new(dt), table)
}

/// A sphere resting on the land between holes of the deck at its starting position
/// (X(0) = -A d), at the Hertz static overlap under its weight's normal component.
fn resting_sphere(w: &mut World, d: &Deck, v: &Vibration, x_deck: f64, youngs: f64, r: f64) {
    let frame = DeckFrame::new(d.incline_rad);
    let m = 2700.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let y_eff = 1.0 / ((1.0 - 0.45f64.powi(2)) / youngs + (1.0 - 0.3f64.powi(2)) / 2e11);
    let weight_n = m * G * d.incline_rad.cos();
    let overlap = (3.0 * weight_n / (4.0 * y_eff * r.sqrt())).powf(2.0 / 3.0);
    let start = -DVec3::from(v.direction_world) * v.amplitude_m;
    // land at y = 30 mm (between hole rows at 15 and 45 mm)
    let position = start + frame.to_world(DVec3::new(x_deck, 0.030, r - overlap));
    w.add_particle(ParticleInit::at_rest(1, position, r, 0));
}

/// Rigid prediction: contact is lost when A w^2 sin(b) cos(w t) < -g cos(a), b = stroke angle to
/// the deck (angle + incline): w t = 90 deg + asin(1/Gamma), Gamma = A w^2 sin b / (g cos a) =
/// 9.87 for the study (95 + 10 degrees). A stiff particle (E = 5e9 Pa) keeps the Hertz contact's
/// own lag small: at its static load the contact's natural period is about 0.3 ms, 2.7 degrees
/// of phase, and with the damping of e = 0.3 the release lags the rigid prediction by well
/// under half of that; the tolerance is 1 degree.
#[test]
fn first_lift_off_phase_follows_the_throw_number() {
    let d = deck(10.0);
    let v = vibration(95.0);
    let youngs = 5e9;
    let dt = 1e-6;
    let mut w = world(dt, youngs);
    w.add_wall(deck_wall(&d, Some(&v)));
    resting_sphere(&mut w, &d, &v, 0.300, youngs, 0.003);
    let omega = 2.0 * std::f64::consts::PI * 25.0;
    let beta = v.angle_rad + d.incline_rad;
    let gamma = v.amplitude_m * omega * omega * beta.sin() / (G * d.incline_rad.cos());
    assert!((gamma - 9.868).abs() < 1e-3, "{gamma}");
    let expected_deg = 90.0 + (1.0 / gamma).asin().to_degrees();
    let mut lift_off = None;
    for step in 1..=20_000u64 {
        w.step();
        // ignore the first 0.5 ms (the sphere settles on its contact)
        if step > 500 && w.wall_contacts().is_empty() {
            lift_off = Some(step as f64 * dt * omega);
            break;
        }
    }
    let phase_deg = lift_off.expect("the sphere leaves the deck within half a period").to_degrees();
    eprintln!("lift-off at {phase_deg:.2} deg, rigid prediction {expected_deg:.2} deg (Gamma = {gamma:.3})");
    assert!((phase_deg - expected_deg).abs() < 1.0, "lift-off at {phase_deg} deg, expected {expected_deg}");
}

/// A 12 mm sphere (it cannot pass the 10 mm holes) from 100 mm after the feed end: its mean
/// speed along the deck until it reaches 800 mm or 2 s (50 periods) pass, printed for the
/// README. It must move downstream: a deck that does not transport a single sphere would
/// hold every particle.
#[test]
fn a_single_sphere_is_transported_along_the_deck() {
    for angle in [95.0, 85.0] {
        let d = deck(10.0);
        let v = vibration(angle);
        let mut w = world(5e-6, 5e7);
        w.add_wall(deck_wall(&d, Some(&v)));
        resting_sphere(&mut w, &d, &v, 0.100, 5e7, 0.006);
        let frame = DeckFrame::new(d.incline_rad);
        let x0 = frame.to_deck(w.particles().positions()[0]).x;
        let mut t = 0.0;
        while t < 2.0 && frame.to_deck(w.particles().positions()[0]).x < 0.800 {
            w.run(1000);
            t += 1000.0 * 5e-6;
        }
        let x1 = frame.to_deck(w.particles().positions()[0]).x;
        let speed = (x1 - x0) / t;
        eprintln!(
            "stroke {angle} deg from the downstream horizontal: {speed:.3} m/s along the deck ({:.0} mm in {t:.2} s)",
            (x1 - x0) * 1e3
        );
        assert!(speed > 0.0, "{angle}: {speed}");
    }
}
