//! The feeder: particles of each size class created in the feed box at the scene's mass rate.
//!
//! Exact in mass over time: class k has fed floor(r_k min(t, t_stop)) particles by time t,
//! r_k = rate * fraction_k / m_k, so its fed mass differs from the scheduled rate * fraction_k *
//! t by less than one particle, as long as the box has room. Positions are drawn uniformly in
//! the box (shrunk by the radius, so a particle starts inside it) from a ChaCha8 stream seeded
//! by the scene's seed; a position overlapping a particle already there is drawn again, up to
//! [`MAX_TRIES`] times; a particle that cannot be placed waits for the next step (the feeder is
//! then behind schedule, which [`Feeder::lag`] reports).

use glam::{DQuat, DVec3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::checkpoint::codec::{DecodeError, Decoder, Encoder};
use crate::scene::model::Feed;

/// Positions tried for one particle in one step before it waits for the next step.
pub const MAX_TRIES: usize = 40;
/// The ChaCha stream of the feeder (other random streams of a run use other numbers).
pub const FEED_STREAM: u64 = 1;

/// A particle the feeder creates, in the deck frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewParticle {
    pub id: u64,
    pub class: u16,
    /// For a clump: the index of its template in the class's `clumps`.
    pub clump: Option<u16>,
    /// For a clump: its orientation (principal axes to the world), uniformly random; identity
    /// for a sphere (no draw: sphere scenes keep their random stream).
    pub orientation: DQuat,
    pub position_m: DVec3,
    pub velocity_m_s: DVec3,
    pub radius_m: f64,
    pub mass_kg: f64,
}

/// One stream of the feed: a sphere class, or one template of a clump class (each template has
/// its share of the class's mass, so each is fed exactly in mass like a class).
#[derive(Debug, Clone)]
struct Class {
    class: u16,
    clump: Option<u16>,
    per_s: f64,
    radius_m: f64,
    mass_kg: f64,
}

#[derive(Debug, Clone)]
pub struct Feeder {
    classes: Vec<Class>,
    fed: Vec<u64>,
    box_min: DVec3,
    box_max: DVec3,
    velocity: DVec3,
    stop_s: f64,
    next_id: u64,
    rng: ChaCha8Rng,
}

/// The feed streams in class order; a clump class has one per template, in template order.
fn streams(feed: &Feed) -> Vec<Class> {
    let mut out = Vec::new();
    for (k, c) in feed.classes.iter().enumerate() {
        if c.clumps.is_empty() {
            out.push(Class {
                class: k as u16,
                clump: None,
                per_s: c.particles_per_s,
                radius_m: c.radius_m,
                mass_kg: c.particle_mass_kg,
            });
        }
        for (t, clump) in c.clumps.iter().enumerate() {
            out.push(Class {
                class: k as u16,
                clump: Some(t as u16),
                per_s: clump.particles_per_s,
                radius_m: clump.bounding_radius_m,
                mass_kg: clump.mass_kg,
            });
        }
    }
    out
}

impl Feeder {
    /// A feeder for `feed`; ids start at `first_id`.
    pub fn new(feed: &Feed, seed: u64, first_id: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(FEED_STREAM);
        Feeder {
            classes: streams(feed),
            fed: vec![0; streams(feed).len()],
            box_min: DVec3::from(feed.box_min_m),
            box_max: DVec3::from(feed.box_max_m),
            velocity: DVec3::from(feed.initial_velocity_m_s),
            stop_s: feed.stop_s,
            next_id: first_id,
            rng,
        }
    }

    /// Particles of stream `class` scheduled by time `t`.
    pub fn scheduled(&self, class: usize, t: f64) -> u64 {
        (self.classes[class].per_s * t.min(self.stop_s).max(0.0)).floor() as u64
    }

    /// Particles fed so far, per class.
    pub fn fed(&self) -> &[u64] {
        &self.fed
    }

    /// Largest number of particles of one class that the feeder is behind schedule at `t`.
    pub fn lag(&self, t: f64) -> u64 {
        (0..self.classes.len()).map(|k| self.scheduled(k, t).saturating_sub(self.fed[k])).max().unwrap_or(0)
    }

