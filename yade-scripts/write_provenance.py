#!/usr/bin/env python3
# Write CASE_DIR/provenance.toml from what the scripts recorded in the case folder (the packing
# header, yade-network/run.json, yade-drainage/run.json).  Plain Python 3 (no Yade needed):
#
#   python3 yade-scripts/write_provenance.py reference-data/n1000 [note ...]

import hashlib
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc


def q(s):
    return json.dumps(str(s), ensure_ascii=False)  # a TOML basic string


def num(x):
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    return repr(float(x))


# The tables this script writes; every other table of an existing provenance.toml (e.g. [forces]
# from forces_provenance.py, [coupled] from the coupled runs) is kept as it is.
WRITTEN = ("packing", "network", "drainage", "bench")


def kept_sections(path, written):
    """The lines of the tables of `path` whose top-level name is not in `written`, in file
    order, each with the comment lines just above its header."""
    if not os.path.exists(path):
        return []
    kept, keep, pending = [], False, []
    for line in open(path).read().splitlines():
        stripped = line.strip()
        if stripped.startswith("[") and not stripped.startswith("[["):
            name = stripped.strip("[]").split("]")[0].split(".")[0].strip()
            keep = name not in written
            if keep:
                kept.append("")
                kept.extend(pending)
            pending = []
            if keep:
                kept.append(line)
        elif stripped.startswith("#") or not stripped:
            # A comment block belongs to the next table when it directly precedes it.
            if stripped:
                pending.append(line)
            else:
                if keep:
                    kept.extend(pending)
                pending = []
        else:
            if keep:
                kept.extend(pending)
                kept.append(line)
            pending = []
    return kept


def existing_note(path):
    """The top-level `note` of an existing provenance.toml (kept when no new note is given)."""
    if not os.path.exists(path):
        return ""
    for line in open(path).read().splitlines():
        if line.startswith("["):
            break
        if line.startswith("note = "):
            return json.loads(line[len("note = "):])
    return ""


def packing_header(path):
    h = {}
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                break
            text = line[1:].strip()
            if " = " in text:
                k, v = text.split(" = ", 1)
                h[k.strip()] = v.strip()
    return h


