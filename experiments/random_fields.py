#!/usr/bin/env python3
"""Random solvable fields nobody tuned for: the union of N camera footprints
placed at random (cells, altitudes) without overlap, so that a success state
exists, and not the whole grid.

    random_fields.py SEED N NX NY NZ FOV_DEG > FIELD.csv

The footprint of a drone at (x, y, z) is the square of half-width
floor(z tan(fov) + 1e-9) around (x, y), clipped to the grid: the
simulator's (sim/include/cov/sim.h). Row x, column y, as the field files.
"""
import math
import random
import sys


def main(argv):
    if len(argv) != 7:
        sys.exit("usage: random_fields.py SEED N NX NY NZ FOV_DEG")
    seed, n, nx, ny, nz = (int(v) for v in argv[1:6])
    fov = float(argv[6])
    if not (n >= 1 and nx >= 1 and ny >= 1 and nz >= 2 and 0 < fov < 90):
        sys.exit("random_fields.py: need N >= 1, NX, NY >= 1, NZ >= 2, 0 < FOV_DEG < 90")
    rng = random.Random(seed)

    def half(z):
        return int(math.floor(z * math.tan(math.radians(fov)) + 1e-9))

    for _ in range(100000):
        cells, ok = set(), True
        for _d in range(n):
            x, y, z = rng.randrange(nx), rng.randrange(ny), rng.randrange(1, nz)
            h = half(z)
            fp = {(cx, cy) for cx in range(max(0, x - h), min(nx, x + h + 1))
                  for cy in range(max(0, y - h), min(ny, y + h + 1))}
            if fp & cells:
                ok = False
                break
            cells |= fp
        if ok and len(cells) < nx * ny:
            break
    else:
        sys.exit("random_fields.py: no such field found in 100,000 draws")
    print(f"# random solvable field (seed {seed}): {n} footprints at {fov:g} degrees "
          f"on {nx} x {ny} x {nz}")
    for x in range(nx):
        print(",".join("1" if (x, y) in cells else "0" for y in range(ny)))


if __name__ == "__main__":
    main(sys.argv)
