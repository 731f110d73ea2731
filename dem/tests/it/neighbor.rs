//! Neighbour list, removal, histories, loader errors.

use crate::common::*;
use dem::*;

/// Tiny deterministic generator (xorshift64*), so tests need no dependency.
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Every pair closer than R_i + R_j (minimum image over the periodic x, y) is listed, exactly
/// once, with a 10:1 size ratio (multi-level grid with cross-level search).
#[test]
fn pair_list_finds_every_contact_at_ten_to_one() {
    let mut rng = Rng(42);
    let (lx, ly) = (0.1, 0.08);
    let mut w = gas_box(lx, ly, 1e-6, 0.3e-3);
    let mut ps = Vec::new();
    for id in 0..3000u64 {
        let r = if id % 50 == 0 {
            7e-3
        } else if id % 7 == 0 {
            2.5e-3
        } else {
            0.7e-3
        };
        let x = DVec3::new(rng.next() * lx, rng.next() * ly, rng.next() * 0.03);
        ps.push(ParticleInit::at_rest(id * 3 + 1, x, r, 0));
    }
    w.add_particles(&ps);
    w.rebuild();
    let per = w.config().periodic;
    let p = w.particles();
    let mut brute = std::collections::BTreeSet::new();
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let d = per.min_image(p.positions()[i] - p.positions()[j]);
            let cut = p.radii()[i] + p.radii()[j] + w.config().skin;
            if d.length() < cut * (1.0 - 1e-12) {
                let (a, b) = (p.ids()[i].min(p.ids()[j]), p.ids()[i].max(p.ids()[j]));
                brute.insert((a, b));
            }
        }
    }
    let listed = w.listed_pair_ids();
    let set: std::collections::BTreeSet<(u64, u64)> = listed.iter().copied().collect();
    assert_eq!(set.len(), listed.len(), "a pair is listed twice");
    for pr in &brute {
        assert!(set.contains(pr), "pair {pr:?} missing from the list");
    }
    assert!(brute.len() > 1000, "test too sparse: {}", brute.len());
}

/// With bodies the coarse pass runs over bounding spheres (`PairList::build`): it must still
/// list every sub-sphere pair of two bodies, or of a body and a free sphere, closer than
/// r_i + r_j + skin (minimum image over periodic x, y), exactly once, and none inside a body.
/// Clumps of 2 to 5 spheres of 0.5 to 4 mm, with long arms (bounding radius up to 3x the
/// largest member), and free spheres, dense enough for several thousand pairs.
#[test]
fn body_pair_list_finds_every_contact() {
    let mut rng = Rng(7);
    let (lx, ly) = (0.06, 0.05);
    let mut c = cfg(1e-6, DVec3::ZERO);
    c.periodic = Periodicity { x: Some((0.0, lx)), y: Some((0.0, ly)) };
    c.skin = 0.4e-3;
    let m = material(E_STUDY, NU_STUDY, RHO);
    let mut w = World::new(c, table1(m, 0.3, 0.5, 0.0));
    for id in 1..=700u64 {
        let centre = DVec3::new(rng.next() * lx, rng.next() * ly, rng.next() * 0.02);
        if id % 4 == 0 {
            w.add_particle(ParticleInit::at_rest(id, centre, 0.5e-3 + 3.5e-3 * rng.next(), 0));
            continue;
        }
        let n = 2 + (id % 4) as usize;
        let spheres: Vec<(DVec3, f64)> = (0..n)
            .map(|_| {
                let r = 0.5e-3 + 3.5e-3 * rng.next();
                let off = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * (4.0 * r);
                (off, r)
            })
            .collect();
        let q = DQuat::from_axis_angle(DVec3::new(rng.next(), rng.next(), 0.3).normalize(), 6.0 * rng.next());
        w.add_body(BodyInit {
            id,
            position: centre,
            velocity: DVec3::ZERO,
            omega: DVec3::ZERO,
            orientation: q,
            mass: 1e-3,
            inertia: DVec3::splat(1e-9),
            spheres,
            material: 0,
        });
    }
    // one step places the sub-spheres (and wraps them on their own at its rebuild)
    w.step();
    w.rebuild();
    let per = w.config().periodic;
    let p = w.particles();
    let body = p.body_indices();
    let mut brute = std::collections::BTreeSet::new();
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            if body[i] == body[j] && body[i] != NO_BODY {
                continue;
            }
            let d = per.min_image(p.positions()[i] - p.positions()[j]);
            let cut = p.radii()[i] + p.radii()[j] + w.config().skin;
            if d.length() < cut * (1.0 - 1e-12) {
                brute.insert((i.min(j), i.max(j)));
            }
        }
    }
    let listed: Vec<(usize, usize)> = w.listed_pair_indices().iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
    let set: std::collections::BTreeSet<(usize, usize)> = listed.iter().copied().collect();
    assert_eq!(set.len(), listed.len(), "a pair is listed twice");
    for &(a, b) in &set {
        assert!(body[a] != body[b] || body[a] == NO_BODY, "pair ({a}, {b}) inside body {}", body[a]);
    }
    for pr in &brute {
        assert!(set.contains(pr), "pair {pr:?} missing from the list");
    }
    assert!(brute.len() > 3000, "test too sparse: {}", brute.len());
}

