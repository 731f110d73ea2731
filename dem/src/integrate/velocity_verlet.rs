//! Velocity Verlet in the order of LAMMPS/LIGGGHTS `fix nve/sphere`
//! ([L] `src/fix_nve_sphere.cpp`, docs/validation.md §1.7). One step n → n+1:
//!
//! ```text
//! initial_integrate:  v_{n+½} = v_n + (dt/2) F_n/m ;  x_{n+1} = x_n + dt v_{n+½}
//!                     ω_{n+½} = ω_n + (dt/2) T_n/I
//! neighbour check / rebuild (positions x_{n+1})
//! force evaluation with x_{n+1}, v_{n+½}, ω_{n+½}, wall pose at t_{n+1}:
//!     the dashpots (−γ_n vn, −γ_t vtr) and the shear increment vtr·dt use half-step velocities
//! final_integrate:    v_{n+1} = v_{n+½} + (dt/2) F_{n+1}/m ;  ω_{n+1} = ω_{n+½} + (dt/2) T_{n+1}/I
//! ```
//!
//! Before the first step a setup force evaluation with x_0, v_0 provides F_0 without advancing
//! the contact history (LIGGGHTS `shearupdate = false` during setup).
//! A fixed particle has `inv_mass = 0`, a rotation-locked one `inv_inertia = 0`.

use glam::DVec3;

/// First half kick and drift of a range of particles. Returns the largest squared
/// displacement since `x_build` (the positions at the last neighbour build) in units of each
/// particle's own half skin squared (a rebuild is due above 1; 0 without `x_build`).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn initial_integrate(
    dt: f64,
    pos: &mut [DVec3],
    vel: &mut [DVec3],
    omega: &mut [DVec3],
    force: &mut [DVec3],
    torque: &mut [DVec3],
    inv_mass: &[f64],
    inv_inertia: &[f64],
    x_build: Option<(&[DVec3], &[f64])>,
) -> f64 {
    let half = 0.5 * dt;
    let mut max_d2 = 0.0f64;
    for i in 0..pos.len() {
        let v = vel[i] + force[i] * (half * inv_mass[i]);
        vel[i] = v;
        pos[i] += v * dt;
        omega[i] += torque[i] * (half * inv_inertia[i]);
    }
    if let Some((xb, h)) = x_build {
        for i in 0..pos.len() {
            max_d2 = max_d2.max((pos[i] - xb[i]).length_squared() / (h[i] * h[i]));
        }
    }
    max_d2
}

/// Second half kick of one particle.
#[inline(always)]
pub fn final_integrate(
    dt: f64,
    vel: &mut DVec3,
    omega: &mut DVec3,
    force: DVec3,
    torque: DVec3,
    inv_mass: f64,
    inv_inertia: f64,
) {
    let half = 0.5 * dt;
    *vel += force * (half * inv_mass);
    *omega += torque * (half * inv_inertia);
}

/// The end of a force evaluation for a range of particles: gravity `g` added to each force and,
/// with `kick`, the second half kick. A particle with `body[i] != NO_BODY` is a sub-sphere
/// (its body takes its force and moves it): left alone. `body` is empty in a world without
/// bodies.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn gravity_and_kick(
    dt: f64,
    g: DVec3,
    kick: bool,
    force: &mut [DVec3],
    torque: &[DVec3],
    vel: &mut [DVec3],
    omega: &mut [DVec3],
    mass: &[f64],
    inv_mass: &[f64],
    inv_inertia: &[f64],
    body: &[u32],
) {
    for i in 0..force.len() {
        if !body.is_empty() && body[i] != crate::body::NO_BODY {
            continue;
        }
        let f = force[i] + g * mass[i];
        force[i] = f;
        if kick {
            final_integrate(dt, &mut vel[i], &mut omega[i], f, torque[i], inv_mass[i], inv_inertia[i]);
        }
    }
}
