#!/usr/bin/env python3
"""The extremes table of issue 13: packings rescaled, shifted, renumbered, lattices, wide PSDs
made by `twophase pack`, near-contacts, overlaps and two degenerate packings, each drained with
`twophase drain --profile both`; per case and profile the deviation from its reference case
(final sw, drained and trapped pore sets), the network checks of run.json, NaN/inf in the
outputs and the run time. Writes docs/extremes.md (or --doc FILE).

Usage: scripts/extremes.py [--bin target/release/twophase] [--work target/extremes]
       [--doc docs/extremes.md]
Run from the repository root (`make extremes`). Python 3 standard library only.
"""

import argparse
import csv
import json
import math
import os
import random
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def read_packing(path):
    spheres = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].split()
            if line:
                spheres.append(tuple(float(v) for v in line[:4]))
    return spheres


def write_packing(path, spheres, comment):
    with open(path, "w") as f:
        f.write(f"# {comment}\n")
        for x, y, z, r in spheres:
            f.write(f"{x!r} {y!r} {z!r} {r!r}\n")


def lattice(kind, spacing_factor, jitter, seed, r=1.0):
    """About 1000 spheres of radius r on an SC, FCC or HCP lattice whose nearest neighbours are
    2 r spacing_factor apart, each coordinate moved by a uniform jitter·r."""
    a = 2.0 * r * spacing_factor
    pts = []
    if kind == "sc":
        for i in range(10):
            for j in range(10):
                for k in range(10):
                    pts.append((i * a, j * a, k * a))
    elif kind == "fcc":
        c = a * math.sqrt(2.0)  # cube side of the conventional cell
        basis = [(0, 0, 0), (0.5, 0.5, 0), (0.5, 0, 0.5), (0, 0.5, 0.5)]
        for i in range(6):
            for j in range(6):
                for k in range(6):
                    for b in basis:
                        pts.append(((i + b[0]) * c, (j + b[1]) * c, (k + b[2]) * c))
    elif kind == "hcp":
        h = a * math.sqrt(2.0 / 3.0)
        for k in range(10):
            for j in range(10):
                for i in range(10):
                    x = a * (i + 0.5 * ((j + k) % 2))
                    y = a * math.sqrt(3.0) / 2.0 * (j + (k % 2) / 3.0)
                    pts.append((x, y, k * h))
    rng = random.Random(seed)
    out = []
    for p in pts:
        q = tuple(c + (rng.uniform(-1.0, 1.0) * jitter * r if jitter else 0.0) for c in p)
        out.append((q[0], q[1], q[2], r))
    return out