/// Removing a particle keeps the order of the others and their contact histories; the removal is
/// deterministic (two identical worlds give bit-identical states after removing the same ids).
#[test]
fn history_follows_particles_through_removal_and_rebuild() {
    let make = || {
        let m = material(E_STUDY, NU_STUDY, RHO);
        let mut w = World::new(cfg(5e-6, DVec3::new(0.0, 0.0, -9.81)), table_wall(m, m, 0.3, 0.5, 0.0));
        w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
        let r = 1.4e-3;
        for k in 0..5u64 {
            w.add_particle(ParticleInit {
                id: 10 + k,
                position: DVec3::new(2.0 * r * k as f64 * 0.999, 0.0, r * 0.999),
                velocity: DVec3::new(0.0, 0.05 * k as f64, 0.0),
                omega: DVec3::ZERO,
                radius: r,
                material: 0,
            });
        }
        w.run(20);
        w
    };
    let mut w = make();
    let h12 = w.pair_history(10, 11).expect("pair (10, 11) listed").0;
    assert!(h12 != DVec3::ZERO, "no tangential history to carry");
    let wall_before: Vec<_> =
        w.wall_contacts().iter().map(|s| (w.particles().ids()[s.particle as usize], s.shear)).collect();
    assert_eq!(w.remove_ids(&[12]), 1);
    // the guard and the statistics work on a stale list too
    assert!(w.check(&GuardLimits::default()).is_ok());
    let _ = w.contact_stats();
    assert_eq!(w.particles().ids().to_vec(), vec![10, 11, 13, 14]);
    assert_eq!(w.pair_history(10, 11).unwrap().0, h12);
    let wall_after: Vec<_> =
        w.wall_contacts().iter().map(|s| (w.particles().ids()[s.particle as usize], s.shear)).collect();
    let expect: Vec<_> = wall_before.into_iter().filter(|(id, _)| *id != 12).collect();
    assert_eq!(wall_after, expect);
    w.rebuild();
    assert_eq!(w.pair_history(10, 11).unwrap().0, h12);
    assert_eq!(w.pair_history(11, 10).unwrap().0, -h12);
    let mut w2 = make();
    w2.remove_ids(&[12]);
    w.run(300);
    w2.run(300);
    let bits = |w: &World| {
        w.particles()
            .positions()
            .iter()
            .chain(w.particles().velocities())
            .flat_map(|v| v.to_array())
            .map(f64::to_bits)
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&w), bits(&w2));
}

/// The CSV loader names the file, line and column of a bad value; velocity columns are optional.
#[test]
fn particle_csv_errors_name_file_line_column() {
    let f = std::path::Path::new("bed.csv");
    let ok =
        dem::particle::csv::parse_particles_csv("id,x_m,y_m,z_m,radius_m\n1,0,0,0.1,0.002\n2,0.01,0,0.1,0.002\n", f, 0)
            .unwrap();
    assert_eq!(ok.len(), 2);
    assert_eq!(ok[1].velocity, DVec3::ZERO);
    let e = dem::particle::csv::parse_particles_csv(
        "id,x_m,y_m,z_m,radius_m,vx_m_s\n1,0,0,0.1,0.002,0\n2,0.01,abc,0.1,0.002,0\n",
        f,
        0,
    )
    .unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (3, Some("y_m")));
    assert_eq!(e.to_string(), "bed.csv:3: column `y_m`: expected a number, found `abc`");
    let e = dem::particle::csv::parse_particles_csv("id,x_m,y_m,radius_m\n", f, 0).unwrap_err();
    assert_eq!(e.column.as_deref(), Some("z_m"));
    let e = dem::particle::csv::parse_particles_csv("id,x_m,y_m,z_m,radius_m\n1,0,0,0,-1\n", f, 0).unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (2, Some("radius_m")));
    let e = load_particles_csv("/nonexistent/bed.csv", 0).unwrap_err();
    assert!(e.to_string().starts_with("/nonexistent/bed.csv: cannot read file"));
}

