#!/usr/bin/env python3
"""Tile a packing NX x NY x NZ times into a larger one (the 1M-sphere scale case).

usage: tile_packing.py IN OUT [NX NY NZ]      (default 3 3 3)

Each copy is shifted by the packing's extents (max(x + r) - min(x - r) per axis), so copies
touch but do not overlap, and no centre repeats. Copies are written in z, then y, then x
order, each with the spheres in file order; floats in shortest round-trip form, so the output
is the same bytes on every run. The 40k bench packing tiled 3x3x3 gives 1,080,000 spheres
(~81 MB): `make bench-1m` builds it into target/bench/ (never committed).
"""
import os
import sys


def read(path):
    spheres = []
    with open(path) as f:
        for line in f:
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            x, y, z, r = (float(v) for v in s.split())
            spheres.append((x, y, z, r))
    return spheres


def main():
    if len(sys.argv) not in (3, 6):
        sys.exit(__doc__)
    src, out = sys.argv[1], sys.argv[2]
    nx, ny, nz = (int(v) for v in sys.argv[3:6]) if len(sys.argv) == 6 else (3, 3, 3)
    spheres = read(src)
    lo = [min(s[a] - s[3] for s in spheres) for a in range(3)]
    hi = [max(s[a] + s[3] for s in spheres) for a in range(3)]
    ext = [hi[a] - lo[a] for a in range(3)]
    tmp = out + ".tmp%d" % os.getpid()
    with open(tmp, "w") as f:
        f.write("# %s tiled %dx%dx%d by scripts/tile_packing.py (shift = extents %r)\n"
                % (src, nx, ny, nz, ext))
        f.write("# format x y z r\n")
        for k in range(nz):
            for j in range(ny):
                for i in range(nx):
                    dx, dy, dz = i * ext[0], j * ext[1], k * ext[2]
                    f.writelines("%r %r %r %r\n" % (x + dx, y + dy, z + dz, r) for x, y, z, r in spheres)
    os.replace(tmp, out)
    print("wrote %s: %d spheres" % (out, len(spheres) * nx * ny * nz))


if __name__ == "__main__":
    main()
