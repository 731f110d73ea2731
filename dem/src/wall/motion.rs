//! Prescribed wall motion.
//!
//! Sinusoidal translation `x(t) = x0 + d (A sin(ω t + φ) + c)` with velocity
//! `d A ω cos(ω t + φ)`, `d` a unit vector. LAMMPS `wiggle` / the benchmark floor is
//! `φ = −π/2, c = A`: `x(t) = x0 + A d (1 − cos ω t)`, starting at rest at its lowest point
//! (the dense-bed benchmark, dem/examples/bed.rs). LIGGGHTS `move/mesh wiggle` is `φ = 0, c = 0`.

use glam::DVec3;

/// Motion of a wall.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Motion {
    /// Does not move.
    #[default]
    Static,
    /// `d (A sin(ω t + φ) + offset)`.
    Sinusoidal {
        /// Unit direction d.
        direction: DVec3,
        /// Amplitude A (half stroke), m.
        amplitude: f64,
        /// Angular frequency ω, rad/s.
        omega: f64,
        /// Phase φ, rad.
        phase: f64,
        /// Constant offset along d, m.
        offset: f64,
    },
}

impl Motion {
    /// `x0 + A d sin(2π f t + φ)`.
    pub fn sinusoidal(direction: DVec3, amplitude: f64, frequency_hz: f64, phase: f64) -> Motion {
        Motion::Sinusoidal {
            direction: direction.normalize(),
            amplitude,
            omega: 2.0 * std::f64::consts::PI * frequency_hz,
            phase,
            offset: 0.0,
        }
    }
    /// LAMMPS `wiggle`: `x0 + A d (1 − cos 2π f t)`.
    pub fn wiggle(direction: DVec3, amplitude: f64, frequency_hz: f64) -> Motion {
        Motion::Sinusoidal {
            direction: direction.normalize(),
            amplitude,
            omega: 2.0 * std::f64::consts::PI * frequency_hz,
            phase: -std::f64::consts::FRAC_PI_2,
            offset: amplitude,
        }
    }
    /// The most the displacement at one time can differ from that at another, m.
    pub fn excursion(&self) -> f64 {
        match *self {
            Motion::Static => 0.0,
            Motion::Sinusoidal { amplitude, .. } => 2.0 * amplitude.abs(),
        }
    }
    /// (displacement, velocity) at time t.
    pub fn state(&self, t: f64) -> (DVec3, DVec3) {
        match *self {
            Motion::Static => (DVec3::ZERO, DVec3::ZERO),
            Motion::Sinusoidal { direction, amplitude, omega, phase, offset } => {
                let (s, c) = (omega * t + phase).sin_cos();
                (direction * (amplitude * s + offset), direction * (amplitude * omega * c))
            }
        }
    }
}