/// The guard names the first particle (by id) in trouble and the cause.
#[test]
fn guard_reports_first_bad_particle() {
    let mut w = World::new(cfg(5e-6, DVec3::ZERO), table1(material(E_STUDY, NU_STUDY, RHO), 0.3, 0.5, 0.0));
    let r = 1e-3;
    w.add_particle(ParticleInit::at_rest(7, DVec3::ZERO, r, 0));
    w.add_particle(ParticleInit::at_rest(5, DVec3::new(1.2 * r, 0.0, 0.0), r, 0));
    w.add_particle(ParticleInit {
        id: 9,
        position: DVec3::new(0.1, 0.0, 0.0),
        velocity: DVec3::new(500.0, 0.0, 0.0),
        omega: DVec3::ZERO,
        radius: r,
        material: 0,
    });
    w.rebuild();
    let v = w.check(&GuardLimits { max_overlap_fraction: 0.5, max_speed: 100.0 }).unwrap_err();
    assert_eq!(v.particle_id, 5);
    assert!(matches!(v.cause, GuardCause::Overlap { partner: Some(7), .. }), "{v}");
    let v = w.check(&GuardLimits { max_overlap_fraction: 0.9, max_speed: 100.0 }).unwrap_err();
    assert_eq!(v.particle_id, 9);
    assert!(matches!(v.cause, GuardCause::Speed { .. }));
    w.particles_mut().velocities_mut()[0].y = f64::NAN;
    let v = w.check(&GuardLimits { max_overlap_fraction: 0.9, max_speed: 1e3 }).unwrap_err();
    assert_eq!(v.particle_id, w.particles().ids()[0]);
    assert!(v.to_string().contains("non-finite velocity"), "{v}");
}

/// Degenerate worlds step without panicking: empty, then one particle fed in, then removed again,
/// in a periodic box with a moving wall (the screen feeds and drains particles this way).
#[test]
fn empty_and_single_particle_worlds_step() {
    let mut c = cfg(5e-6, DVec3::new(0.0, 0.0, -9.81));
    c.periodic = Periodicity { x: Some((0.0, 0.05)), y: Some((0.0, 0.05)) };
    let m = material(E_STUDY, NU_STUDY, RHO);
    let mut w = World::new(c, table_wall(m, m, 0.3, 0.5, 0.0));
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1).with_motion(Motion::wiggle(DVec3::Z, 0.004, 25.0)));
    w.run(10);
    assert_eq!(w.kinetic_energy(), 0.0);
    w.add_particle(ParticleInit::at_rest(5, DVec3::new(0.049, 0.001, 0.01), 2e-3, 0));
    w.run(3000);
    assert!(w.check(&GuardLimits::default()).is_ok());
    let p = w.particles().positions()[0];
    assert!(p.x >= -0.001 && p.x < 0.051 && p.z > 0.0, "{p:?}");
    w.remove_ids(&[5]);
    w.run(10);
    assert!(w.particles().is_empty());
}

