# Yade's coupled (hydro-mechanical) quasi-static drainage of a packing, the procedure of
# docs/coupled-protocol.md (the loop of the example drainage-2PFV-Yuan_and_Chareyre_2017.py after
# its packing stage), written as a twophase results directory: wrc.csv (with strain_yy),
# pore_states.csv, forces.csv, positions_start.txt, run.json.
#
#   PACKING=packing.txt OUT=yade-coupled nice yade -x -n yade-scripts/drainage_dem.py
#
# Environment: PACKING, OUT (required); FORCE_STEPS (0,40,45,50,55,60,80,100,149: the steps
# whose fluid forces go to forces.csv); CHECK (1000: DEM iterations between equilibrium checks
# during drainage, the example's); UNB_TOL (0.01: unbalanced force that ends a drainage step);
# PERTURB (0: every sphere coordinate is multiplied by 1 + PERTURB before the re-equilibration);
# STEPS (run only the first STEPS steps of the schedule, for quick tests); the schedule of
# drainage.py: PC_START (1e-5), PC_STEP (0.1), PC_END (15), SURFACE_TENSION (10), NORM_LENGTH
# ((r_max + r_min)/2, the example's "meanDiameter", a radius), PC_NORM_LENGTH (number-mean
# diameter); ENGINE (TwoPhaseFlowEngine, or the example's UnsaturatedEngine).
#
# Protocol (docs/coupled-protocol.md):
#  §1 scene: walls first (aabbWalls at the sphere extents, thickness 0, frictionless: bodies 0..5
#     = xmin..zmax), spheres 6..N+5 in file order; the example's engines; no gravity.
#  §2 isotropic settle at 1e5 Pa (200 iterations at a time until unbalanced < 0.001 and all six
#     wall stresses within 0.1 %), then the example's oedometer set-up (stressMask = 2, x/z walls
#     at zero strain rate, goal2 = current top stress, bottom wall off), O.run(1000), and the
#     reference strain eps0 = triax.strain[1] and top stress.
#  §3 network from the positions at that point (never rebuilt), TwoPhaseFlowEngine with
#     bndCondIsPressure = [0,0,1,1,0,0], isPhaseTrapped; per step bndCondValue[2] =
#     (-1.0)*pg*gamma/NORM_LENGTH, invasion(), computeCapillaryForce(), setPermF(fluidForce) on
#     every body (walls included), then O.run(CHECK) until unbalancedForce() < UNB_TOL.
# Ids are written as the contract's: spheres 0..N-1 (Yade body b -> b - 6), walls N..N+5.

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc  # noqa: E402
import twophase_yade as ty  # noqa: E402

from yade import utils  # noqa: E402

ENV_NAMES = ["PACKING", "OUT", "FORCE_STEPS", "CHECK", "UNB_TOL", "PERTURB", "STEPS", "PC_START", "PC_STEP",
             "PC_END", "SURFACE_TENSION", "NORM_LENGTH", "PC_NORM_LENGTH", "ENGINE"]

# docs/coupled-protocol.md §1-§2 (fixed by the protocol, not parameters)
YOUNG, POISSON, DENSITY, FRICTION_DEG = 15e7, 0.4, 2600.0, 30.0
CONFINING = -1e5
CHECK_ISO = 200          # iterations between the isotropic-settle checks (dem_check.py's settle)
ISO_UNB_TOL = 0.001      # unbalanced force of the isotropic settle
ISO_STRESS_TOL = 0.001   # relative wall-stress error of the isotropic settle
OEDO_ITERS = 1000        # the example's O.run(1000, True) before the reference strain
MAX_ITERS = 2000000      # give up (error) if an equilibrium takes more DEM iterations than this
F = tc.fmt

t_start = time.perf_counter()
load_start = tc.load_average()
packing_path = tc.env_str("PACKING", required=True)
out = tc.env_str("OUT", required=True)
engine_class = tc.env_str("ENGINE", "TwoPhaseFlowEngine")
CHECK = tc.env_int("CHECK", 1000)
UNB_TOL = tc.env_float("UNB_TOL", 0.01)
PERTURB = tc.env_float("PERTURB", 0.0)
STEPS = tc.env_int("STEPS", None)
force_steps_text = tc.env_str("FORCE_STEPS", "0,40,45,50,55,60,80,100,149")
if CHECK <= 0:
    tc.die("CHECK=%r must be > 0" % CHECK)
if UNB_TOL <= 0:
    tc.die("UNB_TOL=%r must be > 0" % UNB_TOL)
