//! The deck in the DEM world: spheres pass apertures they fit through, rest on the rims of
//! those they do not, and pass cleanly with Gaudin's probability (docs/validation.md §5.3,
//! §6 T17), on a 10 mm plate and on a sheet (thickness 0); a tapered hole lets through a sphere
//! that a straight one holds.

use dem::{DVec3, Interaction, Material, MaterialTable, ParticleInit, World, WorldConfig};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use screenflow::deck::ApertureLattice;
use screenflow::deck::ApertureShape;
use screenflow::scene::model::Deck;
use screenflow::sim::screen::deck_wall;

/// A horizontal static deck of `panels x panels` panels of 200 mm, each with 10 x 10 square
/// holes of `a` = 10 mm at a 20 mm pitch (open area A_o = 0.25), `thickness_m` thick (0: a
/// sheet), the hole walls tapered by `taper_deg`.
fn profiled_deck(panels: u32, thickness_m: f64, taper_deg: f64) -> Deck {
    let mut lattice =
        ApertureLattice::from_count(ApertureShape::Square, (0.010, 0.010), (0.2, 0.2), (10, 10), None).unwrap();
    lattice.taper_rad = taper_deg.to_radians();
    Deck {
        material: 1,
        incline_rad: 0.0,
        panels_along: panels,
        panels_across: panels,
        panel_length_m: 0.2,
        panel_width_m: 0.2,
        thickness_m,
        panels: vec![lattice; (panels * panels) as usize],
        side_wall_height_m: 0.1,
        back_wall_height_m: 0.1,
        periodic_across: false,
    }
}

fn world(dt: f64) -> World {
    let rock = Material { youngs_modulus: 5e7, poisson_ratio: 0.45, density: 2700.0 };
    let steel = Material { youngs_modulus: 2e11, poisson_ratio: 0.3, density: 7800.0 };
    let mut table = MaterialTable::new(vec![rock, steel]);
    table.set_interaction(0, 1, Interaction { restitution: 0.3, friction: 0.5, rolling_friction: 0.0 });
    table.set_interaction(0, 0, Interaction { restitution: 0.3, friction: 0.5, rolling_friction: 0.0 });
    World::new(WorldConfig::new(dt), table)
}

#[test]
fn a_sphere_smaller_than_the_aperture_dropped_over_its_centre_passes() {
    for thickness in [0.010, 0.0] {
        let d = profiled_deck(1, thickness, 0.0);
        let mut w = world(5e-6);
        w.add_wall(deck_wall(&d, None));
        // hole (0, 0) is centred at (10, 10) mm; an 8 mm sphere 5 mm above the top face
        w.add_particle(ParticleInit::at_rest(1, DVec3::new(0.010, 0.010, 0.009), 0.004, 0));
        w.run(20_000); // 0.1 s: free fall of 49 mm
        let z = w.particles().positions()[0].z;
        assert!(z < -thickness - 0.004, "thickness {thickness}: the sphere is below the plate: z = {z}");
    }
}

/// A 12 mm sphere over a 10 mm hole settles on the four rims: its centre rests at
/// sqrt(r^2 - (a/2)^2) = sqrt(36 - 25) mm = 3.317 mm above the top face, less the rims'
/// overlaps (micrometres: the sphere weighs 24 mN on four stiff contacts).
#[test]
fn a_sphere_larger_than_the_aperture_rests_on_its_rims() {
    for thickness in [0.010, 0.0] {
        let d = profiled_deck(1, thickness, 0.0);
        let mut w = world(5e-6);
        w.add_wall(deck_wall(&d, None));
        w.add_particle(ParticleInit::at_rest(1, DVec3::new(0.010, 0.010, 0.006), 0.006, 0));
        w.run(100_000); // 0.5 s: settled (e = 0.3 damps the bounces)
        let p = w.particles().positions()[0];
        let rest = (0.006f64.powi(2) - 0.005f64.powi(2)).sqrt();
        assert!(p.z < rest && rest - p.z < 20e-6, "thickness {thickness}: centre at {p:?}, expected just below {rest}");
        assert!((p.x - 0.010).abs() < 1e-6 && (p.y - 0.010).abs() < 1e-6, "centred over the hole: {p:?}");
        assert_eq!(w.wall_contacts().len(), 4, "four rim contacts: {:?}", w.wall_contacts());
        assert!(w.particles().velocities()[0].length() < 1e-4);
    }
}

