#!/usr/bin/env bash
# The test command (README): puts the Python readers the interop tests use (DuckDB, pyarrow,
# polars; OVITO, VTK and PyVista for the export) into .venv, Debian's ffmpeg (render --movie) and
# GNU parallel (study export), then runs every test. Extra arguments go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! .venv/bin/python -c 'import duckdb, pyarrow, polars, ovito, vtk, pyvista' 2>/dev/null; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet --disable-pip-version-check -r tests/requirements.txt
fi
export SCREENFLOW_PYTHON="$PWD/.venv/bin/python"
# Debian's ffmpeg makes the movies of `screenflow render --movie`, and GNU parallel runs a
# study's exported job list: tests use both
missing=""
command -v ffmpeg > /dev/null || missing="$missing ffmpeg"
command -v parallel > /dev/null || missing="$missing parallel"
if [ -n "$missing" ]; then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q $missing
fi
# Both members of the workspace: screenflow and its solver core (dem/, built optimized by the dev
# profile, so its physics tests run at speed)
cargo test --workspace --locked "$@"
