//! Figures (placeholder while the steps settle).
use std::path::PathBuf;
use screenflow::error::Error;
use super::plan::{Plan, PlannedFigure};
use super::steps::Ctx;
pub fn draw(_plan: &Plan, _ctx: &Ctx, _f: &PlannedFigure) -> Result<Vec<PathBuf>, Error> { Ok(vec![]) }
pub fn draw_for_step(_plan: &Plan, _ctx: &Ctx, _step: &str, _w: &mut Vec<PathBuf>) -> Result<(), Error> { Ok(()) }
