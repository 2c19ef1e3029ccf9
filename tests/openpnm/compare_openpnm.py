#!/usr/bin/env python3
"""Compare `twophase drain --convention openpnm --profile exact` with OpenPNM 3.6's
InvasionPercolation + apply_trapping, pore by pore.

Not run by CI. Needs `pip install "openpnm==3.6.*"` and a built binary
(`cargo build --release`; or set TWOPHASE=/path/to/twophase).

For each network (a 25^3 cubic lattice and a Delaunay network of random points, both >= 10k
pores) and each kind of entry pressures (distinct random floats; the same rounded to 2 digits,
which makes ties), it:
  1. builds the network in OpenPNM, sets inlets (x-min face) and outlets (x-max face), runs
     InvasionPercolation, keeps the trap-free invasion sequence, then runs apply_trapping;
  2. exports pores.csv (id,volume,is_inlet,is_outlet) and throats.csv (id,pore1,pore2,
     entry_pressure) with shortest round-trip floats;
  3. runs twophase and reads pore_events.csv;
  4. compares the invasion order of the pores that neither code traps (OpenPNM's sequence is the
     trap-free one with trapped pores removed, so the relative order must be identical), the
     trapped sets (interior pores; OpenPNM can also flag inlets, reported separately) and the
     per-pore invasion pressure (the entry pressure of the filling throat).

Usage: compare_openpnm.py [--seed N] [--keep DIR]
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import openpnm as op

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def build(kind, rng):
    if kind == "cubic":
        pn = op.network.Cubic(shape=[25, 25, 25])
        x = pn.coords[:, 0]
        inlets = np.where(x == x.min())[0]
        outlets = np.where(x == x.max())[0]
    else:
        np.random.seed(int(rng.integers(2**31)))  # Delaunay draws its points from np.random
        pn = op.network.Delaunay(points=12000, shape=[1, 1, 1])
        x = pn.coords[:, 0]
        inlets = np.where(x < 0.04)[0]
        outlets = np.where(x > 0.96)[0]
    return pn, inlets, outlets


def entry_pressures(nt, rng, ties):
    e = 1000.0 + 9000.0 * rng.random(nt)
    if ties:
        e = np.round(e, -2)  # 91 distinct values: many ties
    return e


def openpnm_rank(entry):
    """OpenPNM's own tie-break: the rank of each throat in np.argsort(entry) (its heap key)."""
    order = np.zeros(len(entry), np.int64)
    order[np.argsort(entry, axis=0)] = np.arange(len(entry))
    return order.astype(float)


def run_openpnm(pn, entry, inlets, outlets):
    phase = op.phase.Phase(network=pn)
    phase["throat.entry_pressure"] = entry
    ip = op.algorithms.InvasionPercolation(network=pn, phase=phase)
    ip.set_inlet_BC(pores=inlets)
    t0 = time.perf_counter()
    ip.run()
    t_ip = time.perf_counter() - t0
    seq_free = np.array(ip["pore.invasion_sequence"], dtype=np.int64)
    pressure = np.array(ip["pore.invasion_pressure"], dtype=float)
    ip.set_outlet_BC(pores=outlets)
    t0 = time.perf_counter()
    ip.apply_trapping()
    t_trap = time.perf_counter() - t0
    trapped = np.array(ip["pore.trapped"], dtype=bool)
    return seq_free, pressure, trapped, t_ip, t_trap


def export(d, pn, volume, entry, inlets, outlets):
    inl = np.zeros(pn.Np, bool)
    inl[inlets] = True
    out = np.zeros(pn.Np, bool)
    out[outlets] = True
    with open(os.path.join(d, "pores.csv"), "w") as f:
        f.write("id,volume,is_inlet,is_outlet\n")
        for i in range(pn.Np):
            f.write(f"{i},{float(volume[i])!r},{int(inl[i])},{int(out[i])}\n")
    conns = pn["throat.conns"]
    with open(os.path.join(d, "throats.csv"), "w") as f:
        f.write("id,pore1,pore2,entry_pressure\n")
        for t in range(pn.Nt):
            f.write(f"{t},{conns[t, 0]},{conns[t, 1]},{float(entry[t])!r}\n")


def run_twophase(net_dir, out_dir):
    exe = os.environ.get("TWOPHASE", os.path.join(REPO, "target", "release", "twophase"))
    cmd = [exe, "drain", "--network", net_dir, "--out", out_dir,
           "--profile", "exact", "--convention", "openpnm", "--schedule", "events"]
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if res.returncode != 0:
        sys.exit(f"twophase failed: {res.stderr}")
    return res.stdout.strip(), wall


def read_pore_events(path, np_):
    event = np.full(np_, -1, np.int64)
    trapped = np.zeros(np_, bool)
    pressure = np.full(np_, np.nan)
    with open(path) as f:
        header = f.readline().strip().split(",")
        col = {h: i for i, h in enumerate(header)}
        for line in f:
            v = line.strip().split(",")
            i = int(v[col["id"]])
            event[i] = int(v[col["invasion_event"]])
            trapped[i] = v[col["trapped"]] == "1"
            pressure[i] = float(v[col["invasion_pressure"]])
    return event, trapped, pressure


