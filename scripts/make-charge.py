#!/usr/bin/env python3
"""Writes a charge of spheres for a batch sieving test: a given mass of the pilot study's feed
size distribution, placed at random without overlaps (random sequential addition, largest
first) in a box above the deck, at rest. Deck frame (x along the flow from the feed end, y
across, z up from the top face), metres; columns as `particles.file` reads them.

    scripts/make-charge.py --mass-kg 2 --seed 1 --out scenes/data/batch-charge.csv
    zstd -19 scenes/data/batch-charge.csv

Standard library only. The same arguments give the same file.
"""
import argparse
import math
import random

# The study's feed: sieve size (mm) and mass percent.
FEED = [(26.6, 10), (20.6, 10), (15.7, 20), (12.1, 8), (9.5, 14), (6.7, 14), (4.7, 14), (2.8, 10)]
DENSITY_KG_M3 = 2700.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mass-kg", type=float, default=2.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--box-mm", type=float, nargs=6, default=[20, 280, 10, 290, 2, 80],
                    metavar=("X0", "X1", "Y0", "Y1", "Z0", "Z1"),
                    help="where centres may be, less the radius on every side; z from the top face")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    x0, x1, y0, y1, z0, z1 = (v * 1e-3 for v in args.box_mm)

    # whole particles per class, the mass shares kept to within one particle
    spheres = []
    for size_mm, percent in FEED:
        r = size_mm * 1e-3 / 2
        mass = DENSITY_KG_M3 * 4 / 3 * math.pi * r ** 3
        spheres += [r] * round(args.mass_kg * percent / 100 / mass)
    spheres.sort(reverse=True)

    cell = 2 * max(spheres)
    grid = {}
    placed = []
    for r in spheres:
        for _ in range(100_000):
            p = (rng.uniform(x0 + r, x1 - r), rng.uniform(y0 + r, y1 - r), rng.uniform(z0 + r, z1 - r))
            key = tuple(int(c // cell) for c in p)
            near = (grid.get((key[0] + i, key[1] + j, key[2] + k), ())
                    for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1))
            if all(math.dist(p, q) >= r + rq for cell_items in near for q, rq in cell_items):
                grid.setdefault(key, []).append((p, r))
                placed.append((p, r))
                break
        else:
            raise SystemExit(f"no room for a {2e3 * r:.1f} mm sphere after {len(placed)}: enlarge the box")

    with open(args.out, "w") as f:
        f.write("id,x_m,y_m,z_m,radius_m\n")
        for i, (p, r) in enumerate(placed, start=1):
            f.write(f"{i},{p[0]:.6f},{p[1]:.6f},{p[2]:.6f},{r!r}\n")
    print(f"{len(placed)} spheres, {sum(DENSITY_KG_M3 * 4 / 3 * math.pi * r ** 3 for _, r in placed):.4f} kg -> {args.out}")


if __name__ == "__main__":
    main()