if STEPS is not None and STEPS <= 0:
    tc.die("STEPS=%r must be > 0" % STEPS)
if engine_class not in ty.ENGINE_CLASSES:
    tc.die("ENGINE=%r: expected one of %s" % (engine_class, ", ".join(sorted(ty.ENGINE_CLASSES))))
force_steps = []
if force_steps_text.strip().lower() != "none":
    for field in force_steps_text.split(","):
        try:
            force_steps.append(int(field))
        except ValueError:
            tc.die("FORCE_STEPS=%r: %r is not an integer step" % (force_steps_text, field))
force_steps = sorted(set(force_steps))

sched = tc.schedule_from_env()
spheres0 = tc.read_packing(packing_path)
tc.fill_norm_lengths(sched, spheres0)  # radii are not perturbed, so these are the packing's
pgs_all = tc.schedule_values(sched)
if not pgs_all:
    tc.die("the schedule numpy.arange(%r, %r, %r) is empty" % (sched["pc_start"], sched["pc_end"], sched["pc_step"]))
for s in force_steps:
    if not 0 <= s < len(pgs_all):
        tc.die("FORCE_STEPS=%r: step %d is outside the schedule's 0..%d" % (force_steps_text, s, len(pgs_all) - 1))
pgs = pgs_all[:STEPS] if STEPS is not None else pgs_all
gamma = sched["gamma"]
L = sched["norm_length"]
D = sched["pc_norm_length"]

# PERTURB: every coordinate multiplied by (1 + PERTURB) (docs/coupled-protocol.md §5); 0 leaves
# them bit-identical.
factor = 1.0 + PERTURB
spheres = [(x * factor, y * factor, z * factor, r) for (x, y, z, r) in spheres0]
n_changed = sum(1 for a, b in zip(spheres0, spheres) for k in range(3) if a[k] != b[k])


class CoupledScene(ty.Scene):
    """The example's layout (walls-first) with its materials: aabbWalls at the sphere extents,
    thickness 0, frictionless (bodies 0..5 = xmin, xmax, ymin, ymax, zmin, zmax), then the
    spheres (bodies 6..N+5, FrictMat 30 deg).  Id mapping and engine helpers from ty.Scene."""

    def __init__(self, spheres):
        if len(O.bodies) != 0:
            tc.die("internal: the scene is not empty (%d bodies)" % len(O.bodies))
        self.n = n = len(spheres)
        self.layout = "walls-first"
        self.offset = 6
        O.materials.append(FrictMat(young=YOUNG, poisson=POISSON, frictionAngle=math.radians(FRICTION_DEG),
                                    density=DENSITY, label="spheres"))
        O.materials.append(FrictMat(young=YOUNG, poisson=POISSON, frictionAngle=0, density=0, label="frictionless"))
        self.lo = [min(s[k] - s[3] for s in spheres) for k in range(3)]
        self.hi = [max(s[k] + s[3] for s in spheres) for k in range(3)]
        wall_ids = O.bodies.append(aabbWalls((Vector3(*self.lo), Vector3(*self.hi)), thickness=0, material="frictionless"))
        if list(wall_ids) != list(range(6)):
            tc.die("internal: wall body ids are not 0..5")
        ids = O.bodies.append([utils.sphere((x, y, z), r, material="spheres") for (x, y, z, r) in spheres])
        if list(ids) != list(range(6, 6 + n)):
            tc.die("internal: sphere body ids are not 6..%d" % (n + 5))
        for i, (x, y, z, r) in enumerate(spheres):
            b = O.bodies[i + 6]
            p = b.state.pos
            if (float(p[0]), float(p[1]), float(p[2]), float(b.shape.radius)) != (x, y, z, r):
                tc.die("internal: body %d does not hold the packing's sphere %d exactly" % (i + 6, i))

    def yade_id(self, contract_id):
        return contract_id - self.n if contract_id >= self.n else contract_id + 6


