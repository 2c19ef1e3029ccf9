# Yade-side helpers shared by network.py, drainage.py and bench_yade.py: build the Yade scene of
# a packing and a TwoPhaseFlowEngine with the twophase id conventions, and read the pore network
# back out of the engine.
#
# Id conventions (the results-directory contract): spheres are 0..N-1 in packing-file order; the
# six fictitious wall spheres are N..N+5 in the order xmin, xmax, ymin, ymax, zmin, zmax.
# Layout `spheres-only` (used for N <= 32767): the scene has the spheres as bodies 0..N-1 and no
# wall bodies, and idOffset = -1 is set before initialization() (Yade then sets idOffset =
# len(O.bodies) = N and wallIds = [N..N+5]), so Yade's ids are the contract's.  With the default
# idOffset = 0 the wall ids would collide with spheres 0..5 (an Eigen assertion abort in 2023.02a).
# Layout `walls-first` (needed for N > 32767, see SHORT_MAX): the example's scene, aabbWalls as
# bodies 0..5 then spheres 6..N+5, default wallIds; ids are mapped (wall k -> N+k, body b -> b-6).
# check_wall_ids.py checks that both layouts give the same network.

import time

import twophase_common as tc

from yade import utils
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, GlobalStiffnessTimeStepper,
                          Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                          Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator,
                          Omega, TwoPhaseFlowEngine, UnsaturatedEngine)

O = Omega()

# FlowEngine's wall order; index k of bndCondIsPressure / bndCondValue / wallIds.
WALL_NAMES = ["xmin", "xmax", "ymin", "ymax", "zmin", "zmax"]
BND_COND_IS_PRESSURE = [0, 0, 1, 1, 0, 0]

# Facet j of a cell is the triangle opposite vertex j, its vertices in this order
# (docs/yade-2pfv.md §0).
FACET_VERTICES = [(1, 2, 3), (0, 2, 3), (0, 1, 3), (0, 1, 2)]


# Network::idOffset (the C++ member the wall ids are offset by) is a `short` in Yade 2023.02a
# (lib/triangulation/Network.hpp), while FlowEngine::idOffset is an int.  With idOffset = -1 Yade
# sets it to len(O.bodies) = N, which wraps for N > 32767 (40000 -> -25536) and boundary(id)
# then indexes its fixed boundaries[6] array far out of range: initialization() segfaults
# (seen at N = 40000).  Such packings use the example's layout instead.
SHORT_MAX = 32767

LAYOUTS = ("spheres-only", "walls-first")


def choose_layout(n, requested=None):
    """`spheres-only` (bodies 0..N-1, no wall bodies, idOffset = -1: walls N..N+5) when N fits in
    Yade's short idOffset, else `walls-first` (the example's layout: aabbWalls bodies 0..5 =
    xmin..zmax, spheres 6..N+5, default wallIds [0..5]; ids are mapped back to the contract's).
    LAYOUT=spheres-only|walls-first|auto overrides."""
    if requested in (None, "", "auto"):
        return "spheres-only" if n <= SHORT_MAX else "walls-first"
    if requested not in LAYOUTS:
        tc.die("LAYOUT=%r: expected auto, spheres-only or walls-first" % requested)
    if requested == "spheres-only" and n > SHORT_MAX:
        tc.die("LAYOUT=spheres-only needs N <= %d (Yade's Network::idOffset is a short); N = %d" % (SHORT_MAX, n))
    return requested


class Scene:
    """The Yade scene of a packing and the id mapping between Yade body ids and the contract's ids
    (spheres 0..N-1 in file order, walls N..N+5 = xmin, xmax, ymin, ymax, zmin, zmax)."""

    def __init__(self, spheres, layout):
        if len(O.bodies) != 0:
            tc.die("internal: the scene is not empty (%d bodies)" % len(O.bodies))
        self.n = n = len(spheres)
        self.layout = layout
        if layout == "walls-first":
            from yade.minieigenHP import Vector3
            lo = Vector3(*[min(s[k] - s[3] for s in spheres) for k in range(3)])
            hi = Vector3(*[max(s[k] + s[3] for s in spheres) for k in range(3)])
            # zero thickness; their positions do not matter with boundaryUseMaxMin = True (default),
            # the fictitious walls come from the sphere extents either way
            wall_ids = O.bodies.append(utils.aabbWalls((lo, hi), thickness=0))
            if list(wall_ids) != list(range(6)):
                tc.die("internal: wall body ids are not 0..5")
            self.offset = 6
        else:
            self.offset = 0
        ids = O.bodies.append([utils.sphere((x, y, z), r) for (x, y, z, r) in spheres])
        if list(ids) != list(range(self.offset, self.offset + n)):
            tc.die("internal: sphere body ids are not %d..%d" % (self.offset, self.offset + n - 1))
        for i, (x, y, z, r) in enumerate(spheres):
            b = O.bodies[i + self.offset]
            p = b.state.pos
            if (float(p[0]), float(p[1]), float(p[2]), float(b.shape.radius)) != (x, y, z, r):
                tc.die("internal: body %d does not hold the packing's sphere %d exactly" % (i + self.offset, i))

    def contract_id(self, yade_id):
        """Yade vertex id (body id or wall id) -> contract id."""
        if self.layout == "walls-first":
            return self.n + yade_id if yade_id < 6 else yade_id - 6
        return yade_id

    def make_engine(self, bnd_cond_value, engine_class="TwoPhaseFlowEngine"):
        """A TwoPhaseFlowEngine (or the example's deprecated subclass UnsaturatedEngine);
        initialization() is *not* called here."""
        if engine_class not in ENGINE_CLASSES:
            tc.die("ENGINE=%r: expected one of %s" % (engine_class, ", ".join(sorted(ENGINE_CLASSES))))
        e = ENGINE_CLASSES[engine_class]()
        if self.layout == "spheres-only":
            e.idOffset = -1  # must be set before initialization(): walls become N..N+5
        e.bndCondIsPressure = BND_COND_IS_PRESSURE
        e.bndCondValue = list(bnd_cond_value)
        return e

    def drainage_engine(self, gamma, engine_class="TwoPhaseFlowEngine"):
        """The example's drainage engine: its initial bndCondValue, isPhaseTrapped, initialization()
        (timed), the wall ids checked, then surfaceTension = gamma (the example sets it after
        initialization(); only invasion() uses it).  Returns (engine, initialization seconds)."""
        e = self.make_engine([0, 0, -1e8, 0, 0, 0], engine_class)
        e.isPhaseTrapped = True
        t_init = time.perf_counter()
        e.initialization()
        initialization_s = time.perf_counter() - t_init
        self.check_engine_ids(e)
        e.surfaceTension = gamma
        return e, initialization_s

    def check_engine_ids(self, e):
        """After initialization(): the engine's wall ids are the expected ones."""
        n = self.n
        wall_ids = [int(w) for w in e.wallIds]
        expect = (n, list(range(n, n + 6))) if self.layout == "spheres-only" else (0, list(range(6)))
        if (int(e.idOffset), wall_ids) != expect:
            tc.die("after initialization() idOffset=%s wallIds=%s, expected %d and %s"
                   % (e.idOffset, wall_ids, expect[0], expect[1]))
        return wall_ids

    def cell_vertices(self, e):
        """Per cell id, the 4 vertex ids (contract ids) in Yade/CGAL storage order."""
        m = self.contract_id
        return [[m(int(v)) for v in e.getVertices(c)] for c in range(e.nCells())]


