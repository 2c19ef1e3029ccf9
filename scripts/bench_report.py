#!/usr/bin/env python3
"""Print Rust-vs-Yade timings measured in the same `make bench` run, as ratios.

usage: bench_report.py BENCH_DIR CRITERION_DIR

BENCH_DIR holds Yade's timings (yade-<case>.json, written by yade-scripts/bench_yade.py) and any
other JSON timings of the run; CRITERION_DIR is cargo-criterion's output (target/criterion).
Rows whose measurement is missing are printed as "—" rather than dropped.
"""
import glob
import json
import os
import sys


def criterion_mean_s(crit_dir, group, bench_id):
    """Mean time (s) of a criterion benchmark, or None."""
    safe = bench_id.replace("/", "_")
    path = os.path.join(crit_dir, group, safe, "new", "estimates.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)["mean"]["point_estimate"] * 1e-9


def criterion_mb_s(crit_dir, group, bench_id):
    """Throughput (MB/s) of a criterion benchmark with Throughput::Bytes, or None."""
    safe = bench_id.replace("/", "_")
    base = os.path.join(crit_dir, group, safe, "new")
    est, bench = os.path.join(base, "estimates.json"), os.path.join(base, "benchmark.json")
    if not (os.path.exists(est) and os.path.exists(bench)):
        return None
    with open(bench) as f:
        tp = json.load(f).get("throughput") or {}
    with open(est) as f:
        mean_s = json.load(f)["mean"]["point_estimate"] * 1e-9
    n = tp.get("Bytes")
    return n / mean_s / 1e6 if n else None


def yade_timing(bench_dir, case, key):
    path = os.path.join(bench_dir, "yade-%s.json" % case)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)["timings"].get(key)


def yade_run_timing(bench_dir, name, key):
    """A timing from the run.json of a Yade results directory in BENCH_DIR."""
    path = os.path.join(bench_dir, name, "run.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)["timings"].get(key)


def fmt(t):
    if t is None:
        return "—"
    return "%.3f s" % t if t >= 0.01 else "%.2f ms" % (t * 1e3)


def main():
    bench_dir, crit_dir = sys.argv[1], sys.argv[2]
    rows = [
        # (work, rust (group, id), yade (case, key))
        ("network, N=5000 (Rust yade profile vs initialization())", ("network", "n5000/yade"), ("n5000", "initialization_s")),
        ("network, N=40k", ("network", "bench40k/yade"), ("bench40k", "initialization_s")),
        ("150-step drainage, N=5000 (yade profile vs 150 invasion())", ("drainage", "n5000/yade-150"), ("n5000", "invasion_loop_s")),
        ("150-step drainage, N=40k", ("drainage", "bench40k/yade-150"), ("bench40k", "invasion_loop_s")),
        ("event-resolved drainage, N=5000 (exact)", ("drainage", "n5000/exact-events"), None),
        ("event-resolved drainage, N=40k (exact)", ("drainage", "bench40k/exact-events"), None),
    ]
    print()
    print("%-62s %12s %12s %9s" % ("work", "Rust", "Yade", "Yade/Rust"))
    print("-" * 98)
    for work, (group, bid), yade in rows:
        rust = criterion_mean_s(crit_dir, group, bid)
        y = yade_timing(bench_dir, *yade) if yade else None
        ratio = "%.1f×" % (y / rust) if (rust and y) else "—"
        print("%-62s %12s %12s %9s" % (work, fmt(rust), fmt(y), ratio))
    rust = criterion_mean_s(crit_dir, "coupled", "n1000/yade-150")
    y = yade_run_timing(bench_dir, "yade-coupled-n1000", "total_s")
    ratio = "%.1f×" % (y / rust) if (rust and y) else "—"
    print("%-62s %12s %12s %9s" % ("coupled drainage, N=1000, 150 steps (whole run)", fmt(rust), fmt(y), ratio))
    print()
    print("Reading and writing, N=40k (criterion, MB/s; target >= 150)")
    for label, bid in [("read packing (parse + validate)", "bench40k/read-packing"),
                       ("read generic network CSVs", "bench40k/read-generic"),
                       ("write pores.csv + throats.csv", "bench40k/write-network-csv"),
                       ("write pore_states.csv", "bench40k/write-pore-states")]:
        mb = criterion_mb_s(crit_dir, "io", bid)
        print("%-62s %12s" % (label, "—" if mb is None else "%.0f MB/s" % mb))
    for extra in sorted(glob.glob(os.path.join(bench_dir, "rows-*.txt"))):
        with open(extra) as f:
            sys.stdout.write(f.read())
    print()


if __name__ == "__main__":
    main()
