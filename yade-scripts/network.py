# Export Yade's 2PFV pore network (TwoPhaseFlowEngine.initialization()) of a packing as a
# twophase results directory: pores.csv, throats.csv, run.json.
#
#   PACKING=packing.txt OUT=yade-network yade -x -n yade-scripts/network.py
#
# Scene: spheres only, bodies 0..N-1 in file order; walls N..N+5 = xmin,xmax,ymin,ymax,zmin,zmax
# (idOffset = -1); bndCondIsPressure = [0,0,1,1,0,0]; boundaryUseMaxMin default (True).
# For N > 32767 the example's layout (wall bodies 0..5) with ids mapped back, see twophase_yade.py;
# LAYOUT=auto|spheres-only|walls-first.

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc
import twophase_yade as ty

ENV_NAMES = ["PACKING", "OUT", "LAYOUT"]

t0 = time.perf_counter()
packing_path = tc.env_str("PACKING", required=True)
out = tc.env_str("OUT", required=True)
spheres = tc.read_packing(packing_path)
results = tc.ResultsDir(out)
try:
    layout = ty.choose_layout(len(spheres), tc.env_str("LAYOUT"))
    scene = ty.Scene(spheres, layout)
    n = scene.n
    e = scene.make_engine([0, 0, -1e8, 0, 0, 0])  # the example's initial values
    t_init = time.perf_counter()
    e.initialization()
    initialization_s = time.perf_counter() - t_init
    scene.check_engine_ids(e)

    t_export = time.perf_counter()
    nc = e.nCells()
    verts = scene.cell_vertices(e)
    facets = ty.facet_map(verts)

    # --- pores ---------------------------------------------------------------------------
    pore_rows = []
    by_walls = {}
    by_res = {"none": 0, "W": 0, "NW": 0}
    pimposed_mismatch = []
    fictious_mismatch = []
    seen_vertices = set()
    for c in range(nc):
        vs = verts[c]
        seen_vertices.update(vs)
        key = sorted(vs)
        nw = sum(1 for v in vs if v >= n)
        res = ty.reservoir_of(vs, n)
        if bool(e.getCellPImposed(c)) != (res != "none"):
            pimposed_mismatch.append(c)
        if bool(e.getCellIsFictious(c)) != (nw > 0):
            fictious_mismatch.append(c)
        by_walls[nw] = by_walls.get(nw, 0) + 1
        by_res[res] += 1
        pore_rows.append((key, "%d,%d,%d,%d,%d,%s,%s,%s,%s,%d,%s" % (
            key[0], key[1], key[2], key[3], nw,
            tc.fmt(e.getCellVolume(c)), tc.fmt(e.getCellVoidVolume(c)),
            tc.fmt(e.getCellInSphereRadius(c)), res, c, " ".join(str(v) for v in vs))))
    if len(set(tuple(k) for k, _ in pore_rows)) != nc:
        tc.die("internal: two cells have the same vertex set")
    if pimposed_mismatch:
        tc.die("getCellPImposed disagrees with 'contains wall N+2 or N+3' on %d cells (first: %d)"
               % (len(pimposed_mismatch), pimposed_mismatch[0]))
    if fictious_mismatch:
        tc.die("getCellIsFictious disagrees with 'has a wall vertex' on %d cells (first: %d)"
               % (len(fictious_mismatch), fictious_mismatch[0]))
    pore_rows.sort()

    # --- throats -------------------------------------------------------------------------
    radius_lists = [list(e.getPoreThroatRadiusList(c)) for c in range(nc)]
    throat_rows = []
    hull_facets = 0
    asymmetric = 0
    neighbor_mismatch = 0
    by_method = {"msp": 0, "inscribed": 0}
    for key, sides in facets.items():
        if len(sides) == 1:
            hull_facets += 1
            continue
        (c1, j1), (c2, j2) = sides
        if int(e.getNeighbors(c1, True)[j1]) != c2 or int(e.getNeighbors(c2, True)[j2]) != c1:
            neighbor_mismatch += 1
        r1, r2 = radius_lists[c1][j1], radius_lists[c2][j2]
        if r1 != r2:
            asymmetric += 1
        # Yade stores the value computed from the larger cell id (docs/yade-2pfv.md §4.3)
        from_cell, j = (c1, j1) if c1 > c2 else (c2, j2)
        r = radius_lists[from_cell][j]
        method = "inscribed" if key[2] >= n else "msp"
        by_method[method] += 1
        throat_rows.append((key, "%d,%d,%d,%s,%s,%d" % (key[0], key[1], key[2], tc.fmt(r), method, from_cell)))
    throat_rows.sort()
    export_s = time.perf_counter() - t_export

    hidden = [i for i in range(n) if i not in seen_vertices]

    results.write("pores.csv", "v0,v1,v2,v3,n_walls,volume,void_volume,body_radius,reservoir,cell_id,cgal_vertices\n"
                  + "".join(row + "\n" for _, row in pore_rows))
    results.write("throats.csv", "a,b,c,entry_radius,method,from_cell\n"
                  + "".join(row + "\n" for _, row in throat_rows))
    run = {
        "program": "yade",
        "program_version": tc.yade_version(),
        "yade_version": tc.yade_version(),
        "cgal_version": tc.cgal_version(),
        "profile": "yade",
        "stage": "network",
        "script": "yade-scripts/network.py",
        "packing": packing_path,
        "packing_abs": os.path.abspath(packing_path),
        "scene_layout": layout,
        "engine": ty.engine_settings(e),
        "counts": {
            "spheres": n,
            "cells": nc,
            "throats": len(throat_rows),
            "hull_facets": hull_facets,
            "cells_by_n_walls": {str(k): by_walls[k] for k in sorted(by_walls)},
            "cells_by_reservoir": by_res,
            "throats_by_method": by_method,
            "hidden_spheres": len(hidden),
        },
        "checks": {
            "getCellPImposed_vs_walls_mismatch": len(pimposed_mismatch),
            "getCellIsFictious_vs_walls_mismatch": len(fictious_mismatch),
            "getNeighbors_vs_vertex_sets_mismatch": neighbor_mismatch,
            "asymmetric_throat_radii": asymmetric,
            "hidden_sphere_ids": hidden,
        },
        "timings": {
            "initialization_s": initialization_s,
            "export_s": export_s,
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
print("wrote %s: %d cells, %d throats, initialization %.3f s" % (out, nc, len(throat_rows), initialization_s))
