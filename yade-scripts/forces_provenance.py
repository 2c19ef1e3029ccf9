#!/usr/bin/env python3
# Add (or replace) the [forces] section of CASE_DIR/provenance.toml from what forces.py recorded
# in CASE_DIR/yade-forces/run.json (and CASE_DIR/yade-forces-<gauge>/run.json, as subtables).
# Plain Python 3 (no Yade needed); run after write_provenance.py, which does not know [forces]:
#
#   python3 yade-scripts/forces_provenance.py reference-data/n1000

import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc


def q(s):
    return json.dumps(str(s), ensure_ascii=False)  # a TOML basic string


def num(x):
    return repr(float(x))


def section(header, dirname, d):
    t = d["timings"]
    out = ["", header]
    out.append("dir = %s" % q(dirname))
    out.append("command = %s" % q(d["command"]))
    out.append("made = %s" % q(d["date"]))
    out.append("yade_version = %s" % q(d["yade_version"]))
    out.append("engine = %s" % q(d["engine"]["class"]))
    out.append("scene_layout = %s" % q(d["scene_layout"]))
    out.append("gauge = %s  # %s" % (q(d["gauge"]), d["gauge_definition"]))
    out.append("steps = [%s]  # 0-based steps of the drainage.py schedule" % ", ".join(str(k) for k in d["force_steps"]))
    out.append("rows = %d  # (N + 6) bodies per step: spheres 0..N-1, walls N..N+5" % d["counts"]["rows"])
    out.append("call = %s" % q(d["forces"]))
    out.append("first_force_call_s = %s  # builds Yade's cache (not recorded)" % num(t["first_force_call_s"]))
    if t.get("force_mean_s") is not None:
        out.append("force_mean_s = %s  # cached computeCapillaryForce() calls" % num(t["force_mean_s"]))
    return out


def main():
    if len(sys.argv) != 2:
        tc.die("usage: forces_provenance.py CASE_DIR")
    case = sys.argv[1].rstrip("/")
    prov = os.path.join(case, "provenance.toml")
    if not os.path.isfile(prov):
        tc.die("%s does not exist (run write_provenance.py first)" % prov)
    main_dir = os.path.join(case, "yade-forces")
    if not os.path.isfile(os.path.join(main_dir, "run.json")):
        tc.die("%s/run.json does not exist (run forces.py first)" % main_dir)
    lines = open(prov, encoding="utf-8").read().split("\n")
    # Drop an existing [forces] section and its subtables.
    kept = []
    skipping = False
    for line in lines:
        s = line.strip()
        if s.startswith("["):
            skipping = s.startswith("[forces]") or s.startswith("[forces.")
        if not skipping:
            kept.append(line)
    while kept and kept[-1] == "":
        kept.pop()
    out = kept + section("[forces]", "yade-forces", json.load(open(os.path.join(main_dir, "run.json"))))
    for name in sorted(os.listdir(case)):
        if name.startswith("yade-forces-") and os.path.isfile(os.path.join(case, name, "run.json")):
            d = json.load(open(os.path.join(case, name, "run.json")))
            key = name[len("yade-forces-"):].replace("-", "_")
            out += section("[forces.%s]" % key, name, d)
    tc.write_file_atomic(prov, "\n".join(out) + "\n")
    print("wrote the [forces] section of %s" % prov)


main()
