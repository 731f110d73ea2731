//! `dem`: the discrete element core of screenflow.
//!
//! Promises:
//! * The contact law is LIGGGHTS' `pair gran model hertz tangential history
//!   rolling_friction cdt|epsd2` (docs/validation.md §1), integrated by velocity
//!   Verlet in the LIGGGHTS order (damping and shear increments on half-step velocities).
//! * The same input gives bit-identical results on any number of rayon threads.
//! * Stepping never fails; [`World::check`] is the guard; only loaders return errors.
//! * [`World::save_state`] at any step, [`World::restore_state`] into a world built the same
//!   way: the restored world steps on to the same bits as the saving one.
//!
//! Modules are the stages of a step: [`particle`] (storage, loading), [`body`] (rigid
//! multi-sphere clumps whose sub-spheres are particles), [`neighbor`]
//! (multi-level grid, pair list, histories), [`contact`] (material mixing and the contact
//! models, one file each), [`wall`] (geometry and prescribed motion), [`integrate`]
//! (velocity Verlet), [`world`] (the step), [`guard`]; and [`snapshot`] (the full state as
//! bytes, for checkpoint and resume).

pub mod body;
pub mod contact;
pub mod guard;
pub mod integrate;
pub mod neighbor;
mod parallel;
pub mod particle;
pub mod rounding;
pub mod snapshot;
pub mod wall;
pub mod world;

pub use body::{BodyInit, BodySet, NO_BODY};
pub use contact::{ContactModel, Interaction, Material, MaterialTable, RollingModel};
pub use glam::{DQuat, DVec3};
pub use guard::{GuardCause, GuardLimits, GuardViolation};
pub use neighbor::Periodicity;
pub use particle::csv::{CsvError, load_particles_csv};
pub use particle::{ParticleId, ParticleInit, ParticleSet};
pub use snapshot::{SNAPSHOT_MAGIC, SNAPSHOT_VERSION, SnapshotError};
pub use wall::WallState;
pub use wall::{AaBox, Motion, Plane, Wall, WallContact, WallGeometry, WallShape};
pub use world::{ContactStats, StageTimes, World, WorldConfig};
