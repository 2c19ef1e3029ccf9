# Yade-side helpers shared by network.py, drainage.py and bench_yade.py: build a spheres-only
# scene from a packing and a TwoPhaseFlowEngine with the twophase id conventions, and read the
# pore network back out of the engine.
#
# Id conventions (the results-directory contract): spheres are bodies 0..N-1 in packing-file
# order; there are no wall bodies; the six fictitious wall spheres get ids N..N+5 in the order
# xmin, xmax, ymin, ymax, zmin, zmax.  Yade does this when idOffset = -1 is set before
# initialization() (it then sets idOffset = len(O.bodies) and wallIds = [N..N+5]).  With the
# default idOffset = 0 the wall ids collide with spheres 0..5 (an Eigen assertion abort in 2023.02a).

import twophase_common as tc

from yade import utils
from yade.wrapper import Omega, TwoPhaseFlowEngine, UnsaturatedEngine

O = Omega()

# FlowEngine's wall order; index k of bndCondIsPressure / bndCondValue / wallIds.
WALL_NAMES = ["xmin", "xmax", "ymin", "ymax", "zmin", "zmax"]
BND_COND_IS_PRESSURE = [0, 0, 1, 1, 0, 0]

# Facet j of a cell is the triangle opposite vertex j, its vertices in this order (spec §0).
FACET_VERTICES = [(1, 2, 3), (0, 2, 3), (0, 1, 3), (0, 1, 2)]


def build_scene(spheres):
    """Append the spheres as bodies 0..N-1 (file order) to an empty scene."""
    if len(O.bodies) != 0:
        tc.die("internal: the scene is not empty (%d bodies)" % len(O.bodies))
    ids = O.bodies.append([utils.sphere((x, y, z), r) for (x, y, z, r) in spheres])
    if list(ids) != list(range(len(spheres))):
        tc.die("internal: sphere body ids are not 0..N-1")
    for i, (x, y, z, r) in enumerate(spheres):
        b = O.bodies[i]
        p = b.state.pos
        if (float(p[0]), float(p[1]), float(p[2]), float(b.shape.radius)) != (x, y, z, r):
            tc.die("internal: body %d does not hold the packing's sphere exactly" % i)
    return len(spheres)


ENGINE_CLASSES = {"TwoPhaseFlowEngine": TwoPhaseFlowEngine, "UnsaturatedEngine": UnsaturatedEngine}


def make_engine(n_spheres, bnd_cond_value, engine_class="TwoPhaseFlowEngine"):
    """A TwoPhaseFlowEngine (or the example's deprecated subclass UnsaturatedEngine) with walls
    N..N+5; initialization() is *not* called here."""
    if engine_class not in ENGINE_CLASSES:
        tc.die("ENGINE=%r: expected one of %s" % (engine_class, ", ".join(sorted(ENGINE_CLASSES))))
    e = ENGINE_CLASSES[engine_class]()
    e.idOffset = -1  # must be set before initialization(): walls become N..N+5
    e.bndCondIsPressure = BND_COND_IS_PRESSURE
    e.bndCondValue = list(bnd_cond_value)
    return e


def check_engine_ids(e, n):
    wall_ids = [int(w) for w in e.wallIds]
    if int(e.idOffset) != n or wall_ids != list(range(n, n + 6)):
        tc.die("after initialization() idOffset=%s wallIds=%s, expected %d and %s"
               % (e.idOffset, wall_ids, n, list(range(n, n + 6))))
    return wall_ids


def engine_settings(e):
    return {
        "class": type(e).__name__,
        "idOffset": int(e.idOffset),
        "wallIds": [int(w) for w in e.wallIds],
        "bndCondIsPressure": [bool(v) for v in e.bndCondIsPressure],
        "bndCondValue": [float(v) for v in e.bndCondValue],
        "boundaryUseMaxMin": [bool(v) for v in e.boundaryUseMaxMin],
        "entryPressureMethod": int(e.entryPressureMethod),
        "isInvadeBoundary": bool(e.isInvadeBoundary),
        "isPhaseTrapped": bool(e.isPhaseTrapped),
        "recursiveInvasion": bool(e.recursiveInvasion),
        "drainageFirst": bool(e.drainageFirst),
        "surfaceTension": float(e.surfaceTension),
    }


def cell_vertices(e):
    """Per cell id, the 4 vertex ids in Yade/CGAL storage order."""
    return [[int(v) for v in e.getVertices(c)] for c in range(e.nCells())]


def facet_map(verts):
    """sorted facet triple -> list of (cell id, facet index j).  A triple listed by two cells is a
    throat; by one cell, a facet on the convex hull (its other side is an infinite cell).  The
    neighbour is identified by vertex sets, never by getNeighbors (garbage for infinite cells)."""
    facets = {}
    for c, vs in enumerate(verts):
        for j, (a, b, d) in enumerate(FACET_VERTICES):
            key = tuple(sorted((vs[a], vs[b], vs[d])))
            facets.setdefault(key, []).append((c, j))
    for key, sides in facets.items():
        if len(sides) > 2:
            tc.die("internal: facet %s is shared by %d cells" % (key, len(sides)))
    return facets


def reservoir_of(vs, n):
    """`NW` if the cell contains the ymax wall (N+3), else `W` if it contains ymin (N+2), else
    `none` (initializeReservoirs sets ymin cells W first, then ymax cells NW)."""
    if n + 3 in vs:
        return "NW"
    if n + 2 in vs:
        return "W"
    return "none"
