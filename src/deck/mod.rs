//! The screen deck: panels, their aperture lattices, the plate's exact geometry and walls, and
//! its surface for viewers.

pub mod lattice;
pub mod plate;
pub mod surface;

pub use lattice::{ApertureLattice, LatticeProblem};
pub use plate::{Plate, PlateContact};
