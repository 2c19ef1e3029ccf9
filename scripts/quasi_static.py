#!/usr/bin/env python3
"""The quasi-static step's measurement (issue 16): the coupled n1000 drainage under each
equilibrium criterion, against a tight reference (the same run, every pc step run 4000
iterations at a time until the unbalanced force is below 1e-5) and against Yade's recorded run
(reference-data/n1000/yade-coupled). Writes the table of docs/quasi-static.md between its
markers, and a CSV beside the runs.

    scripts/quasi_static.py [--bin target/release/twophase] [--out target/quasi-static]
                            [--doc docs/quasi-static.md] [--only NAME ...] [--reuse]
                            [--packing FILE --tag TAG [--yade DIR]]

With --packing, the same scene drains another packing (`--set packing=FILE`) and the table goes
between the doc's `<!-- quasi-static table TAG -->` markers; Yade's columns are left out when
there is no recorded Yade coupled run for it (`--yade DIR`).

Metrics, per run A against a reference R (both on the same 150-step schedule, compared step by
step): peak ε_yy (the step of largest |ε_yy|) relative error |εA − εR|/|εR|; |Δpc̄| at the peak
(pc̄ of A's peak step minus pc̄ of R's); L2 = sqrt(Σ(εA − εR)² / Σ εR²) over the steps; |Δsw| =
the largest |swA − swR| over the steps. Cost: the DEM iterations of the pc steps (run.json
deformation.summary.iterations), the whole profile's wall time (run.json timings.profile_s) and
the steps that stopped at their first check.
"""

import argparse
import csv
import json
import math
import os
import random
import subprocess
import sys
import time

SCENE = "scenes/coupled-n1000.toml"
SCENE_PACKING = "reference-data/n1000/packing.txt"  # the scene's `packing`
YADE = "reference-data/n1000/yade-coupled"
COMMON = ["--set", "output.plots=false", "--set", "output.vtk=false"]


def step_set(**kv):
    out = []
    for k, v in kv.items():
        out += ["--set", f"deformation.step_equilibrium.{k}={v}"]
    return out


# Every exact row but `converged` (the exact profile's defaults as a user runs them) settles
# the oedometer set-up for 20,000 iterations and then until its strain has stayed put over as
# many (the set-up rings and creeps for a few thousand iterations: a pc step that starts during
# it records it as strain), so that all of them start the drainage from the same skeleton at
# rest, drain the same network (the exact profile's stabilisation) and differ by the pc steps'
# criterion only.
SETTLED = ["--set", "deformation.settle_iterations=20000"]



def START(k):
    """The first k pc steps run to `deformation.start_equilibrium` (the tight criterion)."""
    return ["--set", f"deformation.start_steps={k}"]


# name, profile, extra --set arguments, what the row is
RUNS = [
    ("tight", "exact",
     step_set(mode="fixed-checks", check_interval=4000, unbalanced_tolerance=1e-5) + SETTLED,
     "tight reference: fixed-checks, 4000 iterations a check, unbalanced < 1e-5"),
    ("tight2", "exact",
     step_set(mode="fixed-checks", check_interval=2000, unbalanced_tolerance=1e-5) + SETTLED,
     "a second tight run (2000 a check, unbalanced < 1e-5): the reference's own spread"),
    ("tight2-perturbed", "exact",
     step_set(mode="fixed-checks", check_interval=2000, unbalanced_tolerance=1e-5) + SETTLED,
     "`tight2` on the packing with every centre coordinate scaled by 1 + u, u within ±1e-12: the "
     "reference's chaos"),
    ("tight2-ds", "exact",
     step_set(mode="fixed-checks", check_interval=2000, unbalanced_tolerance=1e-5) + SETTLED
     + ["--set", "deformation.dem.density_scaling=true"],
     "`tight2` with density scaling (its set-up too): the density-scaled rows' own reference"),
    ("yade-protocol", "exact", step_set(mode="fixed-checks") + SETTLED,
     "Yade's protocol (fixed-checks, 1000 a check, unbalanced < 0.01)"),
    ("fixed-100", "exact", step_set(mode="fixed-checks", check_interval=100) + SETTLED,
     "fixed-checks, 100 a check"),
    ("converged", "exact", [], "converged, the exact profile's defaults (stabilisation too)"),
    ("conv-step", "exact", step_set(mode="converged") + SETTLED,
     "converged pc steps, default tolerances"),
    ("conv-step-no-first-check", "exact", step_set(mode="converged", first_check_stop="false")
     + SETTLED, "converged pc steps, first-check stop off"),
]
for tol in (0.1, 0.2, 0.3, 0.5):
    for w in (1, 2, 4):
        RUNS.append((f"conv-t{tol}-w{w}", "exact",
                     step_set(mode="converged", strain_tolerance=tol, window_response_times=w)
                     + SETTLED,
                     f"converged, strain_tolerance {tol}, window {w} response times"))