    /// Creates the particles due at time `t`, class by class in class order.
    /// `occupied(candidate, created)` tells whether the candidate (a clump with its orientation,
    /// drawn before its positions) would overlap a particle already there; `created` are those
    /// made earlier in this call.
    ///
    /// With `since = Some(t_prev)`, only a class that has a particle newly due after `t_prev`
    /// tries (then all it owes): a class behind schedule because the box had no room waits for
    /// a call with `None`, which the screen makes when it inserts a batch, the box having changed
    /// by then. Retrying every step against a box that has barely moved cost the clump pilot a
    /// tenth of its time; a scene whose box always has room feeds the same either way.
    pub fn feed(
        &mut self,
        t: f64,
        since: Option<f64>,
        mut occupied: impl FnMut(&NewParticle, &[NewParticle]) -> bool,
    ) -> Vec<NewParticle> {
        let mut created = Vec::new();
        for k in 0..self.classes.len() {
            if since.is_some_and(|t_prev| self.scheduled(k, t) == self.scheduled(k, t_prev)) {
                continue;
            }
            let due = self.scheduled(k, t).saturating_sub(self.fed[k]);
            for _ in 0..due {
                let orientation =
                    if self.classes[k].clump.is_some() { self.random_rotation() } else { DQuat::IDENTITY };
                let class = &self.classes[k];
                let candidate = NewParticle {
                    id: self.next_id,
                    class: class.class,
                    clump: class.clump,
                    orientation,
                    position_m: DVec3::ZERO,
                    velocity_m_s: self.velocity,
                    radius_m: class.radius_m,
                    mass_kg: class.mass_kg,
                };
                let Some(particle) = self.draw_position(k, candidate, |c| occupied(c, &created)) else { break };
                created.push(particle);
                self.next_id += 1;
                self.fed[k] += 1;
            }
        }
        created
    }

    /// Scheduled and fed counts of every stream at `t` (class, template, scheduled, fed): a
    /// stream behind schedule found no room in the box.
    pub fn streams_at(&self, t: f64) -> Vec<(u16, Option<u16>, u64, u64)> {
        (0..self.classes.len())
            .map(|k| (self.classes[k].class, self.classes[k].clump, self.scheduled(k, t), self.fed[k]))
            .collect()
    }

    /// The feeder's state for a checkpoint: what it has fed and where its random stream is (the
    /// rest comes from the scene).
    pub fn save(&self, e: &mut Encoder) {
        e.len(self.fed.len());
        for &n in &self.fed {
            e.u64(n);
        }
        e.u64(self.next_id);
        e.u128(self.rng.get_word_pos());
    }

