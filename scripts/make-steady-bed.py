#!/usr/bin/env python3
"""A steady bed as a particle file: the final state of a run, for a scene's `particles.file`.

    scripts/make-steady-bed.py RUN_DIR OUT.parquet

Writes the run's final_states (deck frame: positions, velocities, spins, radii, ids; for a clump
run also each body's size class, template and orientation) as one zstd-compressed Parquet file. End the run at a whole number of vibration periods (8 s at 25 Hz)
so that the deck starts the new run where the bed last saw it. scenes/bench-pilot-steady.yaml
reads the one made from `screenflow simulate scenes/open-area-7x7.yaml --set
time.duration_s=8.0`. Needs polars (tests/requirements.txt).
"""
import glob
import sys

import polars as pl

CLUMP_COLUMNS = ["size_class", "template", "qx", "qy", "qz", "qw"]
COLUMNS = ["particle_id", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "wx_rad_s", "wy_rad_s", "wz_rad_s", "radius_m"]


def main(run_dir, out):
    parts = sorted(glob.glob(f"{run_dir}/final_states/*.parquet"))
    if not parts:
        sys.exit(f"error: {run_dir} has no final_states (is the run complete?)")
    states = pl.read_parquet(parts)
    columns = COLUMNS
    if "template" in states.columns and states["template"].is_not_null().any():
        # a clump run: each body's class, template and orientation (the scene's feed gives the
        # templates' spheres)
        if states["template"].is_null().any():
            sys.exit("error: the run holds spheres and clumps; a particle file is one or the other")
        columns = COLUMNS + CLUMP_COLUMNS
    bed = states.select(columns).sort("particle_id")
    bed.write_parquet(out, compression="zstd", compression_level=19)
    print(f"{out}: {bed.height} particles at t = {states['time_s'].max()} s")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
