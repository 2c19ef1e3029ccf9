#!/usr/bin/env python3
"""Why the converged pc step cannot be made 10x cheaper than Yade's protocol on large samples
(issue 16): the skeleton's response time, in DEM iterations, against the sample's height.

    scripts/response_times.py RUN_DIR ... [--doc docs/quasi-static.md]

For each coupled run (a results directory of `twophase run` under `converged` pc steps): the
spheres, the box height along the loaded axis (y) in number-mean diameters (the packing's
extents, the length of run.json `normalisation` when it is that mean), the median
half-response of the pc steps that responded (run.json per_step `half_response_iterations`
over the steps that did not stop at their first check), that per diameter of height, and the
floor those steps put on the run: a strain approaching its rest value exponentially has
covered 1 − tol of its increment after log2(1/tol) half-responses, so a step judged to `tol`
(the run's `strain_tolerance`) lasts at least that long (first-check steps: two samples). With --doc the table replaces the
one between the doc's `<!-- response-times table -->` markers; a RUN_DIR without run.json is
named below the table (the bench40k runs are not part of `make quasi-static`).
"""

import argparse
import json
import math
import os
import statistics
import sys

YADE_PROTOCOL = 150_000  # 150 pc steps of 1000 iterations


def equilibrium(run, d):
    """run.json `deformation.equilibrium` (the coupled runs' record)."""
    eq = (run.get("deformation") or {}).get("equilibrium")
    if not eq or "per_step" not in eq:
        raise SystemExit(f"{d}: run.json has no deformation.equilibrium.per_step (not a coupled run)")
    return eq


def height_in_diameters(packing, diameter):
    lo, hi = math.inf, -math.inf
    with open(packing) as f:
        for line in f:
            line = line.split("#", 1)[0].split()
            if len(line) < 4:
                continue
            y, r = float(line[1]), float(line[3])
            lo, hi = min(lo, y - r), max(hi, y + r)
    return (hi - lo) / diameter


def row(d):
    with open(f"{d}/run.json") as f:
        run = json.load(f)
    eq = equilibrium(run, d)
    ps = eq["per_step"]
    if not run["normalisation"]["length_is"].startswith("number-mean"):
        raise SystemExit(f"{d}: pc̄ is not normalised by the number-mean diameter")
    criterion = eq.get("steps", {}).get("criterion", {})
    if criterion.get("mode") != "converged":
        raise SystemExit(f"{d}: the pc steps are not `converged`")
    sample = criterion["sample_interval"]
    tol = criterion["strain_tolerance"]
    responded = [(h, i) for h, i, f in zip(ps["half_response_iterations"], ps["iterations"],
                                          ps["first_check"]) if not f]
    n_first = sum(1 for f in ps["first_check"] if f)
    half = statistics.median(h for h, _ in responded)
    height = height_in_diameters(run["packing"], run["normalisation"]["length"])
    total = sum(ps["iterations"])
    halves = math.log2(1.0 / tol)
    floor = len(responded) * halves * half + n_first * 2 * sample
    return {
        "run": d,
        "tol": tol,
        "spheres": run["counts"]["spheres"],
        "height": height,
        "half": half,
        "per_d": half / height,
        "responded": len(responded),
        "median_step": statistics.median(i for _, i in responded),
        "first": n_first,
        "total": total,
        "floor": floor,
        "ratio": YADE_PROTOCOL / total,
        "floor_ratio": YADE_PROTOCOL / floor,
    }


def table(rows):
    out = [
        "Floor: log2(1/strain_tolerance) half-responses a responding step (2.32 at 0.2), "
        "two samples a first-check step. Yade's protocol: 150,000 iterations.",
        "",
        "| run | strain_tolerance | spheres | height / D̄ | median half-response (iterations) | per D̄ of height | "
        "responding steps | their median iterations | first-check steps | step iterations | "
        "floor | Yade's protocol / run | Yade's protocol / floor |",
        "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|",
    ]
    for r in rows:
        out.append(
            f"| `{r['run']}` | {r['tol']:g} | {r['spheres']} | {r['height']:.1f} | {r['half']:.0f} | "
            f"{r['per_d']:.1f} | {r['responded']} | {r['median_step']:.0f} | {r['first']} | "
            f"{r['total']} | {r['floor']:.0f} | {r['ratio']:.1f}× | {r['floor_ratio']:.1f}× |")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--doc")
    a = ap.parse_args()
    present = [d.rstrip("/") for d in a.runs if os.path.exists(f"{d}/run.json")]
    missing = [d for d in a.runs if d.rstrip("/") not in present]
    if not present:
        sys.exit("none of the runs exists")
    text = table([row(d) for d in present])
    if missing:
        text += "\n\nNot run (no run.json): " + ", ".join(f"`{d}`" for d in missing) + "."

    print(text)
    if a.doc:
        begin, end = "<!-- response-times table -->", "<!-- end response-times table -->"
        with open(a.doc) as f:
            doc = f.read()
        i, j = doc.find(begin), doc.find(end)
        if i < 0 or j < i:
            sys.exit(f"{a.doc}: no {begin} … {end} markers")
        doc = doc[: i + len(begin)] + "\n" + text + "\n" + doc[j:]
        with open(a.doc, "w") as f:
            f.write(doc)


if __name__ == "__main__":
    main()
