//! Run-time guard: a cheap check, after a step or every N steps, that reports the first
//! particle (smallest id) in trouble, with the time and the cause, so that the caller can stop
//! with exit code 1. The step itself never fails.

use std::fmt;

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
            GuardCause::Speed { speed, limit } => write!(f, "speed {speed:.3} m/s exceeds {limit} m/s"),
        }
    }
}

impl std::error::Error for GuardViolation {}
