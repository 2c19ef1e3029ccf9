#!/usr/bin/env python3
"""Per-column change of pores.csv between two network runs (keyed by the sorted vertex ids).

usage: scripts/compare_pores.py BEFORE/pores.csv AFTER/pores.csv
Prints, per column, the cells changed (relative change > 1e-12), the max and mean relative
change over them, and the negative void volumes of each side.
"""
import csv
import sys


def rd(p):
    return {tuple(sorted(int(r[c]) for c in ("v0", "v1", "v2", "v3"))): r for r in csv.DictReader(open(p))}


a, b = rd(sys.argv[1]), rd(sys.argv[2])
for col in ["volume", "void_volume", "body_radius"]:
    d = []
    for k in a:
        x, y = float(a[k][col]), float(b[k][col])
        if x != x or y != y:
            continue
        d.append(abs(x - y) / max(abs(x), 1e-300))
    ch = [x for x in d if x > 1e-12]
    print(f"{col}: {len(ch)} of {len(d)} cells changed; max {max(d):.3e}, mean over changed {sum(ch)/max(len(ch),1):.3e}")
for name, t in (("before", a), ("after", b)):
    neg = [float(r["void_volume"]) for r in t.values() if float(r["void_volume"]) < 0]
    print(f"{name}: {len(neg)} negative void volumes" + (f" (min {min(neg):.3e})" if neg else ""))
