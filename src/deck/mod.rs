//! The screen deck: panels, their aperture lattices, the plate's exact geometry and walls, and
//! its surface for viewers.

pub mod geometry;
pub mod lattice;
pub mod plate;
pub mod surface;

pub use geometry::{Deck, DeckFrame};
pub use lattice::{ApertureLattice, ApertureShape, LatticeProblem};
pub use plate::{Plate, PlateContact};
