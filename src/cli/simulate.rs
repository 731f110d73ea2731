//! `screenflow simulate SCENE --out RUN_DIR [--threads N] [--quiet] [--overwrite]`.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

use crate::error::Error;
use crate::output::RunDir;
use crate::scene;
use crate::sim::{self, RunOptions};

pub fn run(scene_path: &Path, out: &Path, threads: Option<u32>, quiet: bool, overwrite: bool) -> Result<(), Error> {
    if threads == Some(0) {
        return Err(Error::Refused("--threads: expected at least 1".to_string()));
    }
    let scene = scene::load(scene_path)?;
    if overwrite {
        RunDir::remove_previous(out)?;
    }
    // SIGINT and SIGTERM stop the run cleanly after the current step (exit 130 / 143).
    let stop = Arc::new(AtomicUsize::new(0));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_usize(signal, Arc::clone(&stop), signal as usize)
            .map_err(|e| Error::io("cannot install the signal handlers", e))?;
    }
    let manifest = sim::run(&scene, out, &RunOptions { threads, quiet, stop: Some(stop) })?;
    if !quiet {
        let b = &manifest.mass_balance;
        eprintln!(
            "complete: {} steps ({:.3} s simulated) in {:.1} s, {:.3e} particle-steps/s on {} thread(s)",
            manifest.steps,
            manifest.simulated_time_s,
            manifest.wall_time_s,
            manifest.particle_steps_per_s,
            manifest.threads
        );
        eprintln!(
            "particles: {} fed = {} passed + {} discharged + {} lost + {} on deck; run in {}",
            b.fed_count,
            b.passed_count,
            b.discharged_count,
            b.lost_count,
            b.on_deck_count,
            out.display()
        );
    }
    Ok(())
}
