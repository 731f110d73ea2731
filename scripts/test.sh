#!/usr/bin/env bash
# The test command (README): puts the Python readers the interop tests use (DuckDB, pyarrow,
# polars; OVITO, VTK and PyVista for the export) into .venv, then runs every test. Extra arguments
# go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! .venv/bin/python -c 'import duckdb, pyarrow, polars, ovito, vtk, pyvista' 2>/dev/null; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet --disable-pip-version-check -r tests/requirements.txt
fi
export SCREENFLOW_PYTHON="$PWD/.venv/bin/python"
cargo test --locked "$@"
# The solver core (dem/) is a crate of its own until it moves into src/: its physics tests run
# optimized.
cargo test --release --manifest-path dem/Cargo.toml "$@"
