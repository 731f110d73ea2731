//! Run-time guard: a cheap check, after a step or every N steps, that reports the first
//! particle (smallest id) in trouble, with the time and the cause, so that the caller can stop
//! with exit code 1. The step itself never fails.

use std::fmt;

use glam::DVec3;

use crate::body::NO_BODY;
use crate::neighbor::Pair;
use crate::world::World;

/// Limits of [`crate::World::check`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuardLimits {
    /// Largest overlap allowed, as a fraction of the (smaller) radius.
    pub max_overlap_fraction: f64,
    /// Largest speed allowed, m/s.
    pub max_speed: f64,
}

impl Default for GuardLimits {
    /// 50 % overlap (T1 reaches 39 % at 20 m/s on E = 5e7 Pa), 100 m/s.
    fn default() -> Self {
        GuardLimits { max_overlap_fraction: 0.5, max_speed: 100.0 }
    }
}

/// Why the guard fired.
#[derive(Clone, Debug, PartialEq)]
pub enum GuardCause {
    /// A state column holds NaN or infinity.
    NonFinite {
        /// Which column.
        field: &'static str,
    },
    /// Overlap beyond the limit.
    Overlap {
        /// Overlap / radius.
        fraction: f64,
        /// The limit.
        limit: f64,
        /// Partner id (None for a wall).
        partner: Option<u64>,
    },
    /// Speed beyond the limit.
    Speed {
        /// |v|, m/s.
        speed: f64,
        /// The limit.
        limit: f64,
    },
}

/// The first violation found.
#[derive(Clone, Debug, PartialEq)]
pub struct GuardViolation {
    /// Particle id.
    pub particle_id: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Step count.
    pub step: u64,
    /// Where it is (a rigid body's centre of mass), world frame, m.
    pub position: crate::DVec3,
    /// Cause.
    pub cause: GuardCause,
}

impl fmt::Display for GuardViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.position;
        write!(
            f,
            "particle {} at t = {:.6e} s (step {}), at ({:.4}, {:.4}, {:.4}) m: ",
            self.particle_id, self.time, self.step, x.x, x.y, x.z
        )?;
        match &self.cause {
            GuardCause::NonFinite { field } => write!(f, "non-finite {field}"),
            GuardCause::Overlap { fraction, limit, partner: Some(p) } => {
                write!(
                    f,
                    "overlap with particle {p} is {:.1} % of the radius (limit {:.1} %)",
                    fraction * 100.0,
                    limit * 100.0
                )
            }
            GuardCause::Overlap { fraction, limit, partner: None } => {
                write!(
                    f,
                    "overlap with a wall is {:.1} % of the radius (limit {:.1} %)",
                    fraction * 100.0,
                    limit * 100.0
                )
            }
            GuardCause::Speed { speed, limit } => write!(f, "speed {speed:.3} m/s exceeds {limit:.1} m/s"),
        }
    }
}

impl std::error::Error for GuardViolation {}

impl World {
    /// The guard: the first particle or body (smallest id) with a non-finite state, an overlap beyond
    /// `limits.max_overlap_fraction` of its radius (the smaller radius of the pair), or a speed
    /// beyond `limits.max_speed`. Cheap (one pass over particles and pairs); call it every N
    /// steps and stop the run (exit 1) on `Err`.
    pub fn check(&self, limits: &GuardLimits) -> Result<(), GuardViolation> {
        let p = &self.particles;
        let mut worst: Option<(u64, u8, GuardCause)> = None;
        let mut consider = |id: u64, rank: u8, cause: GuardCause| {
            let better = match &worst {
                None => true,
                Some((wid, wr, _)) => (id, rank) < (*wid, *wr),
            };
            if better {
                worst = Some((id, rank, cause));
            }
        };
        for i in 0..p.len() {
            let fields = [
                ("position", p.position[i]),
                ("velocity", p.velocity[i]),
                ("angular velocity", p.omega[i]),
                ("force", p.force[i]),
                ("torque", p.torque[i]),
            ];
            if let Some((name, _)) = fields.iter().find(|(_, v)| !v.is_finite()) {
                consider(p.id[i], 0, GuardCause::NonFinite { field: name });
                continue;
            }
            let s2 = p.velocity[i].length_squared();
            if s2 > limits.max_speed * limits.max_speed {
                consider(p.id[i], 2, GuardCause::Speed { speed: s2.sqrt(), limit: limits.max_speed });
            }
        }
        let bs = &self.bodies;
        for k in 0..bs.len() {
            let q = bs.orientation[k];
            let fields = [
                ("body position", bs.position[k]),
                ("body velocity", bs.velocity[k]),
                ("body angular velocity", bs.omega[k]),
                ("body angular momentum", bs.angmom[k]),
                ("body orientation", DVec3::new(q.x, q.y, q.z + q.w)),
                ("body force", bs.force[k]),
                ("body torque", bs.torque[k]),
            ];
            if let Some((name, _)) = fields.iter().find(|(_, v)| !v.is_finite()) {
                consider(bs.id[k], 0, GuardCause::NonFinite { field: name });
            }
        }
        let pairs: &[Pair] = if self.nb.valid { &self.nb.list.pairs } else { &[] };
        for pr in pairs {
            let (a, b) = (pr.a as usize, pr.b as usize);
            let d = p.position[a] - p.position[b] + self.shifts[pr.shift as usize];
            let delta = p.radius[a] + p.radius[b] - d.length();
            let frac = delta / p.radius[a].min(p.radius[b]);
            if frac > limits.max_overlap_fraction {
                let (id, partner) = if p.id[a] < p.id[b] { (p.id[a], p.id[b]) } else { (p.id[b], p.id[a]) };
                consider(
                    id,
                    1,
                    GuardCause::Overlap { fraction: frac, limit: limits.max_overlap_fraction, partner: Some(partner) },
                );
            }
        }
        for w in self.scratch.iter().flat_map(|s| s.hist.iter()) {
            let i = w.particle as usize;
            let frac = w.overlap / p.radius[i];
            if frac > limits.max_overlap_fraction {
                consider(
                    p.id[i],
                    1,
                    GuardCause::Overlap { fraction: frac, limit: limits.max_overlap_fraction, partner: None },
                );
            }
        }
        match worst {
            None => Ok(()),
            Some((id, _, cause)) => {
                let position = match p.id.iter().position(|&i| i == id) {
                    Some(i) if p.body[i] == NO_BODY => p.position[i],
                    Some(i) => bs.position[p.body[i] as usize],
                    None => bs.id.iter().position(|&i| i == id).map_or(DVec3::NAN, |k| bs.position[k]),
                };
                Err(GuardViolation { particle_id: id, time: self.time(), step: self.step, position, cause })
            }
        }
    }
}