def compare(kind, ties, seed, keep, ranked=False):
    rng = np.random.default_rng(seed)
    pn, inlets, outlets = build(kind, rng)
    entry = entry_pressures(pn.Nt, rng, ties)
    volume = 0.5 + rng.random(pn.Np)
    seq_free, op_pressure, op_trapped, t_ip, t_trap = run_openpnm(pn, entry, inlets, outlets)
    # ranked: give twophase OpenPNM's tie-break, the argsort rank as entry pressure
    rank = openpnm_rank(entry)
    entry_for_tp = rank if ranked else entry

    d = keep or tempfile.mkdtemp(prefix=f"tp-{kind}-")
    net_dir = os.path.join(d, "network")
    out_dir = os.path.join(d, "out")
    os.makedirs(net_dir, exist_ok=True)
    export(net_dir, pn, volume, entry_for_tp, inlets, outlets)
    summary, wall = run_twophase(net_dir, out_dir)
    tp_event, tp_trapped, tp_pressure = read_pore_events(os.path.join(out_dir, "pore_events.csv"), pn.Np)

    is_inlet = np.zeros(pn.Np, bool)
    is_inlet[inlets] = True
    interior = ~is_inlet
    # trapped sets (interior pores; outlets are never trapped by either code)
    op_t = op_trapped & interior
    agree_trap = np.sum(op_t == tp_trapped)
    n_op_trapped_inlets = int(np.sum(op_trapped & is_inlet))
    # invasion order of the pores that both invade
    both = interior & ~op_t & ~tp_trapped & (seq_free > 0) & (tp_event >= 0)
    idx = np.where(both)[0]
    op_order = idx[np.argsort(seq_free[idx], kind="stable")]
    tp_order = idx[np.argsort(tp_event[idx], kind="stable")]
    same_pos = int(np.sum(op_order == tp_order))
    first_diff = next((k for k in range(len(idx)) if op_order[k] != tp_order[k]), None)
    if ranked:
        # map each rank back to the entry pressure of that throat
        by_rank = np.empty(pn.Nt)
        by_rank[rank.astype(np.int64)] = entry
        has = ~np.isnan(tp_pressure)
        tp_pressure[has] = by_rank[tp_pressure[has].astype(np.int64)]
    pressure_equal = int(np.sum(op_pressure[idx] == tp_pressure[idx]))
    # pores invaded by one code only
    only_op = int(np.sum(interior & (seq_free > 0) & ~op_t & ~(tp_event >= 0)))
    only_tp = int(np.sum(interior & (tp_event >= 0) & ~(~op_t & (seq_free > 0))))

    label = " (distinct entry pressures)"
    if ties:
        label = " (ties: entry pressures rounded to 100"
        label += "; twophase given OpenPNM's argsort rank, i.e. its tie-break)" if ranked else ")"
    print(f"== {kind}{label}, seed {seed}")
    print(f"   pores {pn.Np}, throats {pn.Nt}, inlets {len(inlets)}, outlets {len(outlets)}, "
          f"distinct entry pressures {len(np.unique(entry))}")
    print(f"   trapped: OpenPNM {int(op_t.sum())} interior (+{n_op_trapped_inlets} inlets flagged), "
          f"twophase {int(tp_trapped.sum())}; per-pore agreement {agree_trap}/{pn.Np} "
          f"({100.0 * agree_trap / pn.Np:.4f} %)")
    print(f"   invasion order over {len(idx)} pores invaded by both: {same_pos} at the same position "
          f"({100.0 * same_pos / max(1, len(idx)):.4f} %); first difference at position {first_diff}")
    print(f"   invaded by one code only: OpenPNM {only_op}, twophase {only_tp}; "
          f"invasion pressure equal for {pressure_equal}/{len(idx)}")
    print(f"   time: OpenPNM run {t_ip:.3f} s + apply_trapping {t_trap:.3f} s; "
          f"twophase process {wall:.3f} s ({summary.split('; ')[-1]})")
    exact = (agree_trap == pn.Np and same_pos == len(idx) and only_op == 0 and only_tp == 0
             and pressure_equal == len(idx))
    return exact


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keep", default=None, help="keep the files in this directory")
    a = ap.parse_args()
    # warm numba's JIT so that OpenPNM's timings are of the algorithm
    w = op.network.Cubic(shape=[4, 4, 4])
    run_openpnm(w, np.random.default_rng(0).random(w.Nt), w.pores("left"), w.pores("right"))
    ok = True
    for kind in ["cubic", "delaunay"]:
        for ties, ranked in [(False, False), (True, False), (True, True)]:
            name = f"{kind}-{'distinct' if not ties else 'ties-ranked' if ranked else 'ties'}"
            keep = os.path.join(a.keep, name) if a.keep else None
            exact = compare(kind, ties, a.seed, keep, ranked)
            print(f"   identical: {exact}")
            if not ties or ranked:
                ok &= exact
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
