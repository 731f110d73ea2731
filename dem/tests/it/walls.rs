//! Wall geometry plumbing: custom geometries, several contacts per sphere, histories of wall
//! contacts across rebuilds and topology changes.

use crate::common::*;
use dem::*;

/// A user geometry that is just a plane (to compare with the built-in one).
struct MyPlane(Plane);

impl WallGeometry for MyPlane {
    fn contacts(&self, centre: DVec3, radius: f64, out: &mut Vec<WallContact>) {
        self.0.contacts(centre, radius, out);
    }
}

fn rolling_sphere(shape: WallShape) -> Vec<u64> {
    let m = material(E_STUDY, NU_STUDY, RHO);
    let mut c = cfg(5e-6, DVec3::new(1.0, 0.5, -9.81));
    c.model.rolling = RollingModel::Epsd2;
    let mut w = World::new(c, table_wall(m, m, 0.3, 0.5, 0.01));
    w.add_wall(Wall::new(shape, 1).with_motion(Motion::wiggle(DVec3::Z, 0.001, 25.0)));
    w.add_particle(ParticleInit {
        id: 1,
        position: DVec3::new(0.0, 0.0, 1.39e-3),
        velocity: DVec3::new(0.3, 0.0, 0.0),
        omega: DVec3::new(0.0, 0.0, 20.0),
        radius: 1.4e-3,
        material: 0,
    });
    w.run(20_000);
    let p = w.particles();
    [p.positions()[0], p.velocities()[0], p.omegas()[0]].iter().flat_map(|v| v.to_array()).map(f64::to_bits).collect()
}

/// A geometry plugged in through the trait gives the same bits as the built-in plane (moving,
/// friction, EPSD2 rolling history): the trait path and the inline fast path agree.
#[test]
fn custom_wall_geometry_matches_builtin_plane() {
    let a = rolling_sphere(WallShape::Plane(Plane::floor(0.0)));
    let b = rolling_sphere(WallShape::Custom(Box::new(MyPlane(Plane::floor(0.0)))));
    assert_eq!(a, b);
}

/// A rotation-locked sphere pushed by gravity into the edge between two faces of a box and
/// along it (g = (0.2, −1, −1) g/|..|, μ = 0.5): two sticking contacts whose tangential springs
/// hold it. Adding and removing another particle (list invalidation, rebuild, compaction, history
/// redistribution) must not lose those springs: the sphere stays at rest (< 1e-9 m/s). A lost
/// history would let it slip until the springs are re-stretched (~1e-4 m/s).
#[test]
fn wall_contact_histories_survive_rebuild_and_removal() {
    let m = material(E_STUDY, NU_STUDY, RHO);
    let g = DVec3::new(0.2, -1.0, -1.0).normalize() * 9.81;
    let mut w = World::new(cfg(5e-6, g), table_wall(m, m, 0.3, 0.5, 0.0));
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(-1.0)), 1)); // far away: a second wall
    w.add_wall(Wall::new(WallShape::Box(AaBox::new(DVec3::ZERO, DVec3::splat(0.05))), 1));
    let r = 1.4e-3;
    w.add_particle(ParticleInit::at_rest(7, DVec3::new(0.02, r, r), r, 0));
    w.lock_rotation(0);
    w.run(60_000);
    let contacts = w.wall_contacts();
    assert_eq!(contacts.len(), 2, "{contacts:?}");
    assert!(contacts.iter().all(|c| c.wall == 1 && c.shear != DVec3::ZERO));
    let v0 = w.particles().velocities()[0].length();
    assert!(v0 < 1e-9, "not at rest: {v0}");
    w.add_particle(ParticleInit::at_rest(3, DVec3::new(0.04, 0.04, 0.04), r, 0));
    w.run(10);
    w.remove_ids(&[3]);
    let mut vmax = 0.0f64;
    for _ in 0..2000 {
        w.step();
        vmax = vmax.max(w.particles().velocities()[0].length());
    }
    assert!(vmax < 1e-9, "slipped after the rebuild: {vmax} m/s");
    assert_eq!(w.wall_contacts().len(), 2);
}

/// A floor as user geometry that says which spheres it may touch: `reach` is how far above
/// the floor (beyond the margin) it still says yes (0: exactly as far as it can touch; below
/// 0: it hides contacts, a wrong geometry).
struct TellingFloor {
    plane: Plane,
    reach: Option<f64>,
}

impl WallGeometry for TellingFloor {
    fn contacts(&self, centre: DVec3, radius: f64, out: &mut Vec<WallContact>) {
        self.plane.contacts(centre, radius, out);
    }
    fn may_touch(&self, centre: DVec3, radius: f64, margin: f64) -> bool {
        self.reach.is_none_or(|reach| centre.z < radius + margin + reach)
    }
}

/// A vibrating bed of 48 spheres on the floor, with particles added at step 2,000 and some
/// removed at 3,000 (the flags follow additions and removals between rebuilds), 6,000 steps:
/// the bits of every particle's state at the end.
fn bed_on(reach: Option<f64>) -> Vec<u64> {
    let m = material(E_STUDY, NU_STUDY, RHO);
    let mut c = cfg(5e-6, DVec3::new(0.0, 0.0, -9.81));
    c.skin = 0.3e-3;
    let mut w = World::new(c, table_wall(m, m, 0.3, 0.5, 0.0));
    let floor = TellingFloor { plane: Plane::floor(0.0), reach };
    w.add_wall(Wall::new(WallShape::Custom(Box::new(floor)), 1).with_motion(Motion::wiggle(DVec3::Z, 3e-4, 25.0)));
    let sphere = |id: u64, x: DVec3| ParticleInit {
        id,
        position: x,
        velocity: DVec3::new(0.01 * (id % 5) as f64, 0.0, -0.05),
        omega: DVec3::ZERO,
        radius: 1.5e-3 + 1e-5 * (id % 7) as f64,
        material: 0,
    };
    for k in 0..3 {
        for j in 0..4 {
            for i in 0..4 {
                let id = 1 + i + 4 * j + 16 * k;
                w.add_particle(sphere(
                    id,
                    DVec3::new(3.5e-3 * i as f64, 3.5e-3 * j as f64, 1.6e-3 + 3.4e-3 * k as f64),
                ));
            }
        }
    }
    w.run(2000);
    for i in 0..4 {
        w.add_particle(sphere(100 + i, DVec3::new(3.5e-3 * i as f64, 1.75e-3, 0.015)));
    }
    w.run(1000);
    w.remove_ids(&[3, 20, 101]);
    w.run(3000);
    let p = w.particles();
    p.ids()
        .iter()
        .copied()
        .chain(p.positions().iter().chain(p.velocities()).flat_map(|v| v.to_array().map(f64::to_bits)))
        .collect()
}

/// `may_touch` only saves work: a floor that tells the wall pass which spheres it may touch
/// gives the same bits as one that does not (the default, every sphere tested); one that
/// hides its contacts (a wrong geometry) changes them, so the flags are in use.
#[test]
fn may_touch_skips_work_not_contacts() {
    let tested_always = bed_on(None);
    assert_eq!(bed_on(Some(0.0)), tested_always);
    assert_eq!(bed_on(Some(0.01)), tested_always);
    assert_ne!(bed_on(Some(-1e-3)), tested_always, "hiding contacts changed nothing: the flags are not used");
}
