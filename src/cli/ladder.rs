//! `screenflow ladder FILE --out DIR [--threads N] [--quiet]`.

use std::path::Path;

use crate::error::Error;

pub fn run(file: &Path, out: &Path, threads: Option<u32>, quiet: bool) -> Result<(), Error> {
    let options = super::simulate::options(threads, quiet)?;
    let dir = crate::study::ladder::run(file, out, &options)?;
    if !quiet {
        eprintln!("ladder: report in {}", dir.join("report.md").display());
    }
    Ok(())
}
