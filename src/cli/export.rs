//! `screenflow export RUN_DIR --to ovito|paraview [--from-s T0] [--to-s T1] [--every N] [--out DIR]`.

use std::path::Path;

use crate::error::Error;
use crate::export::{self, ExportOptions};

pub fn run(run_dir: &Path, options: &ExportOptions, quiet: bool) -> Result<(), Error> {
    let done = export::export(run_dir, options)?;
    if !quiet {
        println!(
            "wrote {} frames ({} spheres in all) for {} to {}",
            done.frames,
            done.spheres,
            match options.to {
                export::Viewer::Ovito => "OVITO (particles.dump, deck/deck_NNNNN.vtp)",
                export::Viewer::Paraview => "ParaView (run.pvd)",
            },
            done.dir.display()
        );
    }
    Ok(())
}
