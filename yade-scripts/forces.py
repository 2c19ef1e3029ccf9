# Yade's fluid forces on grains and walls (TwoPhaseFlowEngine.computeCapillaryForce(),
# docs/yade-2pfv.md §6) at chosen steps of the quasi-static drainage of drainage.py (rigid
# skeleton), written as a twophase results directory: forces.csv, run.json.
#
#   PACKING=packing.txt OUT=yade-forces FORCE_STEPS=0,40,50,60,149 yade -x -n yade-scripts/forces.py
#
# Environment: PACKING, OUT (required); FORCE_STEPS (comma-separated 0-based schedule steps,
# default "0,40,50,60,149"; the last step of the schedule is always allowed); GAUGE (`example`,
# the default: bndCondValue = [0,0,-pc,0,0,0], P_w = -pc at ymin and P_n = 0 at ymax, as
# drainage.py and Yade's example; `wetting-zero`: [0,0,0,pc,0,0], P_w = 0, P_n = pc); the schedule
# variables of drainage.py: PC_START, PC_STEP, PC_END, SURFACE_TENSION, NORM_LENGTH,
# PC_NORM_LENGTH; ENGINE; LAYOUT; CELL_PRESSURES=1 also writes cell_pressures.csv (debugging).
#
# The drainage is drainage.py's loop exactly (bndCondValue, invasion()), isPhaseTrapped = True.
# After invasion() at a listed step: computeCapillaryForce() (addForces=False), then fluidForce(id)
# for every sphere 0..N-1 and wall N..N+5 (contract ids; mapped for LAYOUT=walls-first).
#
# Yade's force routine has two code paths (TwoPhaseFlowEngine::computeFacetPoreForcesWithCache):
# the first call after initialization() (noCache) sums the per-facet contributions straight into
# the bodies and builds the per-cell "unit force vectors"; every later call sums unit·p over the
# cells.  The two differ in the last bits.  This script calls computeCapillaryForce() once right
# after initialization() so that every recorded step comes from the cached path (run.json says so).

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc
import twophase_yade as ty

ENV_NAMES = ["PACKING", "OUT", "FORCE_STEPS", "GAUGE", "PC_START", "PC_STEP", "PC_END", "SURFACE_TENSION",
             "NORM_LENGTH", "PC_NORM_LENGTH", "ENGINE", "LAYOUT", "CELL_PRESSURES"]
GAUGES = ("example", "wetting-zero")

t0 = time.perf_counter()
packing_path = tc.env_str("PACKING", required=True)
out = tc.env_str("OUT", required=True)
engine_class = tc.env_str("ENGINE", "TwoPhaseFlowEngine")
gauge = tc.env_str("GAUGE", "example")
if gauge not in GAUGES:
    tc.die("GAUGE=%r: expected one of %s" % (gauge, ", ".join(GAUGES)))
cell_pressures = tc.env_bool01("CELL_PRESSURES", False)
sched = tc.schedule_from_env()
spheres = tc.read_packing(packing_path)
tc.fill_norm_lengths(sched, spheres)
pgs = tc.schedule_values(sched)
if not pgs:
    tc.die("the schedule numpy.arange(%r, %r, %r) is empty" % (sched["pc_start"], sched["pc_end"], sched["pc_step"]))
steps_text = tc.env_str("FORCE_STEPS", "0,40,50,60,149")
force_steps = []
for item in steps_text.split(","):
    item = item.strip()
    try:
        k = int(item)
    except ValueError:
        tc.die("FORCE_STEPS=%r: %r is not an integer" % (steps_text, item))
    if not 0 <= k < len(pgs):
        tc.die("FORCE_STEPS=%r: step %d is outside the schedule's 0..%d" % (steps_text, k, len(pgs) - 1))
    if k in force_steps:
        tc.die("FORCE_STEPS=%r: step %d listed twice" % (steps_text, k))
    force_steps.append(k)
force_steps.sort()
gamma = sched["gamma"]
L = sched["norm_length"]
D = sched["pc_norm_length"]

