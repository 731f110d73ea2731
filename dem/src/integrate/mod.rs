//! Time integration. Spheres: velocity Verlet in the LAMMPS/LIGGGHTS order
//! ([`velocity_verlet`]). Rigid multi-sphere bodies: velocity Verlet of the centre of mass,
//! angular momentum in the space frame and the Richardson quaternion update of LIGGGHTS
//! `fix multisphere` ([`rigid_richardson`], docs/validation.md §2.4).

pub(crate) mod rigid_pass;
pub mod rigid_richardson;
pub mod velocity_verlet;