/// Particles added and removed between rebuilds (as a screen's feeder and fates do every few
/// steps) keep the list complete: at every step, every pair that touches (minimum image over
/// periodic x and y) is listed; no change forces a rebuild; and the run follows the one that
/// rebuilds after every change to rounding (the new pairs sum in the far group, in another
/// order). Spheres of 0.7 to 2.5 mm (or clumps of two) falling onto a vibrated bed.
#[test]
fn particles_added_and_removed_between_rebuilds_keep_every_contact() {
    for clumps in [false, true] {
        let make = || {
            let mut c = cfg(5e-6, DVec3::new(0.0, 0.0, -9.81));
            c.periodic = Periodicity { x: Some((0.0, 0.03)), y: Some((0.0, 0.02)) };
            c.skin = 0.5e-3;
            let m = material(E_STUDY, NU_STUDY, RHO);
            let mut w = World::new(c, table_wall(m, m, 0.3, 0.5, 0.0));
            w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1).with_motion(Motion::wiggle(
                DVec3::Z,
                0.0005,
                25.0,
            )));
            w
        };
        let mut rng = Rng(if clumps { 11 } else { 5 });
        let mut next_id = 1u64;
        let add = |w: &mut World, (id, x, v, r): (u64, DVec3, DVec3, f64)| {
            if clumps {
                w.add_body(BodyInit {
                    id,
                    position: x,
                    velocity: v,
                    omega: DVec3::ZERO,
                    orientation: DQuat::IDENTITY,
                    mass: sphere_mass(r, RHO) * 1.5,
                    inertia: DVec3::splat(0.4 * sphere_mass(r, RHO) * r * r),
                    spheres: vec![(DVec3::new(-0.4 * r, 0.0, 0.0), r), (DVec3::new(0.4 * r, 0.0, 0.0), 0.8 * r)],
                    material: 0,
                });
            } else {
                w.add_particle(ParticleInit {
                    id,
                    position: x,
                    velocity: v,
                    omega: DVec3::ZERO,
                    radius: r,
                    material: 0,
                });
            }
        };
        let (mut lazy, mut eager) = (make(), make());
        // two touching layers of spheres on the floor to start with
        for layer in 0..2 {
            for i in 0..15 {
                for j in 0..10 {
                    let o = layer as f64 * 1e-3;
                    let x = DVec3::new(
                        1e-3 + 2e-3 * i as f64 + o,
                        1e-3 + 2e-3 * j as f64 + o,
                        1.0e-3 + 1.45e-3 * layer as f64,
                    );
                    let p = ParticleInit::at_rest(next_id, x, 1e-3, 0);
                    lazy.add_particle(p);
                    eager.add_particle(p);
                    next_id += 1;
                }
            }
        }
        // the same particles (or clumps) by id (the eager world sorts at every change)
        let state = |w: &World| {
            let (p, b) = (w.particles(), w.bodies());
            let free = (0..p.len()).filter(|&i| p.body_indices()[i] == NO_BODY);
            let mut v: Vec<(u64, DVec3)> = free
                .map(|i| (p.ids()[i], p.positions()[i]))
                .chain((0..b.len()).map(|k| (b.ids()[k], b.positions()[k])))
                .collect();
            v.sort_by_key(|s| s.0);
            v
        };
        let (per, per_skin) = (lazy.config().periodic, lazy.config().skin);
        let (mut checked_contacts, mut changes, mut close) = (0usize, 0usize, 0usize);
        for step in 0..20_000u64 {
            // every 50 steps up to three particles where they overlap nothing (the clumps' bounding
            // sphere is 1.4 r; the floor rises to 1 mm), every 150 steps the oldest particle leaves
            if step % 50 == 0 {
                for _ in 0..3 {
                    let x = DVec3::new(0.03 * rng.next(), 0.02 * rng.next(), 0.005 + 0.012 * rng.next());
                    let v = DVec3::new(0.2 * (rng.next() - 0.5), 0.2 * (rng.next() - 0.5), -0.2 * rng.next());
                    let r = 0.7e-3 + 1.8e-3 * rng.next();
                    let per = lazy.config().periodic;
                    let p = lazy.particles();
                    let free = (0..p.len())
                        .all(|j| per.min_image(x - p.positions()[j]).length() > 1.4 * r + 1.4 * p.radii()[j]);
                    if free {
                        add(&mut lazy, (next_id, x, v, r));
                        add(&mut eager, (next_id, x, v, r));
                        next_id += 1;
                        changes += 1;
                        eager.rebuild();
                    }
                }
            }
            // every 25 steps one just above a particle of the bed, within the skin of it and
            // falling onto it: it touches before the next rebuild
            if step % 25 == 12 {
                let p = lazy.particles();
                let j = (rng.next() * p.len() as f64) as usize % p.len();
                let r = 0.7e-3 + 0.8e-3 * rng.next();
                let x = p.positions()[j] + DVec3::new(0.0, 0.0, p.radii()[j] + r + 0.2 * per_skin);
                let free = (0..p.len())
                    .all(|k| k == j || per.min_image(x - p.positions()[k]).length() > 1.4 * r + p.radii()[k]);
                let v = p.velocities()[j] - DVec3::Z * 0.5;
                if free && p.body_indices()[j] == NO_BODY {
                    add(&mut lazy, (next_id, x, v, r));
                    add(&mut eager, (next_id, x, v, r));
                    next_id += 1;
                    changes += 1;
                    close += 1;
                    eager.rebuild();
                }
            }
            if step % 150 == 149 {
                if let Some(&id) = lazy.particles().ids().iter().min() {
                    lazy.remove_ids(&[id]);
                    eager.remove_ids(&[id]);
                    changes += 1;
                    eager.rebuild();
                }
            }
            lazy.step();
            eager.step();
            if step == 2000 {
                // rounding (1e-16 relative) grows tenfold every 500 steps in this bed, a missed or
                // spurious pair moves a particle by micrometres within a few steps
                let worst = state(&lazy)
                    .iter()
                    .zip(&state(&eager))
                    .map(|(x, y)| per.min_image(x.1 - y.1).length())
                    .fold(0.0, f64::max);
                assert!(worst < 1e-10, "after 2000 steps positions differ by {worst} m (clumps {clumps})");
            }
            // every pair every 50 steps, the pairs of the last ten particles added every step
            {
                let p = lazy.particles();
                let listed: std::collections::BTreeSet<(usize, usize)> =
                    lazy.listed_pair_indices().iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
                let body = p.body_indices();
                let recent = |i: usize| p.ids()[i] + 10 >= next_id;
                for i in 0..p.len() {
                    for j in i + 1..p.len() {
                        if step % 50 != 0 && !recent(i) && !recent(j) {
                            continue;
                        }
                        if body[i] != NO_BODY && body[i] == body[j] {
                            continue;
                        }
                        let d = per.min_image(p.positions()[i] - p.positions()[j]);
                        if d.length() < p.radii()[i] + p.radii()[j] {
                            assert!(
                                listed.contains(&(i, j)),
                                "step {step}: touching pair ({i}, {j}) not listed (clumps {clumps})"
                            );
                            checked_contacts += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(lazy.stage_times().forced_rebuilds, 0, "a change forced a rebuild (clumps {clumps})");
        assert!(
            lazy.neighbor_builds() < eager.neighbor_builds(),
            "{} rebuilds against {}",
            lazy.neighbor_builds(),
            eager.neighbor_builds()
        );
        assert!(
            checked_contacts > 50_000 && changes > 250 && close > 20,
            "too few contacts ({checked_contacts}) or changes ({changes}, {close} close; clumps {clumps})"
        );
    }
}

/// Each sphere's own half skin, sized by its speed at the build, never lets a contact go
/// unlisted between rebuilds: a loose gas of 216 spheres (0.7 and 2.5 mm) without gravity in a
/// periodic box, most at 0.05 m/s and two in five at 3 m/s, stepped 800 steps of 5 us (some
/// 2,700 touching pair-steps); at every step every pair closer than r_i + r_j (minimum image,
/// brute force) is in the list. And the fast ones set the rebuilds less than a skin shared by
/// all would: a shared half skin of 0.25 mm is crossed at 3 m/s in 17 steps (47 rebuilds in
/// 800 steps); with their own (up to the 0.5 mm skin) in 33, less where collisions speed up
/// the slow ones (27 rebuilds).
#[test]
fn own_skins_never_miss_a_contact_between_rebuilds() {
    let mut rng = Rng(7);
    let (lx, ly) = (0.03, 0.03);
    let mut w = gas_box(lx, ly, 5e-6, 0.5e-3);
    let mut ps = Vec::new();
    // on a lattice of 5 mm (no overlap at the start), jittered by up to 0.5 mm
    for id in 0..216u64 {
        let (i, j, k) = (id % 6, (id / 6) % 6, id / 36);
        let r = if id % 5 == 0 { 2.5e-3 } else { 0.7e-3 };
        let jitter = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 1e-3;
        let x = DVec3::new(0.0025 + 0.005 * i as f64, 0.0025 + 0.005 * j as f64, 0.003 + 0.005 * k as f64) + jitter;
        let dir = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5).normalize();
        let speed = if id % 5 == 3 || id % 5 == 1 { 3.0 } else { 0.05 };
        let mut p = ParticleInit::at_rest(id + 1, x, r, 0);
        p.velocity = dir * speed;
        ps.push(p);
    }
    w.add_particles(&ps);
    run_listing_every_contact(&mut w, 800, 35);
}

/// The same for bodies: a body's spheres take their own half skins from their speed at the
/// build (the body's velocity and the turning's), and no contact goes unlisted. A loose gas of
/// 125 clumps (three spheres of 0.7 mm on arms of 1 mm) without gravity in a periodic box, most
/// at 0.05 m/s, two in five at 3 m/s and turning at 1,000 rad/s (1 m/s more at the arm's end),
/// 800 steps of 5 us (780 touching pair-steps); at every step every touching sphere pair of two
/// bodies is listed. A shared half skin of 0.25 mm is crossed at 3 to 4 m/s in 12 to 17 steps
/// (62 rebuilds in 800 steps when bodies kept it); with their own, sized for 60 steps up to the
/// 0.5 mm skin, in 25 to 33 (32 rebuilds).
#[test]
fn bodies_own_skins_never_miss_a_contact_between_rebuilds() {
    let mut rng = Rng(13);
    let (lx, ly) = (0.03, 0.03);
    let mut w = gas_box(lx, ly, 5e-6, 0.5e-3);
    let (r, arm) = (0.7e-3, 1.0e-3);
    let mass = 3.0 * sphere_mass(r, RHO);
    for id in 0..125u64 {
        // on a lattice of 6 mm (bounding spheres of 3.4 mm: no overlap at the start)
        let (i, j, k) = (id % 5, (id / 5) % 5, id / 25);
        let jitter = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 1e-3;
        let x = DVec3::new(0.003 + 0.006 * i as f64, 0.003 + 0.006 * j as f64, 0.003 + 0.006 * k as f64) + jitter;
        let dir = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5).normalize();
        let fast = id % 5 == 3 || id % 5 == 1;
        let axis = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5).normalize();
        w.add_body(BodyInit {
            id: id + 1,
            position: x,
            velocity: dir * if fast { 3.0 } else { 0.05 },
            omega: if fast { axis * 1000.0 } else { DVec3::ZERO },
            orientation: DQuat::from_axis_angle(axis, 6.0 * rng.next()),
            mass,
            inertia: DVec3::splat(mass * (2.0 / 3.0 * arm * arm + 0.4 * r * r)),
            spheres: (0..3)
                .map(|s| {
                    let a = std::f64::consts::TAU * s as f64 / 3.0;
                    (DVec3::new(a.cos(), a.sin(), 0.0) * arm, r)
                })
                .collect(),
            material: 0,
        });
    }
    run_listing_every_contact(&mut w, 800, 40);
}

