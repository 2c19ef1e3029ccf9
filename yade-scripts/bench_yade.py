# Time Yade's TwoPhaseFlowEngine on one packing: initialization() (triangulation + pore
# geometry) and the example's quasi-static drainage loop of STEPS invasion() calls, without any
# per-cell read-out.  Writes one JSON file, for `make bench` to print ratios against the Rust side.
#
#   PACKING=reference-data/bench40k/packing.txt OUT=bench-yade.json yade -x -n yade-scripts/bench_yade.py
#
# Environment: PACKING, OUT (a .json file) required; STEPS (150); the schedule variables of
# drainage.py (PC_START, PC_STEP, SURFACE_TENSION, NORM_LENGTH): step k uses the k-th value of
# numpy.arange(PC_START, ..., PC_STEP), i.e. the same pg values as drainage.py.

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import numpy
import twophase_common as tc
import twophase_yade as ty

ENV_NAMES = ["PACKING", "OUT", "LAYOUT", "STEPS", "PC_START", "PC_STEP", "SURFACE_TENSION", "NORM_LENGTH"]

t0 = time.perf_counter()
packing_path = tc.env_str("PACKING", required=True)
out = tc.env_str("OUT", required=True)
steps = tc.env_int("STEPS", 150)
if steps < 1:
    tc.die("STEPS=%d must be >= 1" % steps)
sched = tc.schedule_from_env()
t_read = time.perf_counter()
spheres = tc.read_packing(packing_path)
read_s = time.perf_counter() - t_read
tc.fill_norm_lengths(sched, spheres)
# same fill as numpy.arange(PC_START, PC_END, PC_STEP), just long enough for STEPS values
pgs = [float(v) for v in numpy.arange(sched["pc_start"], sched["pc_start"] + (steps + 0.5) * sched["pc_step"],
                                       sched["pc_step"])[:steps]]
gamma, L = sched["gamma"], sched["norm_length"]

t_scene = time.perf_counter()
layout = ty.choose_layout(len(spheres), tc.env_str("LAYOUT"))
scene = ty.Scene(spheres, layout)
n = scene.n
e = scene.make_engine([0, 0, -1e8, 0, 0, 0])
e.isPhaseTrapped = True
scene_s = time.perf_counter() - t_scene
print("scene built: %d bodies, %.3f s" % (n, scene_s), flush=True)
t_init = time.perf_counter()
e.initialization()
initialization_s = time.perf_counter() - t_init
print("initialization() %.3f s, %d cells" % (initialization_s, e.nCells()), flush=True)
scene.check_engine_ids(e)
e.surfaceTension = gamma

invasion_s = []
t_loop = time.perf_counter()
for pg in pgs:
    e.bndCondValue = [0, 0, (-1.0) * pg * gamma / L, 0, 0, 0]
    t_inv = time.perf_counter()
    e.invasion()
    invasion_s.append(time.perf_counter() - t_inv)
    if len(invasion_s) % 10 == 0:
        print("invasion() %d/%d, %.3f s so far" % (len(invasion_s), len(pgs), time.perf_counter() - t_loop), flush=True)
loop_s = time.perf_counter() - t_loop

result = {
    "program": "yade",
    "yade_version": tc.yade_version(),
    "cgal_version": tc.cgal_version(),
    "script": "yade-scripts/bench_yade.py",
    "packing": packing_path,
    "scene_layout": layout,
    "spheres": n,
    "cells": e.nCells(),
    "steps": steps,
    "pg_first": pgs[0],
    "pg_last": pgs[-1],
    "gamma": gamma,
    "norm_length": L,
    "final_sw": e.getSaturation(False),
    "timings": {
        "read_packing_s": read_s,
        "build_scene_s": scene_s,
        "initialization_s": initialization_s,
        "invasion_loop_s": loop_s,
        "invasion_total_s": sum(invasion_s),
        "invasion_mean_s": sum(invasion_s) / len(invasion_s),
        "invasion_max_s": max(invasion_s),
        "total_s": time.perf_counter() - t0,
    },
    "load_average": tc.load_average(),
    "threads": int(ty.O.numThreads),
    "command": tc.command_line(ENV_NAMES),
    "date": tc.now_utc(),
    "machine": tc.machine(),
}
tc.write_file_atomic(out, tc.write_json_text(result))
print("wrote %s: %d spheres, %d cells; initialization %.3f s; %d invasion() calls %.3f s (mean %.3f ms)"
      % (out, n, result["cells"], initialization_s, steps, loop_s, 1e3 * result["timings"]["invasion_mean_s"]))
