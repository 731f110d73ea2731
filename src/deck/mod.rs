//! The screen deck: panels, their aperture lattices, the side and back walls.

pub mod lattice;

pub use lattice::{ApertureLattice, LatticeProblem};
