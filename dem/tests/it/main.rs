//! Physics and promise tests of the `dem` core (one test binary, modules by topic).
//! Expected numbers come from the closed forms and tables of docs/validation.md (at the
//! repository root); each tolerance is justified where it is asserted.

mod clumps;
mod common;
mod determinism;
mod friction;
mod impact;
mod neighbor;
mod resting;
mod snapshot;
mod squeeze;
mod wall;
mod walls;
