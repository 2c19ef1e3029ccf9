# Check of the id conventions: the spheres-only scene with idOffset = -1 (walls N..N+5, what
# network.py does) must give the same cells, volumes, body radii and throat radii as the
# example's layout (aabbWalls as bodies 0..5 = xmin,xmax,ymin,ymax,zmin,zmax, spheres 6..N+5,
# default wallIds [0..5]), once ids are mapped.  Exits non-zero on any difference.
#
#   PACKING=reference-data/n1000/packing.txt yade -x -n yade-scripts/check_wall_ids.py

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc
from yade import utils
from yade.wrapper import Omega, TwoPhaseFlowEngine

O = Omega()
spheres = tc.read_packing(tc.env_str("PACKING", required=True))
n = len(spheres)


def export(e, to_contract_id):
    cells = {}
    for c in range(e.nCells()):
        vs = [to_contract_id(int(v)) for v in e.getVertices(c)]
        cells[tuple(sorted(vs))] = (e.getCellVolume(c), e.getCellVoidVolume(c), e.getCellInSphereRadius(c),
                                    sorted(e.getPoreThroatRadiusList(c)), bool(e.getCellPImposed(c)))
    return cells


# layout A: spheres only, idOffset = -1
O.bodies.append([utils.sphere((x, y, z), r) for (x, y, z, r) in spheres])
a = TwoPhaseFlowEngine(idOffset=-1, bndCondIsPressure=[0, 0, 1, 1, 0, 0])
a.initialization()
cells_a = export(a, lambda v: v)
print("spheres only, idOffset=-1: wallIds", list(a.wallIds), "cells", len(cells_a))

# layout B: the example's, aabbWalls first
O.reset()
lo = [min(s[k] - s[3] for s in spheres) for k in range(3)]
hi = [max(s[k] + s[3] for s in spheres) for k in range(3)]
O.bodies.append(utils.aabbWalls((Vector3(*lo), Vector3(*hi)), thickness=0))
O.bodies.append([utils.sphere((x, y, z), r) for (x, y, z, r) in spheres])
b = TwoPhaseFlowEngine(bndCondIsPressure=[0, 0, 1, 1, 0, 0])
b.initialization()
cells_b = export(b, lambda v: v - 6 if v >= 6 else n + v)
print("aabbWalls bodies 0..5:    wallIds", list(b.wallIds), "cells", len(cells_b))

if set(cells_a) != set(cells_b):
    tc.die("cell sets differ: %d only in A, %d only in B" % (len(set(cells_a) - set(cells_b)), len(set(cells_b) - set(cells_a))), 1)
diff = [k for k in cells_a if cells_a[k] != cells_b[k]]
if diff:
    tc.die("%d cells differ in volume / void volume / body radius / throat radii / PImposed (first %s: %s vs %s)"
           % (len(diff), diff[0], cells_a[diff[0]], cells_b[diff[0]]), 1)
print("OK: identical cell sets and bit-identical cell values (%d cells)" % len(cells_a))
