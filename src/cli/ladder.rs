//! `screenflow ladder FILE --out DIR [--jobs N] [--threads N] [--quiet]`.

use std::path::Path;

use crate::error::Error;

pub fn run(file: &Path, out: &Path, jobs: usize, threads: Option<u32>, quiet: bool) -> Result<(), Error> {
    let options = super::simulate::options(threads, quiet)?;
    let dir = crate::study::ladder::run(file, out, jobs, &options)?;
    if !quiet {
        eprintln!("ladder: report in {}", dir.join("report.md").display());
    }
    Ok(())
}
