#!/usr/bin/env python3
"""Translation study (issue 13): a packing shifted by +S on every axis, both profiles.

usage: scripts/translation.py BIN PACKING OUTDIR [SHIFT ...]   (default shifts 1e3 1e6 1e9)

The packing is first rounded to the grid of the largest shift ((x + S) - S in double), so every
shifted copy represents exactly the same geometry: whatever changes with the shift is the
program's arithmetic, not the input. For each profile and shift it prints the largest relative
deviation of the network's numbers (pores.csv volume, void_volume, body_radius; throats.csv
entry_radius; keyed by vertex ids) from the unshifted run, the number of pores whose drained or
trapped state differs (`drain`, events), and the warnings of run.json.
"""
import csv
import json
import subprocess
import sys
from pathlib import Path


def read_packing(path):
    rows = []
    for line in open(path):
        s = line.strip()
        if s and not s.startswith("#"):
            rows.append([float(x) for x in s.split()[:4]])
    return rows


def write_packing(path, rows, shift):
    with open(path, "w") as f:
        f.write(f"# shifted by {shift!r}\n")
        for x, y, z, r in rows:
            f.write(f"{x + shift!r} {y + shift!r} {z + shift!r} {r!r}\n")


def table(path, key_cols, cols):
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            k = tuple(sorted(int(row[c]) for c in key_cols))
            out[k] = [float(row[c]) for c in cols]
    return out


def max_rel(a, b, cols):
    dev = [0.0] * len(cols)
    missing = len(set(a) ^ set(b))
    for k in set(a) & set(b):
        for i in range(len(cols)):
            x, y = a[k][i], b[k][i]
            if x == y:
                continue
            d = abs(x - y) / max(abs(x), 1e-300)
            dev[i] = max(dev[i], d)
    return dev, missing


def states(path):
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            k = tuple(sorted(int(row[c]) for c in ("v0", "v1", "v2", "v3")))
            out[k] = (int(row["drained_step"]) >= 0, int(row["trapped_step"]) >= 0)
    return out


def run(binary, args):
    p = subprocess.run([binary] + args, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(args)}: {p.stderr}")
    return p.stderr


def main():
    binary, packing, outdir = sys.argv[1], sys.argv[2], Path(sys.argv[3])
    shifts = [float(s) for s in sys.argv[4:]] or [1e3, 1e6, 1e9]
    big = max(shifts)
    rows = [[(x + big) - big, (y + big) - big, (z + big) - big, r] for x, y, z, r in read_packing(packing)]
    outdir.mkdir(parents=True, exist_ok=True)
    pore_cols = ["volume", "void_volume", "body_radius"]
    for profile in ["yade", "exact"]:
        base = None
        for s in [0.0] + shifts:
            p = outdir / f"packing-{s:g}.txt"
            write_packing(p, rows, s)
            net = outdir / f"net-{profile}-{s:g}"
            dr = outdir / f"drain-{profile}-{s:g}"
            run(binary, ["network", "--packing", str(p), "--out", str(net), "--profile", profile])
            run(binary, ["drain", "--packing", str(p), "--out", str(dr), "--profile", profile])
            pores = table(net / "pores.csv", ["v0", "v1", "v2", "v3"], pore_cols)
            throats = table(net / "throats.csv", ["a", "b", "c"], ["entry_radius"])
            st = states(dr / "pore_states.csv")
            warnings = json.load(open(net / "run.json")).get("warnings", [])
            if base is None:
                base = (pores, throats, st)
                continue
            dp, mp = max_rel(base[0], pores, pore_cols)
            dt, mt = max_rel(base[1], throats, ["entry_radius"])
            moved = sum(1 for k in base[2] if st.get(k) != base[2][k])
            print(
                f"{profile} +{s:g}: max rel dev volume {dp[0]:.2e} void_volume {dp[1]:.2e} "
                f"body_radius {dp[2]:.2e} entry_radius {dt[0]:.2e}; pores not matched {mp}, "
                f"throats not matched {mt}; drained/trapped state moved {moved}; "
                f"warnings {[w for w in warnings if 'coordinates' in w]}"
            )


if __name__ == "__main__":
    main()