def wall_stresses(triax):
    """Normal stress on each wall, contract order xmin..zmax (Pa, negative = compression)."""
    return [float(triax.stress(k)[k // 2]) for k in range(6)]


def wall_planes():
    return [float(O.bodies[k].state.pos[k // 2]) for k in range(6)]


results = tc.ResultsDir(out)
try:
    scene = CoupledScene(spheres)
    n = scene.n
    triax = TriaxialStressController(internalCompaction=False, goal1=CONFINING, goal2=CONFINING, goal3=CONFINING,
                                     max_vel=10, label="triax")
    O.engines = ty.example_dem_engines(triax)
    if any(abs(float(g)) != 0.0 for g in O.engines[-1].gravity):
        tc.die("internal: gravity is not zero")

    # §2 isotropic: all six walls stress-controlled to CONFINING
    t_iso = time.perf_counter()
    while True:
        O.run(CHECK_ISO, True)
        unb_iso = unbalancedForce()
        err_iso = max(abs((CONFINING - s) / CONFINING) for s in wall_stresses(triax))
        if unb_iso < ISO_UNB_TOL and err_iso < ISO_STRESS_TOL:
            break
        if O.iter > MAX_ITERS:
            tc.die("isotropic settle: no equilibrium after %d iterations (unbalanced %g, stress error %g)"
                   % (O.iter, unb_iso, err_iso))
    iso = {
        "iterations": int(O.iter),
        "seconds": time.perf_counter() - t_iso,
        "unbalanced": float(unb_iso),
        "max_rel_stress_error": float(err_iso),
        "wall_stresses": wall_stresses(triax),
        "wall_planes": wall_planes(),
        "porosity": float(triax.porosity),
        "dt": float(O.dt),
    }

    # §2 oedometer set-up (the example's)
    t_oedo = time.perf_counter()
    it_oedo = O.iter
    triax.height0, triax.width0, triax.depth0 = triax.height, triax.width, triax.depth
    triax.stressMask = 2
    triax.goal1 = triax.goal3 = 0
    goal_top = triax.stress(3)[1]
    triax.goal2 = goal_top
    triax.wall_bottom_activated = False
    O.run(OEDO_ITERS, True)
    eps0 = float(triax.strain[1])
    stress0 = float(triax.stress(3)[1])
    oedo = {
        "height0": float(triax.height0), "width0": float(triax.width0), "depth0": float(triax.depth0),
        "goal_top": float(goal_top),
        "iterations": int(O.iter - it_oedo),
        "seconds": time.perf_counter() - t_oedo,
        "reference_strain_yy": eps0,
        "reference_strain": [float(e) for e in triax.strain],
        "reference_stress_yy": stress0,
        "wall_stresses": wall_stresses(triax),
        "wall_planes": wall_planes(),
        "unbalanced": float(unbalancedForce()),
        "porosity": float(triax.porosity),
        "dt": float(O.dt),
        "contacts": int(O.interactions.countReal()),
        "total_iterations": int(O.iter),
    }

    # positions at the moment the network is built (packing format, contract sphere order)
    pos_start = []
    for i in range(n):
        b = O.bodies[i + 6]
        pos_start.append((float(b.state.pos[0]), float(b.state.pos[1]), float(b.state.pos[2]), float(b.shape.radius)))
    planes = wall_planes()
    pos_lines = [
        "# sphere positions at the end of docs/coupled-protocol.md §2 (the network is built from them),",
        "# written by yade-scripts/drainage_dem.py",
        "# packing = %s" % packing_path,
        "# perturb = %s" % F(PERTURB),
        "# yade_version = %s" % tc.yade_version(),
        "# date = %s" % tc.now_utc(),
        "# iterations = %d  (isotropic %d + oedometer %d)" % (O.iter, iso["iterations"], oedo["iterations"]),
        "# wall planes (xmin xmax ymin ymax zmin zmax) = %s" % " ".join(F(p) for p in planes),
        "# reference strain_yy = %s  reference stress_yy = %s" % (F(eps0), F(stress0)),
        "# format x y z r (spheres only, ids 0..N-1 in packing-file order)",
    ]
    results.write("positions_start.txt", "\n".join(pos_lines) + "\n"
                  + "".join("%s %s %s %s\n" % tuple(F(v) for v in p) for p in pos_start))

    # §3 network, never rebuilt
    e, initialization_s = scene.drainage_engine(gamma, engine_class)

    nc = e.nCells()
    verts = scene.cell_vertices(e)
    cells = ty.CellStates(e, verts, n)
    wrc_rows = []
    force_rows = []
    max_force_sum = 0.0  # max |sum of fluidForce over all bodies| (not 0: hull facets are skipped)
    max_force_sum_rel = 0.0  # the same relative to the largest |fluidForce| of the step
    per = {k: [] for k in ("iterations", "invasion_s", "readout_s", "forces_s", "dem_s", "step_s", "unbalanced",
                           "dt", "contacts")}
    strain_check = 0.0  # max |triax.strain[1] - log(height/height0) from the wall positions now|
    for step, pg in enumerate(pgs):
        t_step = time.perf_counter()
        bnd = (-1.0) * pg * gamma / L  # exactly the example's expression
        pc = pg * gamma / L
        if bnd != -pc:
            tc.die("internal: (-1.0)*pg*gamma/L != -(pg*gamma/L) at pg=%r" % pg)
        e.bndCondValue = [0, 0, bnd, 0, 0, 0]
        t0 = time.perf_counter()
        e.invasion()
        per["invasion_s"].append(time.perf_counter() - t0)

        t0 = time.perf_counter()
        n_drained, n_trapped = cells.read(e, step)
        sw = e.getSaturation(False)
        sw_walls = e.getSaturation(True)
        per["readout_s"].append(time.perf_counter() - t0)

        t0 = time.perf_counter()
        e.computeCapillaryForce()
        for b in O.bodies:
            O.forces.setPermF(b.id, e.fluidForce(b.id))
        per["forces_s"].append(time.perf_counter() - t0)
        if step in force_steps:
            tot = [0.0, 0.0, 0.0]
            fmax = 0.0
            for cid in range(n + 6):
                f = e.fluidForce(scene.yade_id(cid))
                force_rows.append("%d,%d,%s,%s,%s" % (step, cid, F(f[0]), F(f[1]), F(f[2])))
                for k in range(3):
                    tot[k] += float(f[k])
                    fmax = max(fmax, abs(float(f[k])))
            max_force_sum = max(max_force_sum, max(abs(t) for t in tot))
            if fmax > 0:
                max_force_sum_rel = max(max_force_sum_rel, max(abs(t) for t in tot) / fmax)

        t0 = time.perf_counter()
        it0 = O.iter
        while True:
            O.run(CHECK, True)
            unb = unbalancedForce()
            if unb < UNB_TOL:
                break
            if O.iter - it0 > MAX_ITERS:
                tc.die("step %d: no equilibrium after %d iterations (unbalanced %g)" % (step, O.iter - it0, unb))
        per["dem_s"].append(time.perf_counter() - t0)
        per["iterations"].append(int(O.iter - it0))
        per["unbalanced"].append(float(unb))
        per["dt"].append(float(O.dt))
        per["contacts"].append(int(O.interactions.countReal()))

        strain1 = float(triax.strain[1])
        h_now = float(O.bodies[3].state.pos[1] - O.bodies[2].state.pos[1])
        strain_check = max(strain_check, abs(strain1 - math.log(h_now / float(triax.height0))))
        strain_yy = strain1 - eps0
        strain_example = strain1 - (-eps0)  # the example's triax.strain[1] - ei1 with ei1 = -strain[1]
        stress_yy = float(triax.stress(3)[1])
        pc_norm = pc * D / gamma
        wrc_rows.append(",".join([str(step), F(pc), F(pc_norm), F(sw), str(n_drained), str(n_trapped), F(strain_yy),
                                  F(stress_yy), F(sw_walls), str(per["iterations"][-1]), F(unb), F(pg),
                                  F(strain_example)]))
        per["step_s"].append(time.perf_counter() - t_step)
        print("step %3d pg %.5f sw %.6f strain_yy %.6e iterations %d (%.1f s)"
              % (step, pg, sw, strain_yy, per["iterations"][-1], per["step_s"][-1]))
        sys.stdout.flush()

    results.write("wrc.csv", "step,pc,pc_norm,sw,n_drained,n_trapped,strain_yy,stress_yy,sw_with_walls,iterations,"
                  "unbalanced,pg,strain_yy_example\n" + "".join(r + "\n" for r in wrc_rows))
    results.write("pore_states.csv", cells.pore_states_csv())
    results.write("forces.csv", "step,body,fx,fy,fz\n" + "".join(r + "\n" for r in force_rows))

    strains = [float(r.split(",")[6]) for r in wrc_rows]
    k_peak = max(range(len(strains)), key=lambda k: abs(strains[k]))
    run = {
        "program": "yade",
        "program_version": tc.yade_version(),
        "yade_version": tc.yade_version(),
        "yade_package": "yade %s (Debian)" % tc.dpkg_version("yade"),
        "cgal_version": tc.cgal_version(),
        "profile": "yade",
        "stage": "coupled-drainage",
        "script": "yade-scripts/drainage_dem.py",
        "protocol": "docs/coupled-protocol.md",
        "packing": packing_path,
        "packing_abs": os.path.abspath(packing_path),
        "scene_layout": "walls-first (aabbWalls bodies 0..5 = xmin..zmax, spheres 6..N+5; ids written as the "
                        "contract's: sphere body b -> b-6, wall k -> N+k)",
        "parameters": {
            "check": CHECK, "unb_tol": UNB_TOL, "perturb": PERTURB, "coordinates_changed_by_perturb": n_changed,
            "steps_requested": STEPS, "force_steps": force_steps,
            "check_iso": CHECK_ISO, "iso_unb_tol": ISO_UNB_TOL, "iso_stress_tol": ISO_STRESS_TOL,
            "confining": CONFINING, "oedometer_iterations": OEDO_ITERS, "max_iterations": MAX_ITERS,
        },
        "material": {"young": YOUNG, "poisson": POISSON, "density": DENSITY, "sphere_friction_deg": FRICTION_DEG,
                     "wall_friction_deg": 0.0, "wall_density": 0.0},
        "dem": {"damping": 0.4, "max_vel": 10, "timestep_safety": 0.8, "timestep_interval": 100, "gravity": [0, 0, 0],
                "strainDamping": float(triax.strainDamping), "stressDamping": float(triax.stressDamping),
                "computeStressStrainInterval": int(triax.computeStressStrainInterval),
                "threads": int(O.numThreads)},
        "isotropic": iso,
        "oedometer": oedo,
        "reference_strain_yy": eps0,
        "reference_stress_yy": stress0,
        "engine": ty.engine_settings(e),
        "schedule": tc.schedule_json(sched, len(pgs_all)),
        "gamma": gamma,
        "norm_length": L,
        "pc_norm_length": D,
        "strain": "strain_yy = triax.strain[1] - reference_strain_yy, triax.strain[1] = log(height/height0) "
                  "(height0 at the oedometer set-up), after the step's DEM relaxation; strain_yy_example = "
                  "triax.strain[1] + reference_strain_yy (the example's strain[1] - ei1, ei1 = -strain[1]); "
                  "stress_yy = triax.stress(3)[1]",
        "saturation": "sw = getSaturation(False): interior cells (no wall vertex, not Pcondition), "
                      "void-volume weighted; sw_with_walls = getSaturation(True)",
        "counts": {
            "spheres": n,
            "cells": nc,
            "pcondition_cells": nc - len(cells.free),
            "steps": len(pgs),
            "drained_final": cells.drained_final(),
            "trapped_final": int(wrc_rows[-1].split(",")[5]),
            "dem_iterations_drainage": sum(per["iterations"]),
            "dem_iterations_total": int(O.iter),
        },
        "summary": {
            "peak_step": k_peak, "peak_strain_yy": strains[k_peak],
            "peak_pc_norm": float(wrc_rows[k_peak].split(",")[2]),
            "final_strain_yy": strains[-1], "final_sw": float(wrc_rows[-1].split(",")[3]),
            "final_stress_yy": float(wrc_rows[-1].split(",")[7]),
        },
        "checks": {
            "rewetted_cell_steps": cells.rewetted,
            "untrapped_cell_steps": cells.untrapped,
            "trapped_then_drained_cells": cells.trapped_then_drained,
            "max_trapped_nw_cells": cells.trapped_nw_max,
            "max_abs_fluid_force_sum": max_force_sum,
            "max_rel_fluid_force_sum": max_force_sum_rel,
            "max_abs_strain_vs_wall_positions": strain_check,
        },
        "timings": {
            "isotropic_s": iso["seconds"],
            "oedometer_setup_s": oedo["seconds"],
            "initialization_s": initialization_s,
            "invasion_total_s": sum(per["invasion_s"]),
            "readout_total_s": sum(per["readout_s"]),
            "forces_total_s": sum(per["forces_s"]),
            "dem_total_s": sum(per["dem_s"]),
            "dem_iteration_mean_s": sum(per["dem_s"]) / max(1, sum(per["iterations"])),
            "total_s": time.perf_counter() - t_start,
            "load_average_start": load_start,
            "load_average_end": tc.load_average(),
        },
        "per_step": per,
        "command": tc.command_line(ENV_NAMES),
        "date": tc.now_utc(),
        "machine": tc.machine(),
    }
    results.write("run.json", tc.write_json_text(run))
    results.commit()
finally:
    results.abandon()
print("wrote %s: %d steps, final sw %s, peak strain_yy %s at step %d, final strain_yy %s; isotropic %d it %.1f s, "
      "drainage DEM %d it %.1f s, invasion %.2f s, total %.1f s"
      % (out, len(pgs), wrc_rows[-1].split(",")[3], F(strains[k_peak]), k_peak, F(strains[-1]), iso["iterations"],
         iso["seconds"], sum(per["iterations"]), sum(per["dem_s"]), sum(per["invasion_s"]),
         time.perf_counter() - t_start))