def main():
    if len(sys.argv) < 2:
        tc.die("usage: write_provenance.py CASE_DIR [note ...]")
    case = sys.argv[1].rstrip("/")
    note = " ".join(sys.argv[2:])
    if not note:
        note = existing_note(os.path.join(case, "provenance.toml"))
    packing = os.path.join(case, "packing.txt")
    if not os.path.isfile(packing):
        tc.die("%s does not exist" % packing)
    spheres = tc.read_packing(packing)
    with open(packing, "rb") as f:
        sha = hashlib.sha256(f.read()).hexdigest()
    head = packing_header(packing)
    radii = [s[3] for s in spheres]
    L = {}
    tc.fill_norm_lengths(L.setdefault("s", {"norm_length": None, "pc_norm_length": None}), spheres)
    s = L["s"]

    out = []
    out.append("# Provenance of the reference case %s (written by yade-scripts/write_provenance.py" % os.path.basename(case))
    out.append("# from what the scripts recorded; commands are run from the repository root)")
    out.append("case = %s" % q(os.path.basename(case)))
    if note:
        out.append("note = %s" % q(note))
    out.append("date = %s" % q(tc.now_utc()))
    out.append("machine = %s" % q(tc.machine()))
    out.append("yade_version = %s" % q(tc.yade_version() if "yade_version" not in head else head["yade_version"]))
    out.append("yade_package = %s" % q("yade " + tc.dpkg_version("yade") + " (Debian)"))
    out.append("cgal_version = %s" % q(tc.cgal_version()))
    out.append("")
    out.append("[packing]")
    out.append("file = \"packing.txt\"")
    out.append("sha256 = %s" % q(sha))
    out.append("command = %s" % q(head.get("command", "unknown")))
    out.append("made = %s" % q(head.get("date", "unknown")))
    out.append("spheres = %d" % len(spheres))
    for k in ("seed", "compact"):
        if k in head:
            out.append("%s = %s" % (k, head[k]))
    if "porosity" in head:
        out.append("porosity = %s  # %s" % (head["porosity"].split()[0], "1 - sum(4/3 pi r^3) / box volume (wall planes)"))
    for k in head:
        if k.startswith("psd_sizes"):
            out.append("psd = %s" % q(k + " = " + head[k]))
    out.append("r_min = %s" % num(s["r_min"]))
    out.append("r_max = %s" % num(s["r_max"]))
    out.append("number_mean_diameter = %s  # sum(2 r_i)/N" % num(s["number_mean_diameter"]))
    out.append("example_mean_diameter = %s  # (r_max + r_min)/2: the example's \"meanDiameter\", a radius" % num(s["example_mean_diameter"]))
    if "wall_clock_s" in head:
        out.append("wall_clock_s = %s" % head["wall_clock_s"])

    net = os.path.join(case, "yade-network", "run.json")
    if os.path.isfile(net):
        d = json.load(open(net))
        out.append("")
        out.append("[network]")
        out.append("dir = \"yade-network\"")
        out.append("command = %s" % q(d["command"]))
        out.append("made = %s" % q(d["date"]))
        out.append("engine = %s" % q(d["engine"]["class"]))
        out.append("idOffset = %d  # walls are N..N+5 = xmin,xmax,ymin,ymax,zmin,zmax" % d["engine"]["idOffset"])
        out.append("bndCondIsPressure = [%s]" % ", ".join(num(v) for v in d["engine"]["bndCondIsPressure"]))
        c = d["counts"]
        out.append("cells = %d" % c["cells"])
        out.append("throats = %d" % c["throats"])
        out.append("hull_facets = %d" % c["hull_facets"])
        out.append("cells_by_n_walls = [%s]  # n_walls = 0, 1, 2, 3, ..." % ", ".join(
            str(c["cells_by_n_walls"].get(str(k), 0)) for k in range(max(int(k) for k in c["cells_by_n_walls"]) + 1)))
        out.append("cells_by_reservoir = { none = %d, W = %d, NW = %d }" % (
            c["cells_by_reservoir"]["none"], c["cells_by_reservoir"]["W"], c["cells_by_reservoir"]["NW"]))
        out.append("initialization_s = %s" % num(d["timings"]["initialization_s"]))
    dr = os.path.join(case, "yade-drainage", "run.json")
    if os.path.isfile(dr):
        d = json.load(open(dr))
        sc = d["schedule"]
        out.append("")
        out.append("[drainage]")
        out.append("dir = \"yade-drainage\"")
        out.append("command = %s" % q(d["command"]))
        out.append("made = %s" % q(d["date"]))
        out.append("engine = %s" % q(d["engine"]["class"]))
        out.append("isPhaseTrapped = %s" % num(d["engine"]["isPhaseTrapped"]))
        out.append("schedule = %s" % q(sc["formula"]))
        out.append("pc_start = %s" % num(sc["pc_start"]))
        out.append("pc_step = %s" % num(sc["pc_step"]))
        out.append("pc_end = %s" % num(sc["pc_end"]))
        out.append("steps = %d" % sc["n_steps"])
        out.append("surface_tension = %s" % num(d["gamma"]))
        out.append("norm_length = %s  # %s: pc = pg * surface_tension / norm_length" % (num(d["norm_length"]), sc["norm_length_source"]))
        out.append("pc_norm_length = %s  # %s: pc_norm = pc * pc_norm_length / surface_tension" % (num(d["pc_norm_length"]), sc["pc_norm_length_source"]))
        out.append("initialization_s = %s" % num(d["timings"]["initialization_s"]))
        out.append("invasion_total_s = %s  # %d invasion() calls" % (num(d["timings"]["invasion_total_s"]), d["timings"]["invasion_calls"]))
        out.append("invasion_mean_s = %s" % num(d["timings"]["invasion_mean_s"]))
    bench = os.path.join(case, "yade-bench.json")
    if os.path.isfile(bench):
        d = json.load(open(bench))
        out.append("")
        out.append("[bench]")
        out.append("# bench_yade.py on this packing; read the timings with the load average (shared 2-core machine)")
        out.append("file = \"yade-bench.json\"")
        out.append("command = %s" % q(d["command"]))
        out.append("made = %s" % q(d["date"]))
        out.append("scene_layout = %s" % q(d.get("scene_layout", "spheres-only")))
        out.append("cells = %d" % d["cells"])
        out.append("initialization_s = %s" % num(d["timings"]["initialization_s"]))
        out.append("invasion_loop_s = %s  # %d invasion() calls" % (num(d["timings"]["invasion_loop_s"]), d["steps"]))
        out.append("load_average = [%s]" % ", ".join(num(x) for x in d.get("load_average") or []))
    out.extend(kept_sections(os.path.join(case, "provenance.toml"), WRITTEN))
    tc.write_file_atomic(os.path.join(case, "provenance.toml"), "\n".join(out) + "\n")
    print("wrote %s" % os.path.join(case, "provenance.toml"))


main()