def count_pairs(spheres, lo, hi):
    """Pairs with gap/(r_i + r_j) in [lo, hi) (cell list)."""
    cell = 2.2 * max(s[3] for s in spheres)
    grid = {}
    for i, (x, y, z, r) in enumerate(spheres):
        grid.setdefault((int(x // cell), int(y // cell), int(z // cell)), []).append(i)
    n = 0
    for (cx, cy, cz), members in grid.items():
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for j in grid.get((cx + dx, cy + dy, cz + dz), []):
                        for i in members:
                            if i < j:
                                a, b = spheres[i], spheres[j]
                                d = math.dist(a[:3], b[:3])
                                g = (d - a[3] - b[3]) / (a[3] + b[3])
                                if lo <= g < hi:
                                    n += 1
    return n


def run(cmd, log):
    t = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    with open(log, "w") as f:
        f.write("$ " + " ".join(cmd) + "\n" + p.stdout + p.stderr)
    return p.returncode, time.time() - t, p.stderr


def profile_result(d, n_spheres, id_map):
    """Final sw, drained and trapped sets (sorted vertex quadruples in reference ids), checks,
    NaN/inf and time of the profile directory d."""
    res = {"ok": os.path.isfile(os.path.join(d, "run.json"))}
    if not res["ok"]:
        return res
    j = json.load(open(os.path.join(d, "run.json")))
    res["sw"] = j.get("final", {}).get("sw")
    res["checks"] = j.get("checks") or {}
    res["time"] = (j.get("timings") or {}).get("profile_s")
    drained, trapped = set(), set()
    with open(os.path.join(d, "pore_states.csv")) as f:
        for row in csv.DictReader(f):
            ids = []
            for k in ("v0", "v1", "v2", "v3"):
                v = int(row[k])
                ids.append(id_map[v] if v < n_spheres else v)
            key = tuple(sorted(ids))
            if int(row["drained_step"]) >= 0:
                drained.add(key)
            if int(row["trapped_step"]) >= 0:
                trapped.add(key)
    res["drained"], res["trapped"] = drained, trapped
    bad = 0
    token = re.compile(r"(?i)^-?(nan|inf|infinity)$")
    for name in os.listdir(d):
        path = os.path.join(d, name)
        if name == "pore_events.csv":
            # NaN is the contract's "never": trapping_pc of a pore not trapped, the invasion
            # pressures of a pore never invaded; any other non-finite value counts
            with open(path) as f:
                for row in csv.DictReader(f):
                    for k, v in row.items():
                        if not token.match(v or ""):
                            continue
                        if k == "trapping_pc" and row["trapped"] == "0":
                            continue
                        if k.startswith("invasion_") and row["invasion_event"] == "-1":
                            continue
                        bad += 1
        elif name.endswith(".csv") or name == "run.json":
            with open(path) as f:
                bad += len(re.findall(r"(?i)(?<![A-Za-z_])-?(nan|inf|infinity)(?![A-Za-z_])",
                                      f.read()))
    res["nonfinite"] = bad
    return res


def checks_text(c):
    items = [
        f"{k.replace('_', ' ')} {v}"
        for k, v in sorted(c.items())
        if isinstance(v, (int, float)) and not isinstance(v, bool) and v and k != "min_void_volume"
    ]
    if c.get("min_void_volume") is not None:
        items.append(f"min void {c['min_void_volume']:.3g}")
    return "; ".join(items) if items else "—"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/twophase"))
    ap.add_argument("--work", default=os.path.join(ROOT, "target/extremes"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs/extremes.md"))
    ap.add_argument("--no-pack-wide", action="store_true",
                    help="skip the 2000-sphere wide-PSD pack timings (scripts/pack_wide.sh)")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    start = time.time()
    base = read_packing(os.path.join(ROOT, "reference-data/n1000/packing.txt"))
    n = len(base)
    ident = list(range(n))
    cases = []  # (name, packing file, reference case or None, id map new->ref, note)

    def add(name, spheres, ref, id_map=None, note=""):
        path = os.path.join(a.work, name + ".txt")
        write_packing(path, spheres, f"extremes case {name}")
        cases.append((name, path, ref, id_map or list(range(len(spheres))), note))

    add("n1000", base, None, ident, "reference-data/n1000 (Yade's packing)")
    for s in (1e-6, 1e-3, 0.37, 1e3, 1e6):
        add(f"n1000 scale {s:g}", [tuple(v * s for v in p) for p in base], "n1000", ident)
    for t in (1e3, 1e6, 1e9):
        add(f"n1000 shift {t:g}", [(x + t, y + t, z + t, r) for x, y, z, r in base], "n1000", ident)
    perm = list(range(n))
    random.Random(13).shuffle(perm)  # new id k is old sphere perm[k]
    add("n1000 permuted", [base[perm[k]] for k in range(n)], "n1000", perm)
    add("n1000 overlaps 10 %", [(x, y, z, 1.05 * r) for x, y, z, r in base], "n1000", ident,
        "radii × 1.05: touching pairs overlap by 0.1 r")
    for kind in ("sc", "fcc", "hcp"):
        for label, f, jit in (("touching", 1.0, 0.0), ("gaps 1 %", 1.01, 0.0)):
            sph = lattice(kind, f, jit, 1)
            add(f"{kind} {label}", sph, f"{kind} {label} jitter 1e-9 a")
            lperm = list(range(len(sph)))
            random.Random(7).shuffle(lperm)
            add(f"{kind} {label} permuted", [sph[lperm[k]] for k in range(len(sph))],
                f"{kind} {label}", lperm)
            add(f"{kind} {label} jitter 1e-9 a", lattice(kind, f, 1e-9, 1), None)
            add(f"{kind} {label} jitter 1e-9 b", lattice(kind, f, 1e-9, 2),
                f"{kind} {label} jitter 1e-9 a", None, "another jitter: the spread")
    near = [(x, y, z, r * (1.0 - 1e-12)) for x, y, z, r in lattice("fcc", 1.0, 0.0, 1)]
    add("fcc gaps 1e-12 r", near, "fcc touching", None,
        f"{count_pairs(near, 0.0, 1e-11)} pairs at gap 1e-12·(r_i + r_j)")
    add("4 spheres", [(0, 0, 0, 1), (2.1, 0, 0, 1), (1.05, 1.9, 0, 1), (1.05, 0.6, 1.8, 1)], None,
        None, "a tetrahedron of unit spheres, gaps ~0.05–0.1")
    rng = random.Random(3)
    slab = [(2.05 * i + rng.uniform(0, 0.01), 2.05 * j + rng.uniform(0, 0.01),
             rng.uniform(0, 0.01), 1.0) for i in range(12) for j in range(12)]
    add("thin slab", slab, None, None, "one layer of 144 unit spheres (z jitter 0.01)")
    # radius ratios by twophase pack (1000 spheres by number at 1e5 Pa, 15°)
    for ratio in (1, 5, 20, 50):
        name = f"pack ratio {ratio}"
        path = os.path.join(a.work, f"pack-ratio-{ratio}", "packing.txt")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        psd = f"{1.0 / ratio:g},1:0,1"
        rc, dt, err = run([a.bin, "pack", "--n", "1000", "--psd", psd, "--psd-by-number",
                           "--stress", "100000", "--out", path],
                          os.path.join(a.work, f"pack-ratio-{ratio}.log"))
        note = f"`twophase pack --n 1000 --psd {psd} --psd-by-number --stress 100000`: {dt:.1f} s"
        if rc != 0:
            note += " — failed: " + err.strip().splitlines()[-1][:200]
        cases.append((name, path, None, list(range(1000)), note))

    results = {}
    rows = []
    for name, path, ref, id_map, note in cases:
        out = os.path.join(a.work, "runs", re.sub(r"[^A-Za-z0-9.-]+", "_", name))
        res = {"rc": None}
        if os.path.isfile(path):
            rc, dt, err = run([a.bin, "drain", "--packing", path, "--out", out, "--profile", "both"],
                              out + ".log")
            last = err.strip().splitlines()[-1] if err.strip() else ""
            count = len(read_packing(path))
            res = {"rc": rc, "wall": dt, "err": last,
                   "yade": profile_result(os.path.join(out, "yade"), count, id_map),
                   "exact": profile_result(os.path.join(out, "exact"), count, id_map)}
            res["warn"] = [line for line in err.splitlines() if "warning" in line.lower()]
        results[name] = res
        rows.append((name, ref, note))

    lines = []
    lines.append("# The extremes suite (issue 13): measured table\n")
    lines.append(
        "Made by `make extremes` (`scripts/extremes.py`: writes the packings into "
        "`target/extremes/`, runs `twophase drain --packing P --profile both` on each with the "
        "default schedule, reads `run.json`, `pore_states.csv` and `wrc.csv`; regenerate after any "
        "change to the geometry or the drainage). Each case is compared with its reference case "
        "(column *ref*): Δsw is the difference of the final sw, *drained Δ* and *trapped Δ* count "
        "the pores (matched by their sorted vertex ids, in the reference's sphere numbering) in "
        "one final set and not the other. *checks* lists the non-zero counts of run.json "
        "`checks` (the network validity report). *non-finite* counts `nan`/`inf` tokens in the "
        "CSV tables and run.json. *s* is the profile's time from run.json (`timings.profile_s`).\n"
    )
    lines.append(
        f"Generated {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} with "
        f"`{os.path.relpath(a.bin, ROOT) if a.bin.startswith(ROOT) else a.bin}` "
        f"(`git describe`: {git_describe()}), in {time.time() - start:.0f} s.\n"
    )
    lines.append("| case | ref | profile | final sw | Δsw | drained Δ | trapped Δ | checks | non-finite | s |")
    lines.append("|---|---|---|--:|--:|--:|--:|---|--:|--:|")
    notes = []
    for name, ref, note in rows:
        res = results[name]
        if res["rc"] is None:
            lines.append(f"| {name} | {ref or '—'} | — | not run | | | | | | |")
        for prof in ("yade", "exact"):
            if res["rc"] is None:
                break
            p = res[prof]
            if not p["ok"]:
                msg = res["err"].replace("|", "\\|")[:180]
                lines.append(f"| {name} | {ref or '—'} | {prof} | error (exit {res['rc']}): {msg} | | | | | | |")
                continue
            sw = p["sw"]
            dsw = dset = tset = ""
            if ref and results.get(ref, {}).get(prof, {}).get("ok"):
                q = results[ref][prof]
                dsw = f"{sw - q['sw']:.2e}" if sw is not None and q["sw"] is not None else "?"
                dset = str(len(p["drained"] ^ q["drained"]))
                tset = str(len(p["trapped"] ^ q["trapped"]))
            swt = f"{sw:.6f}" if isinstance(sw, float) else str(sw)
            t = f"{p['time']:.2f}" if p.get("time") is not None else ""
            lines.append(
                f"| {name} | {ref or '—'} | {prof} | {swt} | {dsw} | {dset} | {tset} | "
                f"{checks_text(p['checks'])} | {p['nonfinite']} | {t} |"
            )
        extra = [w for w in res.get("warn", [])
                 if "overlapping" not in w and "body radius exceeds" not in w
                 and "negative void volume" not in w]
        if note or extra:
            notes.append(f"- **{name}**: {note}" + (" " if note else "")
                         + (" Warnings: " + " / ".join(w.strip() for w in extra[:4]) if extra else ""))
    lines.append("\n## Notes per case\n")
    lines.extend(notes)
    if not a.no_pack_wide:
        p = subprocess.run([os.path.join(ROOT, "scripts/pack_wide.sh"), a.bin,
                            os.path.join(a.work, "pack_wide")], capture_output=True, text=True)
        lines.append("\n## `twophase pack` for wide PSDs (2000 spheres)\n")
        lines.append(
            "`scripts/pack_wide.sh` (run by `make extremes`): `twophase pack --n 2000 --psd D --porosity "
            "T [--psd-by-number]`, wall time on this machine (2 cores shared with other jobs: "
            f"load average {os.getloadavg()[0]:.1f} at the end of the run), the porosity reached in the "
            "interior region (run.json `porosity`; — when nothing was written) and the last stderr "
            "line. By mass, 2000 spheres of these PSDs hold only a few spheres near the largest "
            "diameter and fill a box one or two largest diameters wide: the interior region is then "
            "its middle largest diameter (or two thirds of the side; the pack warns), its porosity "
            "that of a few grains with the fines between them, denser than 0.34 even at 40° of "
            "friction — the default target is out of reach and the pack says so (stage, value "
            "reached, target) without writing anything; a target in reach is met.\n"
        )
        lines.append(p.stdout.strip())
        if p.returncode != 0:
            lines.append(f"\n(pack_wide.sh exit {p.returncode}: {p.stderr.strip()[-300:]})")
    with open(a.doc, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {a.doc} ({len(cases)} cases, {time.time() - start:.0f} s)")


def git_describe():
    try:
        return subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"],
                              capture_output=True, text=True).stdout.strip()
    except OSError:
        return "?"


if __name__ == "__main__":
    sys.exit(main())
