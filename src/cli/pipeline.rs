//! `screenflow pipeline PIPELINE.yaml --run RUN_DIR [--out DIR] [--set name=value]... [--explain]`.

use std::path::Path;
use std::time::Instant;

use crate::error::Error;
use crate::pipeline;

pub fn run(
    file: &Path,
    run_dir: &Path,
    out: Option<&Path>,
    set: &[String],
    explain: bool,
    quiet: bool,
) -> Result<(), Error> {
    let started = Instant::now();
    let overrides = set.iter().map(|s| pipeline::parse_override(s)).collect::<Result<Vec<_>, _>>()?;
    let summary = pipeline::run(file, run_dir, out, &overrides, explain)?;
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    if summary.explained_only {
        print!("{}", summary.plan);
    } else if !quiet {
        println!(
            "wrote {} tables, {} figures{} to {} in {:.2} s",
            summary.tables.len(),
            summary.figures.len(),
            if summary.summary_json.is_some() { " and summary.json" } else { "" },
            summary.out_dir.display(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
