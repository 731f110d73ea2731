//! Time integration. Spheres: velocity Verlet in the LAMMPS/LIGGGHTS order
//! ([`velocity_verlet`]). Clumps (rigid multi-sphere bodies, validation.md §2.4) will add a
//! body integrator next to it.

pub mod velocity_verlet;
