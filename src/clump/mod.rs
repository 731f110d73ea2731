//! Multi-sphere clumps: templates, their mass properties and their sieve size.

pub mod generate;
pub mod mass;
pub mod sieve;
pub mod template;

pub use mass::{MassProperties, mass_properties};
pub use sieve::sieve_size;
pub use template::Template;
