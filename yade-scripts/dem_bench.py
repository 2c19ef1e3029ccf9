# Time one DEM iteration of Yade on a packing, in the scene benches/dem.rs times: spheres of the
# packing (FrictMat E=1.5e8, ks/kn=0.4, 30°, ρ=2600) in frictionless aabbWalls at the spheres'
# extents, all six walls servo-controlled to 1e5 Pa (TriaxialStressController, max_vel=10),
# GlobalStiffnessTimeStepper(interval 100, safety 0.8), NewtonIntegrator(damping=0.4) — the
# drainage example's engines. Writes one JSON file for `make bench` (scripts/bench_report.py).
#
#   PACKING=reference-data/n1000/packing.txt OUT=target/bench/yade-dem-n1000.json yade -x -n yade-scripts/dem_bench.py
#
# Environment: PACKING, OUT required; WARMUP (1000) iterations before timing, ITERS (2000) timed.
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc  # noqa: E402
import twophase_yade as ty  # noqa: E402

from yade import utils  # noqa: E402

packing = tc.env_str("PACKING", required=True)
out = tc.env_str("OUT", required=True)
warmup = tc.env_int("WARMUP", 1000)
iters = tc.env_int("ITERS", 2000)
spheres = tc.read_packing(packing)
O.materials.append(FrictMat(young=15e7, poisson=0.4, frictionAngle=0.5235987755982988, density=2600, label="spheres"))
O.materials.append(FrictMat(young=15e7, poisson=0.4, frictionAngle=0, density=0, label="frictionless"))
mn = Vector3(*[min(s[a] - s[3] for s in spheres) for a in range(3)])
mx = Vector3(*[max(s[a] + s[3] for s in spheres) for a in range(3)])
O.bodies.append(aabbWalls((mn, mx), thickness=0, material="frictionless"))
O.bodies.append([utils.sphere((s[0], s[1], s[2]), s[3], material="spheres") for s in spheres])
triax = TriaxialStressController(internalCompaction=False, goal1=-1e5, goal2=-1e5, goal3=-1e5, max_vel=10)
O.engines = ty.example_dem_engines(triax)
O.run(warmup, True)
wall0, cpu0 = time.perf_counter(), time.process_time()
O.run(iters, True)
wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
result = {
    "program": "yade",
    "yade_version": tc.yade_version(),
    "script": "yade-scripts/dem_bench.py",
    "command": tc.command_line(["PACKING", "OUT", "WARMUP", "ITERS"]),
    "date": tc.now_utc(),
    "machine": tc.machine(),
    "load_average": tc.load_average(),
    "spheres": len(spheres),
    "contacts": O.interactions.countReal(),
    "threads": O.numThreads,
    "warmup": warmup,
    "iterations": iters,
    "timings": {"dem_iteration_s": wall / iters, "dem_iteration_cpu_s": cpu / iters},
}
tc.write_file_atomic(out, tc.write_json_text(result))
print("yade DEM, %d spheres: %.3f ms per iteration (cpu %.3f ms), %d contacts" % (len(spheres), 1e3 * wall / iters, 1e3 * cpu / iters, result["contacts"]))
