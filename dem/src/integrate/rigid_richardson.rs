//! Rigid-body integration of multi-sphere clumps as LIGGGHTS `fix multisphere` does it
//! ([L] `src/fix_multisphere.cpp` `initial_integrate/final_integrate`, LAMMPS
//! `MathExtra::richardson` in `src/math_extra.cpp`; docs/validation.md §2.4). One step n → n+1:
//!
//! ```text
//! initial:  V_{n+½} = V_n + (dt/2) F_n/M ;  X_{n+1} = X_n + dt V_{n+½} ;  L_{n+½} = L_n + (dt/2) T_n
//!           ω = A diag(1/I) Aᵀ L_{n+½}                    (A = R(q_n): body axes in the space frame)
//!           Richardson update of dq/dt = ½ ω⊗q (pure quaternion ω, space frame), dtq = dt/2:
//!             qfull = |q + dtq ω⊗q| ;  qhalf = |q + ½dtq ω⊗q|
//!             ω = R(qhalf) diag(1/I) R(qhalf)ᵀ L ;  qhalf = |qhalf + ½dtq ω⊗qhalf|
//!             q_{n+1} = |2 qhalf − qfull|                 (|·| = normalised)
//!           the ω of the half orientation is kept for the sub-sphere velocities (as LAMMPS)
//! forces at X_{n+1}, q_{n+1}, V_{n+½}, ω
//! final:    V_{n+1} = V_{n+½} + (dt/2) F_{n+1}/M ;  L_{n+1} = L_{n+½} + (dt/2) T_{n+1}
//!           ω_{n+1} = R(q_{n+1}) diag(1/I) Rᵀ L_{n+1}
//! ```
//! Angular momentum is integrated in the space frame, so without torque it is conserved
//! exactly (only q is iterated); the scheme is second order, not symplectic: the rotational
//! energy error is O(dt²) (tests/it/clumps.rs, T14). A principal moment of 0 has inverse 0
//! (that axis does not turn, as LAMMPS' `angmom_to_omega`).

use glam::{DMat3, DQuat, DVec3, DVec4};

/// ω = A diag(1/I) Aᵀ L with the columns of `a` the body axes in the space frame.
#[inline]
pub fn angmom_to_omega(l: DVec3, a: &DMat3, inv_inertia: DVec3) -> DVec3 {
    let wx = a.x_axis.dot(l) * inv_inertia.x;
    let wy = a.y_axis.dot(l) * inv_inertia.y;
    let wz = a.z_axis.dot(l) * inv_inertia.z;
    a.x_axis * wx + a.y_axis * wy + a.z_axis * wz
}

/// L = A diag(I) Aᵀ ω (the angular momentum of a body turning at ω).
#[inline]
pub fn omega_to_angmom(w: DVec3, a: &DMat3, inertia: DVec3) -> DVec3 {
    let lx = a.x_axis.dot(w) * inertia.x;
    let ly = a.y_axis.dot(w) * inertia.y;
    let lz = a.z_axis.dot(w) * inertia.z;
    a.x_axis * lx + a.y_axis * ly + a.z_axis * lz
}

/// (ω, 0) ⊗ q as a 4-vector (x, y, z, w) (LAMMPS `vecquat`).
#[inline]
fn vecquat(w: DVec3, q: DVec4) -> DVec4 {
    let qv = q.truncate();
    let v = w * q.w + w.cross(qv);
    DVec4::new(v.x, v.y, v.z, -w.dot(qv))
}

/// q / |q| (LAMMPS `qnormalize`: multiply by 1/√(q·q)).
#[inline]
fn qnormalize(q: DVec4) -> DVec4 {
    q * (1.0 / q.dot(q).sqrt())
}

/// Rotation matrix of a unit quaternion.
#[inline]
pub fn rotation(q: DQuat) -> DMat3 {
    DMat3::from_quat(q)
}

/// One Richardson step of the orientation `q` under angular momentum `l`, `dtq = dt/2`.
/// Returns the new orientation and the ω of the half-step orientation (what LAMMPS leaves in
/// `omega` for the sub-sphere velocities).
#[inline]
pub fn richardson(q: DQuat, l: DVec3, omega: DVec3, inv_inertia: DVec3, dtq: f64) -> (DQuat, DVec3) {
    let q4 = DVec4::from(q);
    let wq = vecquat(omega, q4);
    let qfull = qnormalize(q4 + wq * dtq);
    let mut qhalf = qnormalize(q4 + wq * (0.5 * dtq));
    let w = angmom_to_omega(l, &rotation(DQuat::from_vec4(qhalf)), inv_inertia);
    let wq = vecquat(w, qhalf);
    qhalf = qnormalize(qhalf + wq * (0.5 * dtq));
    let qn = qnormalize(qhalf * 2.0 - qfull);
    (DQuat::from_vec4(qn), w)
}

/// State of one body the integrator advances.
#[derive(Clone, Copy, Debug)]
pub struct RigidState {
    /// Centre of mass.
    pub x: DVec3,
    /// Centre-of-mass velocity.
    pub v: DVec3,
    /// Angular momentum (space frame).
    pub l: DVec3,
    /// Angular velocity (space frame).
    pub omega: DVec3,
    /// Orientation (body → space).
    pub q: DQuat,
}

/// First half kick, drift and orientation update of one body under force `f`, torque `t`.
#[inline]
pub fn initial_integrate(dt: f64, s: &mut RigidState, f: DVec3, t: DVec3, inv_mass: f64, inv_inertia: DVec3) {
    let half = 0.5 * dt;
    let v = s.v + f * (half * inv_mass);
    s.v = v;
    s.x += v * dt;
    s.l += t * half;
    let w = angmom_to_omega(s.l, &rotation(s.q), inv_inertia);
    let (q, w) = richardson(s.q, s.l, w, inv_inertia, half);
    s.q = q;
    s.omega = w;
}

/// Second half kick of one body; ω from the new L at the current orientation.
#[inline]
pub fn final_integrate(dt: f64, s: &mut RigidState, f: DVec3, t: DVec3, inv_mass: f64, inv_inertia: DVec3) {
    let half = 0.5 * dt;
    s.v += f * (half * inv_mass);
    s.l += t * half;
    s.omega = angmom_to_omega(s.l, &rotation(s.q), inv_inertia);
}
