//! `screenflow-pipeline PIPELINE.yaml --run RUN_DIR [--out DIR] [--set name=value]... [--explain]`
//!
//! The stand-alone form of `screenflow pipeline`. Exit codes: 0 success, 1 run-time failure,
//! 2 bad input (pipeline file, parameters, missing run).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use screenflow_pipeline::pipeline;

#[derive(Debug, Parser)]
#[command(name = "screenflow-pipeline", version, about = "Runs a declarative analysis over a screenflow run")]
struct Args {
    /// The pipeline file (YAML), e.g. pipelines/metrics.yaml.
    #[arg(required_unless_present = "schema")]
    pipeline: Option<PathBuf>,
    /// The run directory (manifest.json, events/).
    #[arg(long, required_unless_present = "schema")]
    run: Option<PathBuf>,
    /// Output directory (default RUN_DIR/metrics/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a parameter: --set cut_size_mm=10.5 (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Print the plan (steps in run order, their inputs, kinds and settings) without running.
    #[arg(long)]
    explain: bool,
    /// Print only errors.
    #[arg(long, short)]
    quiet: bool,
    /// Print the JSON Schema of pipeline files and exit.
    #[arg(long)]
    schema: bool,
}

fn main() -> ExitCode {
    let args = Args::parse();
    if args.schema {
        print!("{}", pipeline::spec::json_schema());
        return ExitCode::SUCCESS;
    }
    let started = Instant::now();
    let result = (|| {
        let overrides = args.set.iter().map(|s| pipeline::parse_override(s)).collect::<Result<Vec<_>, _>>()?;
        let (file, run) = (args.pipeline.as_ref().expect("required"), args.run.as_ref().expect("required"));
        pipeline::run(file, run, args.out.as_deref(), &overrides, args.explain)
    })();
    match result {
        Ok(summary) => {
            for w in &summary.warnings {
                eprintln!("warning: {w}");
            }
            if summary.explained_only {
                print!("{}", summary.plan);
            } else if !args.quiet {
                println!(
                    "wrote {} tables, {} figures{} to {} in {:.2} s",
                    summary.tables.len(),
                    summary.figures.len(),
                    if summary.summary_json.is_some() { " and summary.json" } else { "" },
                    summary.out_dir.display(),
                    started.elapsed().as_secs_f64()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            for line in e.to_string().lines() {
                eprintln!("error: {line}");
            }
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
