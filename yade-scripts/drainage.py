# Yade's quasi-static primary drainage with trapping on the rigid skeleton, with the schedule of
# the example drainage-2PFV-Yuan_and_Chareyre_2017.py (without its DEM relaxation), written as a
# twophase results directory: wrc.csv, pore_states.csv, run.json.
#
#   PACKING=packing.txt OUT=yade-drainage yade -x -n yade-scripts/drainage.py
#
# Environment: PACKING, OUT (required); PC_START (1e-5), PC_STEP (0.1), PC_END (15): the pg
# schedule numpy.arange(PC_START, PC_END, PC_STEP); SURFACE_TENSION gamma (10); NORM_LENGTH
# (default: the example's "meanDiameter" (r_max + r_min)/2, a radius); PC_NORM_LENGTH (default:
# the number-mean sphere diameter; pc_norm = pc * PC_NORM_LENGTH / gamma); ENGINE
# (TwoPhaseFlowEngine, default, or the example's UnsaturatedEngine).
#
# Per step: bndCondValue = [0,0,(-1.0)*pg*gamma/NORM_LENGTH,0,0,0] (P_w at ymin lowered, P_n at
# ymax = 0), invasion().  isPhaseTrapped = True.  Scene and ids as network.py (LAYOUT).

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc
import twophase_yade as ty

ENV_NAMES = ["PACKING", "OUT", "PC_START", "PC_STEP", "PC_END", "SURFACE_TENSION", "NORM_LENGTH",
             "PC_NORM_LENGTH", "ENGINE", "LAYOUT"]

t0 = time.perf_counter()
packing_path = tc.env_str("PACKING", required=True)
out = tc.env_str("OUT", required=True)
engine_class = tc.env_str("ENGINE", "TwoPhaseFlowEngine")
sched = tc.schedule_from_env()
spheres = tc.read_packing(packing_path)
tc.fill_norm_lengths(sched, spheres)
pgs = tc.schedule_values(sched)
if not pgs:
    tc.die("the schedule numpy.arange(%r, %r, %r) is empty" % (sched["pc_start"], sched["pc_end"], sched["pc_step"]))
gamma = sched["gamma"]
L = sched["norm_length"]
D = sched["pc_norm_length"]

results = tc.ResultsDir(out)
try:
    layout = ty.choose_layout(len(spheres), tc.env_str("LAYOUT"))
    scene = ty.Scene(spheres, layout)
    n = scene.n
    e, initialization_s = scene.drainage_engine(gamma, engine_class)

    nc = e.nCells()
    verts = scene.cell_vertices(e)
    cells = ty.CellStates(e, verts, n)
    wrc_rows = []
    invasion_s = []
    readout_s = 0.0
    for step, pg in enumerate(pgs):
        bnd = (-1.0) * pg * gamma / L  # exactly the example's expression
        pc = pg * gamma / L
        if bnd != -pc:
            tc.die("internal: (-1.0)*pg*gamma/L != -(pg*gamma/L) at pg=%r" % pg)
        e.bndCondValue = [0, 0, bnd, 0, 0, 0]
        t_inv = time.perf_counter()
        e.invasion()
        invasion_s.append(time.perf_counter() - t_inv)

        t_read = time.perf_counter()
        n_drained, n_trapped = cells.read(e, step)
        sw = e.getSaturation(False)
        sw_walls = e.getSaturation(True)
        readout_s += time.perf_counter() - t_read
        pc_norm = pc * D / gamma
        wrc_rows.append("%d,%s,%s,%s,%d,%d,%s,%s" % (step, tc.fmt(pc), tc.fmt(pc_norm), tc.fmt(sw), n_drained,
                                                    n_trapped, tc.fmt(pg), tc.fmt(sw_walls)))

    results.write("wrc.csv", "step,pc,pc_norm,sw,n_drained,n_trapped,pg,sw_with_walls\n"
                  + "".join(r + "\n" for r in wrc_rows))
    results.write("pore_states.csv", cells.pore_states_csv())
    inv_total = sum(invasion_s)
    run = {
        "program": "yade",
        "program_version": tc.yade_version(),
        "yade_version": tc.yade_version(),
        "cgal_version": tc.cgal_version(),
        "profile": "yade",
        "stage": "drainage",
        "script": "yade-scripts/drainage.py",
        "packing": packing_path,
        "packing_abs": os.path.abspath(packing_path),
        "scene_layout": layout,
        "engine": ty.engine_settings(e),
        "schedule": tc.schedule_json(sched, len(pgs)),
        "gamma": gamma,
        "norm_length": L,
        "pc_norm_length": D,
        "saturation": "sw = getSaturation(False): interior cells (no wall vertex, not Pcondition), "
                      "void-volume weighted; sw_with_walls = getSaturation(True)",
        "counts": {
            "spheres": n,
            "cells": nc,
            "pcondition_cells": nc - len(cells.free),
            "steps": len(pgs),
            "drained_final": cells.drained_final(),
            "trapped_final": int(wrc_rows and int(wrc_rows[-1].split(",")[5])),
        },
        "checks": {
            "rewetted_cell_steps": cells.rewetted,
            "untrapped_cell_steps": cells.untrapped,
            "trapped_then_drained_cells": cells.trapped_then_drained,
            "max_trapped_nw_cells": cells.trapped_nw_max,
        },
        "timings": {
            "initialization_s": initialization_s,
            "invasion_total_s": inv_total,
            "invasion_mean_s": inv_total / len(invasion_s),
            "invasion_max_s": max(invasion_s),
            "invasion_calls": len(invasion_s),
            "state_readout_total_s": readout_s,
            "total_s": time.perf_counter() - t0,
            "load_average": tc.load_average(),
            "invasion_s": invasion_s,
        },
        "command": tc.command_line(ENV_NAMES),
        "date": tc.now_utc(),
        "machine": tc.machine(),
    }
    results.write("run.json", tc.write_json_text(run))
    results.commit()
finally:
    results.abandon()
print("wrote %s: %d steps, final sw %s, initialization %.3f s, %d invasion() calls %.3f s (mean %.2f ms), "
      "state read-out %.3f s" % (out, len(pgs), wrc_rows[-1].split(",")[3], initialization_s, len(invasion_s),
                                 inv_total, 1e3 * inv_total / len(invasion_s), readout_s))