RUNS += [
    ("conv-t0.2-w1-damping0.2", "exact",
     step_set(mode="converged", strain_tolerance=0.2, window_response_times=1) + SETTLED
     + ["--set", "deformation.dem.damping=0.2"],
     "converged 0.2 / 1, DEM damping 0.2 (not 0.4)"),
    ("conv-t0.2-w1-damping0.7", "exact",
     step_set(mode="converged", strain_tolerance=0.2, window_response_times=1) + SETTLED
     + ["--set", "deformation.dem.damping=0.7"],
     "converged 0.2 / 1, DEM damping 0.7 (not 0.4)"),
    ("conv-t0.2-w1-density-scaling", "exact",
     step_set(mode="converged", strain_tolerance=0.2, window_response_times=1) + SETTLED
     + ["--set", "deformation.dem.density_scaling=true"],
     "converged 0.2 / 1, density scaling"),
    # the top wall's servo without its overshoot (stressDamping 0.9, about critical on n1000):
    # it changes the stabilisation too, so these rows have their own tight reference
    ("tight-sd0.9", "exact",
     step_set(mode="fixed-checks", check_interval=4000, unbalanced_tolerance=1e-5) + SETTLED
     + ["--set", "deformation.stress_damping=0.9"],
     "tight reference with the servo's stressDamping 0.9 (not 0.25)"),
    ("conv-sd0.9", "exact", step_set(mode="converged") + SETTLED
     + ["--set", "deformation.stress_damping=0.9"],
     "converged pc steps, default tolerances, stressDamping 0.9, against `tight-sd0.9`"),
    ("conv-sd0.9-t0.5-w2", "exact",
     step_set(mode="converged", strain_tolerance=0.5, window_response_times=2) + SETTLED
     + ["--set", "deformation.stress_damping=0.9"],
     "converged 0.5 / 2, stressDamping 0.9, against `tight-sd0.9`"),
    # the same servo against the table's own reference (bench40k: no tight-sd0.9 there)
    ("conv-step-sd0.9", "exact", step_set(mode="converged") + SETTLED
     + ["--set", "deformation.stress_damping=0.9"],
     "converged pc steps, default tolerances, stressDamping 0.9 (its set-up too)"),
    # the drainage's start: the first pc steps to the tight criterion (`start_steps`)
    ("conv-step-start3", "exact", step_set(mode="converged") + SETTLED + START(3),
     "converged pc steps, the first 3 to the tight criterion (`start_steps = 3`)"),
    ("conv-step-start6", "exact", step_set(mode="converged") + SETTLED + START(6),
     "converged pc steps, the first 6 to the tight criterion (`start_steps = 6`)"),
    ("conv-step-start3-c1000", "exact", step_set(mode="converged") + SETTLED + START(3)
     + ["--set", "deformation.start_equilibrium.check_interval=1000"],
     "converged pc steps, the first 3 at 1000 a check (unbalanced < 1e-5)"),
    ("converged-start3", "exact", START(3),
     "the exact profile's defaults with `start_steps = 3`"),
    # the strain's remaining motion extrapolated from the window's halves (`extrapolate`)
    ("conv-step-x", "exact", step_set(mode="converged", extrapolate="true") + SETTLED,
     "converged pc steps, default tolerances, the tail extrapolated (`extrapolate = true`)"),
    ("conv-t0.5-x", "exact",
     step_set(mode="converged", strain_tolerance=0.5, extrapolate="true") + SETTLED,
     "converged, strain_tolerance 0.5, the tail extrapolated"),
    ("conv-t1-x", "exact",
     step_set(mode="converged", strain_tolerance=1, extrapolate="true") + SETTLED,
     "converged, strain_tolerance 1, the tail extrapolated"),
    ("converged-x", "exact", step_set(extrapolate="true"),
     "the exact profile's defaults with the tail extrapolated"),
    # a larger time step: the safety factor on the global-stiffness estimate at its bound
    # (1: the step the stiffest body's contacts allow; its set-up too)
    ("conv-step-dt1", "exact", step_set(mode="converged") + SETTLED
     + ["--set", "deformation.dem.timestep_safety=1"],
     "converged pc steps, default tolerances, time-step safety 1 (not 0.8; its set-up too)"),
    ("converged-dt1", "exact", ["--set", "deformation.dem.timestep_safety=1"],
     "the exact profile's defaults with time-step safety 1 (not 0.8)"),
    ("converged-x-dt1", "exact", step_set(extrapolate="true")
     + ["--set", "deformation.dem.timestep_safety=1"],
     "the exact profile's defaults, the tail extrapolated, time-step safety 1"),
    ("converged-ds", "exact", ["--set", "deformation.dem.density_scaling=true"],
     "the exact profile's defaults with density scaling (its set-up too)"),
    # not in the Makefile's LEVERS: on bench40k it had not finished after 29 min (killed on
    # 2026-12-24; the other rows there took 1–3 min)
    ("conv-step-ds-dt1", "exact", step_set(mode="converged") + SETTLED
     + ["--set", "deformation.dem.density_scaling=true",
        "--set", "deformation.dem.timestep_safety=1"],
     "converged pc steps, density scaling and time-step safety 1"),
    ("conv-ds-t0.25", "exact", step_set(mode="converged", strain_tolerance=0.25) + SETTLED
     + ["--set", "deformation.dem.density_scaling=true"],
     "converged, strain_tolerance 0.25, density scaling"),
    ("conv-ds-t0.3", "exact", step_set(mode="converged", strain_tolerance=0.3) + SETTLED
     + ["--set", "deformation.dem.density_scaling=true"],
     "converged, strain_tolerance 0.3, density scaling"),
    ("conv-ds-t0.5-x", "exact",
     step_set(mode="converged", strain_tolerance=0.5, extrapolate="true") + SETTLED
     + ["--set", "deformation.dem.density_scaling=true"],
     "converged, strain_tolerance 0.5, the tail extrapolated, density scaling"),
    ("yade-profile", "yade", [], "yade profile, its default (fixed-checks)"),
    ("conv-yade-profile", "yade", step_set(mode="converged"),
     "yade profile with mode = converged"),
]


