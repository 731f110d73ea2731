//! Promise: a run resumed from `save_state` / `restore_state` equals the uninterrupted run,
//! bit for bit, whatever step it was saved at and on any number of threads; a bad buffer is
//! an error, never a panic.

use crate::common::*;
use crate::neighbor::Rng;
use dem::*;

/// A corner ramp as user geometry (a plane through (lx, 0, 0) leaning over the bed).
struct Ramp(Plane);

impl WallGeometry for Ramp {
    fn contacts(&self, centre: DVec3, radius: f64, out: &mut Vec<WallContact>) {
        self.0.contacts(centre, radius, out);
    }
}

/// A bed of `nx × ny × layers` spheres (radii 1.5–2 mm on a 3.8 mm lattice, small random
/// velocities and spins, ids not in index order) between the x faces of a box, periodic in y,
/// on a floor vibrating at 0.75 g, with a custom ramp at the +x end (the first `walls` of
/// floor, box, ramp); friction and rolling resistance on. It packs down in about 8,000 steps;
/// the small skin makes rebuilds come every few hundred steps.
fn bed(nx: usize, ny: usize, layers: usize, rolling: RollingModel, walls: usize) -> World {
    bed_skin(nx, ny, layers, rolling, walls, 0.4e-3)
}

fn bed_skin(nx: usize, ny: usize, layers: usize, rolling: RollingModel, walls: usize, skin: f64) -> World {
    let s = 3.8e-3;
    let (lx, ly) = (nx as f64 * s, ny as f64 * s);
    let rock = material(E_STUDY, NU_STUDY, RHO);
    let steel = material(2e11, 0.3, 7800.0);
    let mut mats = MaterialTable::new(vec![rock, steel]);
    let it = Interaction { restitution: 0.3, friction: 0.5, rolling_friction: 0.02 };
    mats.set_interaction(0, 0, it);
    mats.set_interaction(0, 1, it);
    let mut c = cfg(5e-6, DVec3::new(0.0, 0.0, -9.81));
    c.periodic = Periodicity { x: None, y: Some((0.0, ly)) };
    c.model.rolling = rolling;
    c.skin = skin;
    let mut w = World::new(c, mats);
    w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1).with_motion(Motion::wiggle(DVec3::Z, 3e-4, 25.0)));
    if walls > 1 {
        w.add_wall(Wall::new(WallShape::Box(AaBox::new(DVec3::new(0.0, -1.0, -1.0), DVec3::new(lx, 1.0, 1.0))), 1));
    }
    if walls > 2 {
        let ramp = Plane::new(DVec3::new(lx, 0.0, 0.0), DVec3::new(-1.0, 0.0, 1.0));
        w.add_wall(Wall::new(WallShape::Custom(Box::new(Ramp(ramp))), 1));
    }
    let mut rng = Rng(11);
    let mut id = 0u64;
    for k in 0..layers {
        for j in 0..ny {
            for i in 0..nx {
                id += 1;
                let x = DVec3::new((i as f64 + 0.5) * s, (j as f64 + 0.5) * s, 2.4e-3 + k as f64 * s);
                let v = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 0.05;
                let om = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 50.0;
                let r = 1.5e-3 + 0.5e-3 * rng.next();
                w.add_particle(ParticleInit {
                    id: 1_000_000 - 7 * id,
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

/// The small bed: 10 × 6 × 6 = 360 spheres, all three walls.
fn small(rolling: RollingModel) -> World {
    bed(10, 6, 6, rolling, 3)
}

/// Settling steps before the save: the small bed is then packed (checked where used).
const SETTLE: u64 = 8000;

/// A world built like [`small`], without particles (the usual target of a restore).
fn empty(rolling: RollingModel) -> World {
    bed(10, 6, 0, rolling, 3)
}

/// Ids, then the bits of every position, velocity, angular velocity, force and torque.
fn state_bits(w: &World) -> Vec<u64> {
    let p = w.particles();
    let mut b: Vec<u64> = p.ids().to_vec();
    for v in p.positions().iter().chain(p.velocities()).chain(p.omegas()).chain(p.forces()).chain(p.torques()) {
        b.extend(v.to_array().map(f64::to_bits));
    }
    b
}

/// The two worlds are in the same state, bit for bit (particles, clock, list, walls: the
/// snapshots of both are equal byte for byte).
fn assert_same(a: &World, b: &World, what: &str) {
    assert_eq!(a.step_count(), b.step_count(), "{what}: step counts");
    assert_eq!(a.time().to_bits(), b.time().to_bits(), "{what}: times");
    let (sa, sb) = (state_bits(a), state_bits(b));
    assert_eq!(sa.len(), sb.len(), "{what}: particle counts");
    if let Some(k) = (0..sa.len()).find(|&k| sa[k] != sb[k]) {
        panic!("{what}: particle states differ (first at word {k} of {})", sa.len());
    }
    assert_eq!(a.neighbor_builds(), b.neighbor_builds(), "{what}: neighbour builds");
    assert!(a.wall_contacts() == b.wall_contacts(), "{what}: wall contact histories differ");
    assert!(a.save_state() == b.save_state(), "{what}: snapshots differ");
}

/// Step until a step rebuilds the list (`rebuild = true`) or until a step does not.
fn step_until(w: &mut World, rebuild: bool) {
    loop {
        let b = w.neighbor_builds();
        w.step();
        if (w.neighbor_builds() != b) == rebuild {
            return;
        }
    }
}

/// Run both worlds `m` steps, comparing every 500 steps; returns the rebuilds in between.
fn run_both(a: &mut World, b: &mut World, m: u64, what: &str) -> u64 {
    let builds = a.neighbor_builds();
    let mut done = 0;
    while done < m {
        let k = 500.min(m - done);
        a.run(k);
        b.run(k);
        done += k;
        assert_same(a, b, &format!("{what}, {done} steps after the restore"));
    }
    a.neighbor_builds() - builds
}

#[test]
fn resume_between_rebuilds_bit_identical() {
    for rolling in [RollingModel::Epsd2, RollingModel::Cdt] {
        let mut a = small(rolling);
        a.run(SETTLE);
        step_until(&mut a, false);
        step_until(&mut a, false); // two steps since the last rebuild at least
        let st = a.contact_stats();
        assert!(st.pair_contacts > 250 && st.wall_contacts > 20, "{rolling:?}: bed not packed at the save: {st:?}");
        let snap = a.save_state();
        let mut b = empty(rolling);
        b.restore_state(&snap).unwrap();
        assert!(b.save_state() == snap, "{rolling:?}: a restored world re-serialises to other bytes");
        assert_same(&a, &b, "right after the restore");
        let rebuilds = run_both(&mut a, &mut b, 3000, &format!("{rolling:?}"));
        assert!(rebuilds >= 3, "{rolling:?}: only {rebuilds} rebuilds after the restore");
    }
}

#[test]
fn resume_right_after_rebuild_bit_identical() {
    let mut a = small(RollingModel::Epsd2);
    a.run(SETTLE);
    step_until(&mut a, true);
    let snap = a.save_state();
    // the restoring world holds particles and has stepped: all of it is replaced
    let mut b = small(RollingModel::Epsd2);
    b.run(50);
    b.restore_state(&snap).unwrap();
    let rebuilds = run_both(&mut a, &mut b, 3000, "saved right after a rebuild");
    assert!(rebuilds >= 3, "only {rebuilds} rebuilds after the restore");
}

/// Removals and additions after the restore, the same in both worlds; and a save taken while
/// the list is stale after a move (histories in transit to the next build).
#[test]
fn resume_then_remove_and_add_bit_identical() {
    let mut a = small(RollingModel::Epsd2);
    a.run(SETTLE);
    step_until(&mut a, false);
    let mut b = empty(RollingModel::Epsd2);
    b.restore_state(&a.save_state()).unwrap();
    let edit = |w: &mut World| {
        let ids: Vec<u64> = w.particles().ids().iter().copied().filter(|id| id % 5 == 0).collect();
        assert!(w.remove_ids(&ids) > 30);
        for k in 0..20u64 {
            let x = DVec3::new(3e-3 + 1.7e-3 * k as f64, 2e-3 + 1e-3 * (k % 3) as f64, 0.03 + 1e-3 * (k % 2) as f64);
            w.add_particle(ParticleInit {
                id: 2_000_000 + k,
                position: x,
                velocity: DVec3::new(0.0, 0.0, -0.5),
                omega: DVec3::ZERO,
                radius: 1.5e-3,
                material: 0,
            });
        }
    };
    edit(&mut a);
    edit(&mut b);
    run_both(&mut a, &mut b, 1500, "removed and added after the restore");
    let limits = GuardLimits { max_overlap_fraction: 0.5, max_speed: 50.0 };
    assert_eq!(a.check(&limits), b.check(&limits));

    // saved between a removal and the next step: the list is kept, without the removed pairs
    let ids: Vec<u64> = a.particles().ids().iter().copied().filter(|id| id % 3 == 0).collect();
    a.remove_ids(&ids);
    assert!(!a.listed_pair_ids().is_empty(), "a removal keeps the list");
    let mut c = small(RollingModel::Epsd2);
    c.restore_state(&a.save_state()).unwrap();
    run_both(&mut a, &mut c, 500, "saved after a removal");

    // saved between a move and the next step: the list is stale
    let x = a.particles().positions()[0];
    a.set_position(0, x + DVec3::new(0.0, 0.0, 1e-4));
    assert!(a.listed_pair_ids().is_empty(), "list should be stale after a move");
    let mut d = small(RollingModel::Epsd2);
    d.restore_state(&a.save_state()).unwrap();
    let rebuilds = run_both(&mut a, &mut d, 1500, "saved with a stale list");
    assert!(rebuilds >= 2, "only {rebuilds} rebuilds");
}

/// A snapshot of a 1-thread run, restored on a 2-thread pool, continues to the same bits as the
/// 1-thread run (large enough for the parallel pair phases and particle passes to run).
#[test]
fn resume_on_two_threads_from_one_thread_snapshot() {
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let m = 1000;
    let (snap, end, pairs, n, rebuilds) = one.install(|| {
        let mut a = bed_skin(30, 30, 8, RollingModel::Epsd2, 3, 1e-3);
        a.run(300);
        step_until(&mut a, false);
        let snap = a.save_state();
        let (pairs, b0) = (a.listed_pairs(), a.neighbor_builds());
        a.run(m);
        (snap, a.save_state(), pairs.min(a.listed_pairs()), a.particles().len(), a.neighbor_builds() - b0)
    });
    assert!(pairs > 16_384 && n > 4096, "bed too small for the parallel paths: {pairs} pairs, {n} particles");
    assert!(rebuilds >= 3, "only {rebuilds} rebuilds after the save");
    let resumed = two.install(|| {
        assert_eq!(rayon::current_num_threads(), 2);
        let mut b = bed_skin(30, 30, 0, RollingModel::Epsd2, 3, 1e-3);
        b.restore_state(&snap).unwrap();
        b.run(m);
        b.save_state()
    });
    assert!(resumed == end, "2 threads from a 1-thread snapshot differ from the 1-thread run");
}

#[test]
fn restore_rejects_truncated_corrupt_and_foreign_buffers() {
    let mut a = small(RollingModel::Epsd2);
    a.run(100);
    let snap = a.save_state();
    let mut b = empty(RollingModel::Epsd2);
    let unchanged = b.save_state();

    for len in [0, 3, 8, 11, 12, 60, snap.len() / 3, snap.len() / 2, snap.len() - 1] {
        let e = b.restore_state(&snap[..len]).unwrap_err();
        assert!(matches!(e, SnapshotError::Truncated { .. }), "{len} bytes: {e}");
    }
    let mut v = snap.clone();
    v[8..12].copy_from_slice(&(SNAPSHOT_VERSION + 1).to_le_bytes());
    let e = b.restore_state(&v).unwrap_err();
    assert_eq!(e, SnapshotError::Version { found: SNAPSHOT_VERSION + 1, supported: SNAPSHOT_VERSION });
    assert!(e.to_string().contains("version"), "{e}");
    let mut v = snap.clone();
    v[0] ^= 0xff;
    assert_eq!(b.restore_state(&v), Err(SnapshotError::NotASnapshot));
    let mut v = snap.clone();
    v.push(0);
    assert!(matches!(b.restore_state(&v), Err(SnapshotError::Corrupt { .. })));
    assert!(b.save_state() == unchanged, "a failed restore changed the world");

    // built differently: fewer walls, another dt, another wall shape
    let e = bed(10, 6, 0, RollingModel::Epsd2, 2).restore_state(&snap).unwrap_err();
    assert!(matches!(&e, SnapshotError::Mismatch { what, .. } if what.contains("walls")), "{e}");
    assert!(e.to_string().contains("number of walls is 3 in the snapshot, 2 in the world"), "{e}");
    let mut c = *a.config();
    c.dt = 4e-6;
    let mut w = World::new(c, a.materials().clone());
    for _ in 0..3 {
        w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
    }
    let e = w.restore_state(&snap).unwrap_err();
    assert!(matches!(&e, SnapshotError::Mismatch { what, .. } if what == "dt"), "{e}");
    let mut w = World::new(*a.config(), a.materials().clone());
    for _ in 0..3 {
        w.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 1));
    }
    let e = w.restore_state(&snap).unwrap_err();
    assert!(matches!(&e, SnapshotError::Mismatch { what, .. } if what.contains("wall 1")), "{e}");
}

/// Every byte of a snapshot altered in turn: restore returns `Err` or a world that can be
/// queried and stepped (as far as its, possibly garbage, floats stay sane) without a panic.
#[test]
fn restore_of_corrupted_bytes_never_panics() {
    let mut a = bed(4, 3, 3, RollingModel::Epsd2, 3);
    a.run(300);
    let snap = a.save_state();
    assert!(a.listed_pairs() > 20 && !a.wall_contacts().is_empty());
    let limits = GuardLimits { max_overlap_fraction: 0.5, max_speed: 20.0 };
    let sane = |w: &World| {
        let p = w.particles();
        w.check(&limits).is_ok()
            && p.positions().iter().all(|x| x.abs().max_element() < 1.0)
            && p.radii().iter().all(|&r| r > 1e-4 && r < 1e-2)
            && p.inv_masses().iter().chain(p.inv_inertias()).all(|&m| m.is_finite() && m >= 0.0 && m < 1e12)
    };
    let mut w = bed(4, 3, 0, RollingModel::Epsd2, 3);
    let (mut ok, mut err) = (0, 0);
    for i in 0..snap.len() {
        for mask in [0x01u8, 0x80, 0xff] {
            let mut v = snap.clone();
            v[i] ^= mask;
            match w.restore_state(&v) {
                Err(_) => err += 1,
                Ok(()) => {
                    ok += 1;
                    let _ = (w.contact_stats(), w.listed_pair_ids(), w.wall_contacts(), w.kinetic_energy());
                    for _ in 0..5 {
                        if !sane(&w) {
                            break;
                        }
                        w.step();
                    }
                }
            }
        }
    }
    assert!(ok > 0 && err > 0, "{ok} restored, {err} rejected");
}

/// A world of rigid bodies (their state, member lists, the sub-spheres' body column) resumes
/// to the same bits: saved between rebuilds into a world without particles, stepped on, then
/// a body removed in both (its id removes all its sub-spheres) and stepped on again.
#[test]
fn resume_clump_bed_bit_identical() {
    let mut a = crate::clumps::clump_bed(5, 5, 2);
    a.run(12_000);
    step_until(&mut a, false);
    let st = a.contact_stats();
    assert!(st.pair_contacts > 5 && st.wall_contacts > 15, "clump bed not in contact: {st:?}");
    let snap = a.save_state();
    let mut b = crate::clumps::clump_bed(5, 5, 0);
    b.restore_state(&snap).unwrap();
    assert!(b.save_state() == snap, "a restored clump world re-serialises to other bytes");
    assert_same(&a, &b, "clumps, right after the restore");
    let rebuilds = run_both(&mut a, &mut b, 2000, "clumps");
    assert!(rebuilds >= 2, "only {rebuilds} rebuilds after the restore");
    let (id, nb, np) = (a.bodies().ids()[3], a.bodies().len(), a.particles().len());
    let k = a.bodies().members(3).len();
    assert_eq!(a.remove_ids(&[id]), k);
    assert_eq!(b.remove_ids(&[id]), k);
    assert_eq!((a.bodies().len(), a.particles().len()), (nb - 1, np - k));
    assert!(a.particles().index_of(id).is_none() && a.bodies().index_of(id).is_none());
    run_both(&mut a, &mut b, 1000, "clumps, a body removed");
}

/// Every byte of a clump world's snapshot altered in turn: `Err` or a world that steps
/// without a panic (member lists and body indices are checked on restore).
#[test]
fn restore_of_corrupted_clump_bytes_never_panics() {
    let mut a = crate::clumps::clump_bed(2, 2, 1);
    a.run(300);
    let snap = a.save_state();
    assert!(a.bodies().len() >= 3);
    let limits = GuardLimits { max_overlap_fraction: 0.5, max_speed: 20.0 };
    let mut w = crate::clumps::clump_bed(2, 2, 0);
    let (mut ok, mut err) = (0, 0);
    for i in 0..snap.len() {
        for mask in [0x01u8, 0x80, 0xff] {
            let mut v = snap.clone();
            v[i] ^= mask;
            match w.restore_state(&v) {
                Err(_) => err += 1,
                Ok(()) => {
                    ok += 1;
                    let _ = (w.contact_stats(), w.wall_contacts(), w.kinetic_energy());
                    for _ in 0..5 {
                        let p = w.particles();
                        let sane = w.check(&limits).is_ok()
                            && p.positions().iter().all(|x| x.abs().max_element() < 1.0)
                            && p.radii().iter().all(|&r| r > 1e-4 && r < 1e-2)
                            && w.bodies().masses().iter().all(|&m| m > 1e-7 && m < 1.0);
                        if !sane {
                            break;
                        }
                        w.step();
                    }
                }
            }
        }
    }
    assert!(ok > 0 && err > 0, "{ok} restored, {err} rejected");
}