ENGINE_CLASSES = {"TwoPhaseFlowEngine": TwoPhaseFlowEngine, "UnsaturatedEngine": UnsaturatedEngine}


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


class CellStates:
    """Per-cell drainage states of a TwoPhaseFlowEngine read after each `invasion()`: the step each
    free (not Pcondition) cell first drained and first became trapped, the per-step counts, and
    the anomalies primary drainage should not show (counted, not fatal).

    `verts` are the cells' contract vertex ids (Scene.cell_vertices); the engine's
    `getCellPImposed` must agree with the cells' wall vertices (the reservoirs)."""

    def __init__(self, e, verts, n):
        self.verts = verts
        self.n = n
        nc = len(verts)
        pimposed = [bool(e.getCellPImposed(c)) for c in range(nc)]
        for c in range(nc):
            if pimposed[c] != (reservoir_of(verts[c], n) != "none"):
                tc.die("getCellPImposed(%d) disagrees with the cell's wall vertices %s" % (c, verts[c]))
        self.free = [c for c in range(nc) if not pimposed[c]]
        self.drained_step = [-1] * nc
        self.trapped_step = [-1] * nc
        self.rewetted = 0  # a drained cell found saturated again (not expected in primary drainage)
        self.untrapped = 0  # a trapped cell found not trapped again
        self.trapped_then_drained = 0
        self.trapped_nw_max = 0

    def read(self, e, step):
        """Record the states after the invasion of `step`; returns (n_drained, n_trapped)."""
        n_drained = n_trapped = n_trapped_nw = 0
        for c in self.free:
            sat = e.getCellSaturation(c)
            trap = bool(e.getCellIsTrapW(c))
            if sat == 0:
                n_drained += 1
                if self.drained_step[c] < 0:
                    self.drained_step[c] = step
                    if self.trapped_step[c] >= 0:
                        self.trapped_then_drained += 1
            elif self.drained_step[c] >= 0:
                self.rewetted += 1
            if trap:
                n_trapped += 1
                if self.trapped_step[c] < 0:
                    self.trapped_step[c] = step
            elif self.trapped_step[c] >= 0 and sat != 0:
                self.untrapped += 1
            if e.getCellIsTrapNW(c):
                n_trapped_nw += 1
        self.trapped_nw_max = max(self.trapped_nw_max, n_trapped_nw)
        return n_drained, n_trapped

    def drained_final(self):
        return sum(1 for c in self.free if self.drained_step[c] >= 0)

    def pore_states_csv(self):
        """`pore_states.csv` (the contract's columns plus Yade's cell id), sorted by vertex ids.
        Pcondition (reservoir) cells are never drained nor trapped: they stay -1."""
        rows = []
        for c, vs in enumerate(self.verts):
            k = sorted(vs)
            rows.append((k, "%d,%d,%d,%d,%d,%d,%s,%d" % (k[0], k[1], k[2], k[3], self.drained_step[c],
                                                       self.trapped_step[c], reservoir_of(vs, self.n), c)))
        rows.sort()
        return ("v0,v1,v2,v3,drained_step,trapped_step,reservoir,cell_id\n"
                + "".join(r + "\n" for _, r in rows))


def example_dem_engines(triax):
    """The DEM engines of Yade's drainage example around the stress controller `triax`:
    Cundall–Strack contacts between spheres and box walls, GlobalStiffnessTimeStepper (every 100
    iterations, safety 0.8), NewtonIntegrator with damping 0.4 (no gravity)."""
    return [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
            [Ip2_FrictMat_FrictMat_FrictPhys()],
            [Law2_ScGeom_FrictPhys_CundallStrack()],
        ),
        GlobalStiffnessTimeStepper(active=1, timeStepUpdateInterval=100, timestepSafetyCoefficient=0.8),
        triax,
        NewtonIntegrator(damping=0.4),
    ]
