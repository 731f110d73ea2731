//! Paths and helpers shared by the integration tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

pub fn screenflow(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_screenflow"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("the screenflow binary runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// A fresh, empty directory under target/ for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = repo().join("target").join("test-scratch").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// The Python that has duckdb, pyarrow and polars: $SCREENFLOW_PYTHON, or the project's
/// .venv that the README's test command creates.
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("SCREENFLOW_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = repo().join(".venv/bin/python");
    assert!(
        venv.exists(),
        "no Python with duckdb/pyarrow/polars: run the README's test command (scripts/test.sh), \
         which creates .venv, or set SCREENFLOW_PYTHON"
    );
    venv
}

/// `scripts/make-steady-bed.py RUN BED`: a run's final state as a particle file.
pub fn make_steady_bed(run: &Path, bed: &Path) {
    let made = Command::new(python()).arg(repo().join("scripts/make-steady-bed.py")).args([run, bed]).output().unwrap();
    assert!(made.status.success(), "{}", String::from_utf8_lossy(&made.stderr));
}