    /// Restores what [`Feeder::save`] wrote into a feeder made from the same scene.
    pub fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        let n = d.len(8)?;
        if n != self.fed.len() {
            return Err(DecodeError(format!(
                "the checkpoint's feeder has {n} size classes, the scene {}",
                self.fed.len()
            )));
        }
        for k in 0..n {
            self.fed[k] = d.u64()?;
        }
        self.next_id = d.u64()?;
        self.rng.set_word_pos(d.u128()?);
        Ok(())
    }

    /// A rotation uniform over SO(3) (Shoemake's subgroup algorithm, Graphics Gems III).
    fn random_rotation(&mut self) -> DQuat {
        let (u1, u2, u3) = (self.rng.random::<f64>(), self.rng.random::<f64>(), self.rng.random::<f64>());
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let tau = std::f64::consts::TAU;
        DQuat::from_xyzw(a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin(), b * (tau * u3).cos())
            .normalize()
    }

    /// The candidate at up to [`MAX_TRIES`] uniform positions in the box shrunk by its radius;
    /// the first that is not occupied.
    fn draw_position(
        &mut self,
        k: usize,
        mut candidate: NewParticle,
        mut occupied: impl FnMut(&NewParticle) -> bool,
    ) -> Option<NewParticle> {
        let r = self.classes[k].radius_m;
        let lo = self.box_min + DVec3::splat(r);
        let hi = self.box_max - DVec3::splat(r);
        for _ in 0..MAX_TRIES {
            let u = DVec3::new(self.rng.random::<f64>(), self.rng.random::<f64>(), self.rng.random::<f64>());
            candidate.position_m = lo + (hi - lo).max(DVec3::ZERO) * u;
            if !occupied(&candidate) {
                return Some(candidate);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::model::SizeClass;
    use crate::scene::raw::ParticleShape;

    fn feed() -> Feed {
        let class = |size_m: f64, fraction: f64| {
            let radius_m = size_m / 2.0;
            let particle_mass_kg = 2700.0 * 4.0 / 3.0 * std::f64::consts::PI * radius_m.powi(3);
            SizeClass {
                size_m,
                mass_fraction: fraction,
                shape: ParticleShape::Sphere,
                radius_m,
                particle_mass_kg,
                particles_per_s: 1.0 * fraction / particle_mass_kg,
                clumps: Vec::new(),
            }
        };
        Feed {
            material: 0,
            mass_rate_kg_s: 1.0,
            classes: vec![class(0.012, 0.4), class(0.006, 0.6)],
            box_min_m: [0.0, 0.0, 0.02],
            box_max_m: [0.1, 0.1, 0.08],
            initial_velocity_m_s: [0.0, 0.0, -0.5],
            stop_s: 10.0,
        }
    }

    /// With room in the box, the mass fed of each class lags rate x fraction x t by less than
    /// one particle at every step, and ids are unique and consecutive.
    #[test]
    fn feed_is_exact_in_mass_within_one_particle() {
        let f = feed();
        let mut feeder = Feeder::new(&f, 42, 1);
        let dt = 5e-6;
        let mut mass = [0.0f64; 2];
        let mut ids = Vec::new();
        for step in 1..=40_000u64 {
            let t = step as f64 * dt;
            for p in feeder.feed(t, None, |_, _| false) {
                mass[p.class as usize] += p.mass_kg;
                ids.push(p.id);
            }
            for (k, class) in f.classes.iter().enumerate() {
                let target = f.mass_rate_kg_s * class.mass_fraction * t;
                assert!(mass[k] <= target + 1e-12 && target - mass[k] < class.particle_mass_kg, "class {k} at {t}");
            }
        }
        // 0.2 s at 1 kg/s: 0.4 * 0.2 / 2.443e-3 kg = 32.7 -> 32 coarse particles,
        // 0.6 * 0.2 / 3.054e-4 kg = 392.9 -> 392 fine ones
        assert_eq!(feeder.fed(), &[32, 392]);
        assert_eq!(ids, (1..=424).collect::<Vec<_>>());
        assert_eq!(feeder.lag(0.2), 0);
    }

    #[test]
    fn positions_are_inside_the_box_and_deterministic() {
        let f = feed();
        let run = || {
            let mut feeder = Feeder::new(&f, 7, 100);
            feeder.feed(0.05, None, |_, _| false)
        };
        let a = run();
        assert_eq!(a, run());
        for p in &a {
            let lo = DVec3::from(f.box_min_m) + DVec3::splat(p.radius_m);
            let hi = DVec3::from(f.box_max_m) - DVec3::splat(p.radius_m);
            assert!(p.position_m.cmpge(lo).all() && p.position_m.cmple(hi).all(), "{p:?}");
        }
        let other_seed = {
            let mut feeder = Feeder::new(&f, 8, 100);
            feeder.feed(0.05, None, |_, _| false)
        };
        assert_ne!(a[0].position_m, other_seed[0].position_m);
    }

    /// A feeder restored from a save at any moment goes on with the same particles.
    #[test]
    fn a_restored_feeder_continues_the_same_stream() {
        let f = feed();
        let mut a = Feeder::new(&f, 3, 1);
        a.feed(0.05, None, |_, _| false);
        let mut e = Encoder::default();
        a.save(&mut e);
        let mut b = Feeder::new(&f, 3, 1);
        let mut d = Decoder::new(&e.bytes);
        b.restore(&mut d).unwrap();
        d.finish().unwrap();
        let next_a = a.feed(0.1, None, |_, _| false);
        assert!(!next_a.is_empty());
        assert_eq!(next_a, b.feed(0.1, None, |_, _| false));
    }

    #[test]
    fn a_full_box_makes_the_feeder_wait_and_report_its_lag() {
        let f = feed();
        let mut feeder = Feeder::new(&f, 1, 1);
        assert!(feeder.feed(0.01, None, |_, _| true).is_empty());
        // 0.6 * 0.01 / 3.054e-4 = 19.6 -> 19 fine particles are due
        assert_eq!(feeder.lag(0.01), 19);
        assert_eq!(feeder.feed(0.01, None, |_, _| false).len(), 19 + 1);
        assert_eq!(feeder.lag(0.01), 0);
    }

    /// A class the box had no room for waits for a batch call (`since = None`) unless a new
    /// particle of it falls due. Counts by hand: the fine class (0.6 kg/s of 3.054e-4 kg) falls
    /// due every 0.509 ms, the coarse one (0.4 kg/s of 2.443e-3 kg) every 6.11 ms.
    #[test]
    fn a_class_without_room_waits_for_the_next_batch() {
        let f = feed();
        let mut feeder = Feeder::new(&f, 1, 1);
        let mut tries = 0;
        // t = 0.01: 19 fine and 1 coarse due; the box is full: 40 tries for each class
        assert!(
            feeder
                .feed(0.01, Some(0.0), |_, _| {
                    tries += 1;
                    true
                })
                .is_empty()
        );
        assert_eq!(tries, 2 * MAX_TRIES);
        // 0.01 -> 0.0101: no new particle of either class (fine: 19.65 -> 19.84): no try at all
        tries = 0;
        assert!(
            feeder
                .feed(0.0101, Some(0.01), |_, _| {
                    tries += 1;
                    false
                })
                .is_empty()
        );
        assert_eq!(tries, 0);
        // 0.0101 -> 0.0103: the 20th fine one falls due (20.24): the fine class places all 20,
        // the coarse one (still 1 due since 0.01) waits
        let fed = feeder.feed(0.0103, Some(0.0101), |_, _| false);
        assert_eq!(fed.len(), 20);
        assert_eq!(feeder.lag(0.0103), 1);
        // a batch call places the coarse one
        assert_eq!(feeder.feed(0.0103, None, |_, _| false).len(), 1);
        assert_eq!(feeder.lag(0.0103), 0);
    }
}