/// Relief against pegging: a 10.6 mm sphere wedged halfway into a 10 mm hole of a 10 mm plate
/// (its centre 5 mm below the top face, 0.3 mm into each wall: the bed pushed it there). In a
/// straight hole the four walls squeeze it with about 30 N each, and friction (0.5) holds its
/// 17 mN weight: it stays. With walls tapered by 5 degrees the opening at its centre's depth
/// is 10 + 2 x 5 tan 5 = 10.87 mm and every wall leans away from it: it falls out below.
#[test]
fn a_tapered_hole_lets_through_a_sphere_that_a_straight_one_holds() {
    let r = 0.0053;
    let start = DVec3::new(0.010, 0.010, -0.005);
    for (taper_deg, passes) in [(0.0, false), (5.0, true)] {
        let d = profiled_deck(1, 0.010, taper_deg);
        let mut w = world(1e-6);
        w.add_wall(deck_wall(&d, None));
        w.add_particle(ParticleInit::at_rest(1, start, r, 0));
        w.run(100_000); // 0.1 s: a free fall of 49 mm
        let z = w.particles().positions()[0].z;
        if passes {
            assert!(z < -0.010 - r, "taper {taper_deg}: it fell out of the hole: z = {z}");
        } else {
            assert!((z - start.z).abs() < 1e-4, "taper {taper_deg}: it is held where it was: z = {z}");
            assert_eq!(w.wall_contacts().len(), 4, "by the four walls");
        }
    }
}

/// Gaudin (1939): a sphere of diameter d dropped at a random place over square apertures of
/// width a at pitch a + w passes without touching the deck with p = A_o (1 - d/a)^2. We drop
/// 3,600 spheres per size, one in every other cell of the lattice in both directions (40 mm
/// apart: they cannot meet), each uniformly placed in its 20 mm cell, at 1 m/s from just above
/// the plate, and count those that went below the plate without any deck contact. The
/// tolerance is four standard errors of a binomial proportion, sqrt(p (1 - p) / n).
#[test]
fn clean_passage_follows_gaudin() {
    gaudin(0.010);
}

/// The same on a sheet: Gaudin's probability holds for any thickness (a sphere that clears the
/// rims at the top touches nothing below).
#[test]
fn clean_passage_through_a_sheet_follows_gaudin() {
    gaudin(0.0);
}

fn gaudin(thickness: f64) {
    let a = 0.010;
    let pitch = 0.020;
    let area_fraction = (a / pitch) * (a / pitch);
    for (k, diameter) in [0.003, 0.005, 0.007].into_iter().enumerate() {
        let r = diameter / 2.0;
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + k as u64);
        let (mut drops, mut clean) = (0u64, 0u64);
        for _round in 0..4 {
            let d = profiled_deck(6, thickness, 0.0); // 1.2 x 1.2 m, 60 x 60 holes
            let mut w = world(1e-5);
            w.add_wall(deck_wall(&d, None));
            let mut id = 0;
            for i in (0..60).step_by(2) {
                for j in (0..60).step_by(2) {
                    let x = (i as f64 + rng.random::<f64>()) * pitch;
                    let y = (j as f64 + rng.random::<f64>()) * pitch;
                    id += 1;
                    w.add_particle(ParticleInit {
                        id,
                        position: DVec3::new(x, y, r + 0.0005),
                        velocity: DVec3::new(0.0, 0.0, -1.0),
                        omega: DVec3::ZERO,
                        radius: r,
                        material: 0,
                    });
                }
            }
            let n = w.particles().len();
            let mut touched = std::collections::HashSet::new();
            for _ in 0..2000 {
                w.step();
                let ids = w.particles().ids();
                for c in w.wall_contacts() {
                    touched.insert(ids[c.particle as usize]);
                }
            }
            let p = w.particles();
            for i in 0..n {
                let below = p.positions()[i].z < -thickness - r;
                if below && !touched.contains(&p.ids()[i]) {
                    clean += 1;
                }
            }
            drops += n as u64;
        }
        let measured = clean as f64 / drops as f64;
        let expected = area_fraction * (1.0 - diameter / a).powi(2);
        let se = (expected * (1.0 - expected) / drops as f64).sqrt();
        eprintln!(
            "gaudin, thickness {thickness}, d/a = {}: {measured:.4} vs {expected:.4} +- {se:.4} ({drops} drops)",
            diameter / a
        );
        assert!(
            (measured - expected).abs() < 4.0 * se,
            "d/a = {}: p = {measured:.4}, Gaudin {expected:.4} +- {se:.4}",
            diameter / a
        );
    }
}
