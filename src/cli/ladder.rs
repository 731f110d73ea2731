//! `screenflow ladder FILE --out DIR [--jobs N] [--threads N] [--report-only] [--quiet]`.

use std::path::Path;

use crate::error::Error;

pub fn run(
    file: &Path,
    out: &Path,
    jobs: usize,
    threads: Option<u32>,
    report_only: bool,
    quiet: bool,
) -> Result<(), Error> {
    let dir = if report_only {
        crate::study::ladder::report(file, out)?
    } else {
        crate::study::ladder::run(file, out, jobs, &super::simulate::options(threads, quiet)?)?
    };
    if !quiet {
        eprintln!("ladder: report in {}", dir.join("report.md").display());
    }
    Ok(())
}
