# Make a sphere packing the way Yade's example
# examples/FluidCouplingPFV/drainage-2PFV-Yuan_and_Chareyre_2017.py does, and write it in the
# twophase packing format (one sphere per line `x y z r`, `#` header lines, floats as repr()).
#
#   N=1000 SEED=1 OUT=packing.txt yade -x -n yade-scripts/make_packing.py
#
# Environment:
#   N          number of spheres asked of makeCloud (required)
#   SEED       makeCloud seed (default 1)
#   OUT        output packing file (required)
#   COMPACT    1 (default): internal compaction to 1e5 Pa at 15 deg friction, then 30 deg and
#              stabilisation to unbalanced force < 0.001, as the example; 0: stop after makeCloud
#   BOX        edge length of the cubic box [0, BOX]^3 (default 10, the example's)
#   PSD_SCALE  factor applied to the example's psdSizes (default 1); e.g. 0.2 for a small
#              cloud in a unit box
#
# The file holds the spheres only (no walls), in Yade body order.

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc

from yade import pack, utils
from yade.wrapper import *  # noqa: F401,F403 (engines and materials; also injected by yade)

ENV_NAMES = ["N", "SEED", "OUT", "COMPACT", "BOX", "PSD_SCALE"]

t_start = time.perf_counter()
n_req = tc.env_int("N", required=True)
seed = tc.env_int("SEED", 1)
out = tc.env_str("OUT", required=True)
compact = tc.env_bool01("COMPACT", True)
box = tc.env_float("BOX", 10.0)
psd_scale = tc.env_float("PSD_SCALE", 1.0)
if n_req < 4:
    tc.die("N=%d: a packing needs at least 4 spheres" % n_req)
if box <= 0 or psd_scale <= 0:
    tc.die("BOX and PSD_SCALE must be > 0")

# --- the example's PSD (sizes are diameters; distributeMass) -------------------------------
psd_sizes_example = [.599, 0.6, 0.849, 0.85, 1.0, 1.40]
psd_cumm = [0., 0.35, 0.35, 0.70, .70, 1.]
psd_sizes = [s * psd_scale for s in psd_sizes_example]
compFricDegree = 15.0
finalFricDegree = 30.0
confiningS = -1e5

sp = pack.SpherePack()
mn, mx = Vector3(0, 0, 0), Vector3(box, box, box)
n_cloud = sp.makeCloud(minCorner=mn, maxCorner=mx, psdSizes=psd_sizes, psdCumm=psd_cumm,
                       distributeMass=True, num=n_req, seed=seed)
print("makeCloud placed %d spheres (asked %d)" % (len(sp), n_req))
sys.stdout.flush()

O.materials.append(FrictMat(young=15e7, poisson=.4, frictionAngle=math.radians(compFricDegree),
                            density=2600, label='spheres'))
O.materials.append(FrictMat(young=15e7, poisson=.4, frictionAngle=0, density=0, label='frictionless'))
walls = utils.aabbWalls((mn, mx), thickness=0, material='frictionless')
wallIds = O.bodies.append(walls)
sphereIds = O.bodies.append([utils.sphere(center, rad, material='spheres') for center, rad in sp])

iters_compaction = 0
iters_stabilisation = 0
triax = None
if compact:
    triax = TriaxialStressController(internalCompaction=True, goal1=confiningS, goal2=confiningS,
                                     goal3=confiningS, max_vel=10, label="triax")
    newton = NewtonIntegrator(damping=0.4)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
            [Ip2_FrictMat_FrictMat_FrictPhys()],
            [Law2_ScGeom_FrictPhys_CundallStrack()]
        ),
        GlobalStiffnessTimeStepper(active=1, timeStepUpdateInterval=100, timestepSafetyCoefficient=0.8),
        triax,
        newton
    ]
    # internal compaction (the example's first loop)
    while 1:
        O.run(1000, True)
        unb = utils.unbalancedForce()
        if O.iter % 10000 == 0:
            print("compaction iter %d unbalanced %.4g meanStress %.6g" % (O.iter, unb, triax.meanStress))
            sys.stdout.flush()
        if unb < 0.01 and abs(triax.goal1 - triax.meanStress) / abs(triax.goal1) < 0.001:
            break
    iters_compaction = O.iter
    # new equilibrium at the final friction, sphere sizes fixed (the example's second loop)
    triax.internalCompaction = False
    utils.setContactFriction(math.radians(finalFricDegree))
    while 1:
        O.run(1000, True)
        unb = utils.unbalancedForce()
        if (O.iter - iters_compaction) % 10000 == 0:
            print("stabilisation iter %d unbalanced %.4g meanStress %.6g" % (O.iter, unb, triax.meanStress))
            sys.stdout.flush()
        if unb < 0.001 and abs(triax.goal1 - triax.meanStress) / abs(triax.goal1) < 0.001:
            break
    iters_stabilisation = O.iter - iters_compaction

