//! `screenflow export RUN_DIR --to ovito|paraview [--from-s T0] [--to-s T1] [--every N] [--out DIR]`
//! and `screenflow render RUN_DIR --at-s T | --movie ... [--view side|top] [--out FILE]`.

use std::path::Path;

use crate::error::Error;
use crate::export::render::{self, View};
use crate::export::{self, ExportOptions, Range};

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

pub fn render(
    run_dir: &Path,
    at_s: Option<f64>,
    range: &Range,
    view: View,
    width: u32,
    out: Option<&Path>,
    quiet: bool,
) -> Result<(), Error> {
    if !(16..=20_000).contains(&width) {
        return Err(Error::Refused(format!("--width {width}: expected 16 to 20000 pixels")));
    }
    let path = match at_s {
        Some(t) => render::render(run_dir, t, view, width, out)?,
        None => {
            let out = out.ok_or_else(|| Error::Refused("--movie needs --out FILE.mp4 or FILE.gif".into()))?;
            render::movie(run_dir, range, view, width, out)?
        }
    };
    if !quiet {
        println!("wrote {}", path.display());
    }
    Ok(())
}