/// Runs `steps` steps asserting at each that every contact is listed (more than 100 touching
/// pair-steps in all) and that they took at most `max_builds` neighbour builds.
fn run_listing_every_contact(w: &mut World, steps: u64, max_builds: u64) {
    let mut touching_seen = 0;
    for _ in 0..steps {
        w.step();
        touching_seen += assert_touching_pairs_listed(w);
    }
    assert!(touching_seen > 100, "too few contacts to test: {touching_seen}");
    let builds = w.neighbor_builds();
    assert!(builds <= max_builds, "{builds} builds in {steps} steps");
}

/// Asserts that every pair of touching spheres (minimum image, brute force), other than two of
/// one body, is in the world's pair list; returns how many there are.
fn assert_touching_pairs_listed(w: &World) -> usize {
    let (p, per) = (w.particles(), w.config().periodic);
    let body = p.body_indices();
    let listed: std::collections::HashSet<(u64, u64)> = w.listed_pair_ids().into_iter().collect();
    let mut touching = 0;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            if body[i] != NO_BODY && body[i] == body[j] {
                continue;
            }
            let d = per.min_image(p.positions()[i] - p.positions()[j]);
            if d.length() < p.radii()[i] + p.radii()[j] {
                let (a, b) = (p.ids()[i].min(p.ids()[j]), p.ids()[i].max(p.ids()[j]));
                assert!(listed.contains(&(a, b)), "step {}: touching pair {a}, {b} not listed", w.step_count());
                touching += 1;
            }
        }
    }
    touching
}

/// A world without gravity in a box periodic along x (length `lx`) and y (`ly`), time step `dt`,
/// skin `skin`, of the study's rock (restitution 0.3, friction 0.5, no rolling friction).
fn gas_box(lx: f64, ly: f64, dt: f64, skin: f64) -> World {
    let mut c = cfg(dt, DVec3::ZERO);
    c.periodic = Periodicity { x: Some((0.0, lx)), y: Some((0.0, ly)) };
    c.skin = skin;
    World::new(c, table1(material(E_STUDY, NU_STUDY, RHO), 0.3, 0.5, 0.0))
}