results = tc.ResultsDir(out)
try:
    layout = ty.choose_layout(len(spheres), tc.env_str("LAYOUT"))
    scene = ty.Scene(spheres, layout)
    n = scene.n
    e, initialization_s = scene.drainage_engine(gamma, engine_class)
    # Build Yade's cache of unit force vectors now (see the header): the recorded calls then all
    # take the cached path.
    t_cache = time.perf_counter()
    e.computeCapillaryForce()
    cache_s = time.perf_counter() - t_cache

    nc = e.nCells()
    verts = scene.cell_vertices(e)
    present = set()
    for vs in verts:
        present.update(vs)
    # contract id -> Yade id
    if layout == "walls-first":
        yade_id = [i + 6 for i in range(n)] + list(range(6))
    else:
        yade_id = list(range(n + 6))
    hidden = [b for b in range(n + 6) if b not in present]

    rows = []
    totals = {}
    force_s = []
    pressure_rows = []
    sw_at = {}
    for step, pg in enumerate(pgs):
        pc = pg * gamma / L
        if gauge == "example":
            bnd = [0, 0, (-1.0) * pg * gamma / L, 0, 0, 0]  # exactly drainage.py's expression
        else:
            bnd = [0, 0, 0, pc, 0, 0]
        e.bndCondValue = bnd
        e.invasion()
        if step not in force_steps:
            continue
        t_f = time.perf_counter()
        e.computeCapillaryForce()
        force_s.append(time.perf_counter() - t_f)
        tot = [0.0, 0.0, 0.0]
        for b in range(n + 6):
            if b in hidden:
                f = (0.0, 0.0, 0.0)  # Yade's fluidForce would dereference a null vertex
            else:
                v = e.fluidForce(yade_id[b])
                f = (float(v[0]), float(v[1]), float(v[2]))
            for a in range(3):
                tot[a] += f[a]
            rows.append("%d,%d,%s,%s,%s" % (step, b, tc.fmt(f[0]), tc.fmt(f[1]), tc.fmt(f[2])))
        totals[step] = tot
        sw_at[step] = e.getSaturation(False)
        if cell_pressures:
            for c in range(nc):
                key = sorted(verts[c])
                pressure_rows.append("%d,%d,%d,%d,%d,%s" % (step, key[0], key[1], key[2], key[3],
                                                           tc.fmt(e.getCellPressure(c))))

    results.write("forces.csv", "step,body,fx,fy,fz\n" + "".join(r + "\n" for r in rows))
    if cell_pressures:
        results.write("cell_pressures.csv", "step,v0,v1,v2,v3,p\n" + "".join(r + "\n" for r in pressure_rows))
    gauge_text = {
        "example": "Yade's example gauge: bndCondValue = [0,0,(-1.0)*pg*gamma/NORM_LENGTH,0,0,0], i.e. "
                   "P_w = -pc at ymin (W reservoir) and P_n = 0 at ymax (NW reservoir); trapped W cells "
                   "p = P_n - trapCapP = -pc(trapping step)",
        "wetting-zero": "bndCondValue = [0,0,0,pg*gamma/NORM_LENGTH,0,0], i.e. P_w = 0 at ymin and P_n = pc at "
                        "ymax; trapped W cells p = pc - trapCapP",
    }[gauge]
    run = {
        "program": "yade",
        "program_version": tc.yade_version(),
        "yade_version": tc.yade_version(),
        "cgal_version": tc.cgal_version(),
        "profile": "yade",
        "stage": "forces",
        "script": "yade-scripts/forces.py",
        "packing": packing_path,
        "packing_abs": os.path.abspath(packing_path),
        "scene_layout": layout,
        "engine": ty.engine_settings(e),
        "schedule": tc.schedule_json(sched, len(pgs)),
        "gamma": gamma,
        "norm_length": L,
        "pc_norm_length": D,
        "gauge": gauge,
        "gauge_definition": gauge_text,
        "force_steps": force_steps,
        "forces": "computeCapillaryForce() (addForces=False, permanently=False) after invasion() at each "
                  "listed step; fluidForce(id) for spheres 0..N-1 and walls N..N+5 (xmin,xmax,ymin,ymax,"
                  "zmin,zmax); one computeCapillaryForce() right after initialization() builds Yade's cache, "
                  "so every recorded call takes the cached path (sum over cells of unitForceVectors * p)",
        "cache_path": "cached",
        "pc_at_steps": {str(k): pgs[k] * gamma / L for k in force_steps},
        "sw_at_steps": {str(k): sw_at[k] for k in force_steps},
        "total_force_at_steps": {str(k): totals[k] for k in force_steps},
        "counts": {
            "spheres": n,
            "cells": nc,
            "bodies": n + 6,
            "hidden_bodies": hidden,
            "steps": len(pgs),
            "force_steps": len(force_steps),
            "rows": len(rows),
        },
        "timings": {
            "initialization_s": initialization_s,
            "first_force_call_s": cache_s,
            "force_calls_s": force_s,
            "force_mean_s": sum(force_s) / len(force_s) if force_s else None,
            "total_s": time.perf_counter() - t0,
            "load_average": tc.load_average(),
        },
        "command": tc.command_line(ENV_NAMES),
        "date": tc.now_utc(),
        "machine": tc.machine(),
    }
    results.write("run.json", tc.write_json_text(run))
    results.commit()
finally:
    results.abandon()
print("wrote %s: forces at steps %s (%d rows), gauge %s, first call %.3f s, mean cached call %.4f s"
      % (out, ",".join(str(k) for k in force_steps), len(rows), gauge, cache_s,
         sum(force_s) / len(force_s) if force_s else 0.0))
