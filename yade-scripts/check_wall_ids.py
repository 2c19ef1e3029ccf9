# Check of the id conventions: the spheres-only scene with idOffset = -1 (walls N..N+5, what
# network.py does for N <= 32767) and the example's layout (aabbWalls as bodies 0..5 =
# xmin,xmax,ymin,ymax,zmin,zmax, spheres 6..N+5, default wallIds [0..5]; used for larger N) must
# give, once ids are mapped, the same cells in the same cell-id order with the same vertex storage
# order, and bit-identical volumes, void volumes, body radii, throat radii and getCellPImposed.
# Exits non-zero on any difference.
#
#   PACKING=reference-data/n1000/packing.txt yade -x -n yade-scripts/check_wall_ids.py

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc
import twophase_yade as ty

spheres = tc.read_packing(tc.env_str("PACKING", required=True))
n = len(spheres)
if n > ty.SHORT_MAX:
    tc.die("N = %d: the spheres-only layout cannot be built for N > %d" % (n, ty.SHORT_MAX))


def export(layout):
    ty.O.reset()
    scene = ty.Scene(spheres, layout)
    e = scene.make_engine([0, 0, -1e8, 0, 0, 0])
    e.initialization()
    wall_ids = scene.check_engine_ids(e)
    verts = scene.cell_vertices(e)
    cells = [(verts[c], e.getCellVolume(c), e.getCellVoidVolume(c), e.getCellInSphereRadius(c),
              list(e.getPoreThroatRadiusList(c)), bool(e.getCellPImposed(c))) for c in range(e.nCells())]
    print("%-12s wallIds %s, %d cells" % (layout, wall_ids, len(cells)))
    return cells


a = export("spheres-only")
b = export("walls-first")
if len(a) != len(b):
    tc.die("cell counts differ: %d vs %d" % (len(a), len(b)), 1)
if set(tuple(sorted(x[0])) for x in a) != set(tuple(sorted(x[0])) for x in b):
    tc.die("cell sets differ", 1)
diff = [c for c in range(len(a)) if a[c] != b[c]]
if diff:
    tc.die("%d cells differ in vertex order / volume / void volume / body radius / throat radii / PImposed "
           "(first: cell %d: %s vs %s)" % (len(diff), diff[0], a[diff[0]], b[diff[0]]), 1)
print("OK: same cells, same cell ids and vertex order, bit-identical values (%d cells)" % len(a))
