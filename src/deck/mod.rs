//! The screen deck: panels, their aperture lattices, the plate's exact geometry and walls.

pub mod lattice;
pub mod plate;

pub use lattice::{ApertureLattice, LatticeProblem};
pub use plate::{Plate, PlateContact};