# rows measured against another reference than the table's (their set-up differs)
REFERENCE = {"conv-sd0.9": "tight-sd0.9", "conv-sd0.9-t0.5-w2": "tight-sd0.9"}

# rows run on a perturbed copy of the packing: the seed of the perturbation (each centre
# coordinate x becomes x·(1 + u), u uniform in [−1e-12, 1e-12]; radii and comments unchanged)
PERTURBED = {"tight2-perturbed": 12}

# --tight-end: the reference runs the schedule up to this end only, and every row is compared
# over the reference's steps (a row's first steps are the same bits whatever the schedule's
# end); so do the other tight rows (`tight`, `tight2`, `tight2-perturbed`: their cost is the
# reference's)
SHORT_REFERENCE = False

# the steps before the invasion (reference sw ≥ this): the strain curve is reproducible there,
# so its L2 measures the criterion's lag rather than the DEM's chaos
PRE_SW = 0.95


def gate(binary, d, yade_dir):
    """Yade's scatter gate (tolerances-coupled.toml) against Yade's recorded run: passed?"""
    r = subprocess.run([binary, "compare", yade_dir, d, "--tolerances",
                        "reference-data/n1000/tolerances-coupled.toml"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if r.returncode not in (0, 1):
        raise SystemExit(f"compare failed on {d}")
    return r.returncode == 0


def read_wrc(d):
    with open(os.path.join(d, "wrc.csv")) as f:
        rows = list(csv.DictReader(f))
    return [(float(r["pc_norm"]), float(r["sw"]), float(r["strain_yy"])) for r in rows]


def peak(w):
    k = max(range(len(w)), key=lambda i: abs(w[i][2]))
    return k, w[k][2], w[k][0]


def metrics(a, r):
    if len(a) > len(r) and SHORT_REFERENCE:
        a = a[:len(r)]  # the reference ran the schedule's first steps only (--tight-end)
    if len(a) != len(r):
        raise SystemExit(f"schedules differ: {len(a)} vs {len(r)} steps")
    _, pa, ca = peak(a)
    _, pr, cr = peak(r)
    num = sum((x[2] - y[2]) ** 2 for x, y in zip(a, r))
    den = sum(y[2] ** 2 for y in r)
    pre = [(x, y) for x, y in zip(a, r) if y[1] >= PRE_SW]
    pnum = sum((x[2] - y[2]) ** 2 for x, y in pre)
    pden = sum(y[2] ** 2 for _, y in pre)
    # the slope before the invasion: the mean strain increment per step from step 5 (past the
    # start) to the reference's last pre-invasion step, against the reference's
    last = max(k for k, y in enumerate(r) if y[1] >= PRE_SW)
    slope = (a[last][2] - a[5][2]) / (r[last][2] - r[5][2]) - 1 if last > 5 else float("nan")
    return {
        "slope_pre": slope,
        "l2_pre": math.sqrt(pnum / pden),
        "peak_err": abs(pa - pr) / abs(pr),
        "dpc": abs(ca - cr),
        "l2": math.sqrt(num / den),
        "dsw": max(abs(x[1] - y[1]) for x, y in zip(a, r)),
    }


def perturbed_packing(packing, seed, path):
    """`packing` with each centre coordinate scaled by 1 + u, u uniform in [−1e-12, 1e-12]
    (Python's `random`, seeded), written to `path`."""
    rng = random.Random(seed)
    with open(packing) as f, open(path, "w") as out:
        out.write(f"# {packing} with each centre coordinate x scaled by 1 + u, u uniform in "
                  f"[-1e-12, 1e-12] (scripts/quasi_static.py, seed {seed})\n")
        for line in f:
            t = line.strip()
            if not t or t.startswith("#"):
                out.write(line)
                continue
            x, y, z, r = (float(v) for v in t.split())
            x, y, z = (v * (1 + rng.uniform(-1e-12, 1e-12)) for v in (x, y, z))
            out.write(f"{x!r} {y!r} {z!r} {r!r}\n")


def run(binary, out, name, profile, extra, reuse, packing, end=None):
    d = os.path.join(out, name)
    if end is not None:
        extra = [*extra, "--set", f"schedule.end={end}"]
    if reuse and os.path.exists(os.path.join(d, "run.json")):
        return d
    if name in PERTURBED:
        path = os.path.join(out, f"{name}-packing.txt")
        perturbed_packing(packing or SCENE_PACKING, PERTURBED[name], path)
        packing = path
    where = ["--set", f"packing={json.dumps(os.path.abspath(packing))}"] if packing else []
    cmd = [binary, "run", SCENE, "--set", f"profile={profile}", *COMMON, *where, *extra, "--out", d]
    print("+", " ".join(cmd), file=sys.stderr, flush=True)
    t = time.time()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    print(f"  {time.time() - t:.1f} s", file=sys.stderr)
    return d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/twophase")
    ap.add_argument("--out", default="target/quasi-static")
    ap.add_argument("--doc", default="docs/quasi-static.md")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--reuse", action="store_true", help="keep runs already made")
    ap.add_argument("--packing", help="drain this packing instead of the scene's (n1000)")
    ap.add_argument("--tag", help="the doc's table marker for --packing")
    ap.add_argument("--yade", help="Yade's recorded coupled run of --packing, if any")
    ap.add_argument("--tight", default="tight",
                    help="the row that is the reference (default: tight; tight2 costs half)")
    ap.add_argument("--tight-end", type=float,
                    help="run the reference to this schedule.end only (the scene's units) and "
                    "compare every row over the reference's steps")
    a = ap.parse_args()
    if a.packing and not a.tag:
        raise SystemExit("--packing needs --tag (the doc's table markers)")
    yade_dir = a.yade if a.packing else YADE
    os.makedirs(a.out, exist_ok=True)
    wanted = set(a.only or [])
    wanted |= {REFERENCE[n] for n in wanted if n in REFERENCE}
    runs = [r for r in RUNS if not a.only or r[0] in wanted or r[0] == a.tight]
    global SHORT_REFERENCE
    SHORT_REFERENCE = a.tight_end is not None
    dirs = {n: run(a.bin, a.out, n, p, x, a.reuse, a.packing,
                   a.tight_end if n == a.tight or n.startswith("tight") else None)
            for n, p, x, _ in runs}
    tight = read_wrc(dirs[a.tight])
    yade = read_wrc(yade_dir) if yade_dir else None
    rows = []
    for n, p, _, what in runs:
        j = json.load(open(os.path.join(dirs[n], "run.json")))
        dfm = j["deformation"]
        eq = dfm.get("equilibrium", {}).get("steps", {})
        w = read_wrc(dirs[n])
        _, pk, pcn = peak(w)
        rows.append({
            "name": n, "profile": p, "what": what,
            "iterations": dfm["summary"]["iterations"],
            "stabilisation_iterations": dfm["stabilisation_iterations"],
            "first_check": eq.get("first_check_steps", 0),
            "wall_s": j["timings"]["profile_s"],
            "yade_gate": gate(a.bin, dirs[n], yade_dir) if yade else None,
            "peak": pk, "peak_pc_norm": pcn, "strain0": w[0][2],
            **{f"tight_{k}": v for k, v in metrics(
                w, read_wrc(dirs[REFERENCE[n]]) if n in REFERENCE else tight).items()},
            **{f"yade_{k}": v for k, v in (metrics(w, yade) if yade else
                                           dict.fromkeys(["slope_pre", "l2_pre", "peak_err", "dpc", "l2", "dsw"])).items()},
        })
    with open(os.path.join(a.out, "quasi-static.csv"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    lines = [
        f"Load while measuring: `{os.getloadavg()[0]:.2f}` (1-min load average at the end; 2 cores)."
        + (f" Packing `{a.packing}`." if a.packing else "")
        + (f" The reference (\"tight\" in the columns) is `{a.tight}`." if a.tight != "tight" else "")
        + (f" It ran the schedule to `schedule.end = {a.tight_end}` only ({len(tight)} steps, to"
           f" pc̄ {tight[-1][0]:.3f}): every row is compared over those steps."
           if a.tight_end is not None else ""),
    ]
    if a.reuse:
        lines.append("Run with `--reuse`: a row whose run existed was not run again, and its wall "
                     "time is that of the run that made it (under the load of then).")
    if yade:
        yade_it = sum(int(float(r["iterations"]))
                      for r in csv.DictReader(open(os.path.join(yade_dir, "wrc.csv"))))
        _, ypk, ypc = peak(yade)
        lines.append(
            f"Yade's recorded run: {yade_it} step iterations, peak ε_yy {ypk:.4e} at pc̄ {ypc:.3f}; "
            f"tight reference peak against it: {metrics(tight, yade)['peak_err'] * 100:.2f} %.")
    else:
        lines.append("No recorded Yade coupled run of this packing: the Yade columns are empty.")
    pct = lambda v: "—" if v is None else f"{v * 100:.2f} %"
    num = lambda v: "—" if v is None else f"{v:.3f}"
    lines += [
        "",
        "| run | profile | step iterations | first-check steps | wall s | ε_yy at step 0 | peak ε_yy | pc̄ at peak "
        "| peak err vs tight | Δpc̄ vs tight | L2 vs tight | L2 pre-invasion vs tight "
        "| pre-invasion slope vs tight | \\|Δsw\\| vs tight | peak err vs Yade | L2 vs Yade "
        "| Yade scatter gate |",
        "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['what']} (`{r['name']}`) | {r['profile']} | {r['iterations']} | {r['first_check']} "
            f"| {r['wall_s']:.2f} | {r['strain0']:.2e} | {r['peak']:.4e} | {r['peak_pc_norm']:.3f} "
            f"| {r['tight_peak_err'] * 100:.2f} % | {r['tight_dpc']:.3f} | {r['tight_l2']:.3f} "
            f"| {r['tight_l2_pre']:.4f} | {r['tight_slope_pre'] * 100:+.1f} % "
            f"| {r['tight_dsw']:.4f} | {pct(r['yade_peak_err'])} "
            f"| {num(r['yade_l2'])} | "
            f"{'—' if r['yade_gate'] is None else 'pass' if r['yade_gate'] else 'fail'} |")
    table = "\n".join(lines)
    print(table)
    if a.doc and os.path.exists(a.doc) and (not a.only or a.tag):
        text = open(a.doc).read()
        tag = f" {a.tag}" if a.tag else ""
        start, end = f"<!-- quasi-static table{tag} -->", f"<!-- end quasi-static table{tag} -->"
        i, k = text.index(start) + len(start), text.index(end)
        open(a.doc, "w").write(text[:i] + "\n" + table + "\n" + text[k:])


if __name__ == "__main__":
    main()