# --- collect spheres in body order ----------------------------------------------------------
spheres = []
for i in sphereIds:
    b = O.bodies[i]
    p = b.state.pos
    spheres.append((float(p[0]), float(p[1]), float(p[2]), float(b.shape.radius)))
n = len(spheres)

# box from the wall bodies (thickness 0, so each wall position is its plane)
wpos = [O.bodies[i].state.pos for i in wallIds]
box_lo = (float(wpos[0][0]), float(wpos[2][1]), float(wpos[4][2]))
box_hi = (float(wpos[1][0]), float(wpos[3][1]), float(wpos[5][2]))
box_volume = (box_hi[0] - box_lo[0]) * (box_hi[1] - box_lo[1]) * (box_hi[2] - box_lo[2])
solid = sum(4.0 / 3.0 * math.pi * s[3] ** 3 for s in spheres)
porosity_box = 1.0 - solid / box_volume
radii = [s[3] for s in spheres]
r_min, r_max = min(radii), max(radii)
mean_diam = 2.0 * sum(radii) / n
elapsed = time.perf_counter() - t_start

header = [
    "twophase packing, made by yade-scripts/make_packing.py (Yade example drainage-2PFV-Yuan_and_Chareyre_2017.py recipe)",
    "N = %d (asked %d)" % (n, n_req),
    "seed = %d" % seed,
    "yade_version = %s" % tc.yade_version(),
    "date = %s" % tc.now_utc(),
    "command = %s" % tc.command_line(ENV_NAMES),
    "compact = %d" % int(compact),
    "psd_sizes (diameters) = %s  psd_cumm = %s  distributeMass = True  psd_scale = %s" % (
        " ".join(tc.fmt(s) for s in psd_sizes), " ".join(tc.fmt(c) for c in psd_cumm), tc.fmt(psd_scale)),
    "makeCloud box = [0, %s]^3" % tc.fmt(box),
    "final box (wall planes) lo = %s  hi = %s" % (" ".join(tc.fmt(v) for v in box_lo), " ".join(tc.fmt(v) for v in box_hi)),
    "porosity = %s  (1 - sum(4/3 pi r^3) / box volume, wall planes)" % tc.fmt(porosity_box),
]
if compact:
    header += [
        "triax.porosity = %s" % tc.fmt(triax.porosity),
        "compaction: FrictMat young=15e7 poisson=0.4 density=2600; internal compaction to %s Pa at %s deg, "
        "then %s deg and unbalanced force < 0.001" % (tc.fmt(-confiningS), tc.fmt(compFricDegree), tc.fmt(finalFricDegree)),
        "iterations: compaction %d, stabilisation %d; final unbalanced force %s; meanStress %s" % (
            iters_compaction, iters_stabilisation, tc.fmt(utils.unbalancedForce()), tc.fmt(triax.meanStress)),
    ]
header += [
    "r_min = %s  r_max = %s  (r_max + r_min)/2 = %s  number-mean diameter = %s" % (
        tc.fmt(r_min), tc.fmt(r_max), tc.fmt((r_max + r_min) / 2.0), tc.fmt(mean_diam)),
    "wall_clock_s = %.3f" % elapsed,
    "format x y z r (spheres only, in Yade body order; walls not included)",
]
lines = ["# " + h for h in header]
lines += ["%s %s %s %s" % tuple(tc.fmt(v) for v in s) for s in spheres]
tc.write_file_atomic(out, "\n".join(lines) + "\n")
print("wrote %s: %d spheres, porosity %.6f, %.1f s" % (out, n, porosity_box, elapsed))
