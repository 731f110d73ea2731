//! The two passes of the rigid bodies in a step, in parallel over bodies (each writes only its
//! own columns and its own sub-spheres: a sub-sphere belongs to one body).
//!
//! After the spheres' drift, [`initial_integrate`] moves each body (half kick, drift,
//! Richardson orientation update) and places its sub-spheres; after the force evaluation,
//! [`sum_forces`] sums each body's sub-sphere forces and torques in member order (fixed: the
//! same bits on any thread count), adds gravity on its mass and, at the end of a step, does
//! its second half kick and sets the sub-sphere velocities.

use glam::DVec3;

use crate::body::BodySet;
use crate::integrate::rigid_richardson::{self, RigidState};
use crate::neighbor::Periodicity;
use crate::parallel::{SendPtr, for_each_body, max_over_bodies};
use crate::particle::ParticleSet;

/// Sums every body's sub-sphere forces and torques, adds gravity `g` on its mass; with `kick`,
/// the second half kick of the bodies and the sub-sphere velocities from them.
pub(crate) fn sum_forces(bodies: &mut BodySet, p: &mut ParticleSet, dt: f64, g: DVec3, kick: bool) {
    let BodySet {
        member_start,
        member,
        arm,
        mass,
        inv_mass,
        inv_inertia,
        position,
        orientation,
        force,
        torque,
        velocity,
        angmom,
        omega,
        ..
    } = bodies;
    // Written per body k: its own columns at k and its members' particle columns, which no
    // other body has: disjoint writes.
    let (pv, pw) = (SendPtr(p.velocity.as_mut_ptr()), SendPtr(p.omega.as_mut_ptr()));
    let (bf, bt) = (SendPtr(force.as_mut_ptr()), SendPtr(torque.as_mut_ptr()));
    let (bv, bl, bw) = (SendPtr(velocity.as_mut_ptr()), SendPtr(angmom.as_mut_ptr()), SendPtr(omega.as_mut_ptr()));
    let (pforce, ptorque) = (&p.force, &p.torque);
    let (member_start, member, arm, mass, inv_mass, inv_inertia, position, orientation) =
        (&*member_start, &*member, &*arm, &*mass, &*inv_mass, &*inv_inertia, &*position, &*orientation);
    for_each_body(mass.len(), |k| unsafe {
        let (s, e) = (member_start[k] as usize, member_start[k + 1] as usize);
        let (mut f, mut t) = (DVec3::ZERO, DVec3::ZERO);
        for m in s..e {
            let i = member[m] as usize;
            f += pforce[i];
            t += arm[m].cross(pforce[i]) + ptorque[i];
        }
        f += g * mass[k];
        *bf.get().add(k) = f;
        *bt.get().add(k) = t;
        if kick {
            let mut st = RigidState {
                x: position[k],
                v: *bv.get().add(k),
                l: *bl.get().add(k),
                omega: *bw.get().add(k),
                q: orientation[k],
            };
            rigid_richardson::final_integrate(dt, &mut st, f, t, inv_mass[k], inv_inertia[k]);
            *bv.get().add(k) = st.v;
            *bl.get().add(k) = st.l;
            *bw.get().add(k) = st.omega;
            for m in s..e {
                let i = member[m] as usize;
                *pv.get().add(i) = st.v + st.omega.cross(arm[m]);
                *pw.get().add(i) = st.omega;
            }
        }
    });
}

/// The first half of a body step (after the particle drift, which leaves sub-spheres to their
/// bodies) and the sub-sphere poses from it. In a periodic world a sub-sphere stays in the
/// periodic image it was in (it is wrapped on its own at rebuilds). With `x_build` (the
/// positions at the last neighbour build and the own half skins), returns the largest squared
/// displacement of a sub-sphere from it in units of its half skin (0 without), measured as
/// the sub-spheres are placed instead of in a pass of its own.
pub(crate) fn initial_integrate(
    bodies: &mut BodySet,
    p: &mut ParticleSet,
    dt: f64,
    per: Periodicity,
    x_build: Option<(&[DVec3], &[f64])>,
) -> f64 {
    let periodic = per.x.is_some() || per.y.is_some();
    let BodySet {
        member_start,
        member,
        offset,
        arm,
        force,
        torque,
        inv_mass,
        inv_inertia,
        position,
        velocity,
        angmom,
        omega,
        orientation,
        ..
    } = bodies;
    // Disjoint writes as in `sum_forces`.
    let (px, pv, pw) =
        (SendPtr(p.position.as_mut_ptr()), SendPtr(p.velocity.as_mut_ptr()), SendPtr(p.omega.as_mut_ptr()));
    let (bx, bv, bl, bw, bq, barm) = (
        SendPtr(position.as_mut_ptr()),
        SendPtr(velocity.as_mut_ptr()),
        SendPtr(angmom.as_mut_ptr()),
        SendPtr(omega.as_mut_ptr()),
        SendPtr(orientation.as_mut_ptr()),
        SendPtr(arm.as_mut_ptr()),
    );
    let (member_start, member, offset, force, torque, inv_mass, inv_inertia) =
        (&*member_start, &*member, &*offset, &*force, &*torque, &*inv_mass, &*inv_inertia);
    max_over_bodies(inv_mass.len(), |k| unsafe {
        let mut st = RigidState {
            x: *bx.get().add(k),
            v: *bv.get().add(k),
            l: *bl.get().add(k),
            omega: *bw.get().add(k),
            q: *bq.get().add(k),
        };
        rigid_richardson::initial_integrate(dt, &mut st, force[k], torque[k], inv_mass[k], inv_inertia[k]);
        *bx.get().add(k) = st.x;
        *bv.get().add(k) = st.v;
        *bl.get().add(k) = st.l;
        *bw.get().add(k) = st.omega;
        *bq.get().add(k) = st.q;
        let a = rigid_richardson::rotation(st.q);
        let mut max_d2 = 0.0f64;
        for m in member_start[k] as usize..member_start[k + 1] as usize {
            let i = member[m] as usize;
            let r = a * offset[m];
            *barm.get().add(m) = r;
            let x = st.x + r;
            let xi = px.get().add(i);
            *xi = if periodic { x + per.image_of(*xi - x) } else { x };
            *pv.get().add(i) = st.v + st.omega.cross(r);
            *pw.get().add(i) = st.omega;
            if let Some((xb, h)) = x_build {
                max_d2 = max_d2.max((*xi - xb[i]).length_squared() / (h[i] * h[i]));
            }
        }
        max_d2
    })
}
