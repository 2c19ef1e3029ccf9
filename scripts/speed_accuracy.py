#!/usr/bin/env python3
"""speed_accuracy.py OUT DOC README: docs/speed-accuracy.md from the studies of
scripts/speed_accuracy.sh (OUT/studies.txt lists them), and the README's advice block.

Every number comes from the studies' study.csv / study.md, which `twophase study` wrote."""
import csv
import math
import os
import re
import subprocess
import sys

out, doc, readme = sys.argv[1:4]

# (metric, bound, what a user asks for, coupled studies only)
TARGETS = [
    ("wrc_sw_abs", 0.005, "a WRC within 0.005 in sw of the reference", False),
    ("peak_strain_rel", 0.02, "a peak ε_yy within 2 % of the reference", True),
]


def rows(name):
    with open(os.path.join(out, name, "study.csv")) as f:
        return list(csv.DictReader(f))


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


# numeric knobs without an order of accuracy: reported as switches
NAMED = {"deformation.dem.damping", "deformation.rebuild_every"}
# the knobs whose advice also goes to the README
README_KNOBS = {
    "schedule.step",
    "network.msp_tolerance",
    "deformation.step_equilibrium.check_interval",
    "deformation.step_equilibrium.unbalanced_tolerance",
    "deformation.step_equilibrium.strain_tolerance",
    "deformation.start_steps",
}


def loosest(ok, ref):
    """The cheapest of `ok`: fewest DEM iterations (coupled), then farthest from the
    reference's value (log distance): the loosest setting within the bound."""
    rv = num(ref["value"])

    def key(r):
        it = num(r["dem_iterations"]) or 0.0
        v = num(r["value"])
        far = abs(math.log(v / rv)) if v and rv and v > 0 and rv > 0 else 0.0
        return (it, -far)

    return min(ok, key=key)


def advice(name, title):
    """Per profile: for a numeric knob, the loosest value within each bound, its cost and the
    reference's; for a named switch, how far each other value moves the WRC (and the strain)
    from the reference."""
    lines = []
    every = [r for r in rows(name) if r["status"] == "ok"]
    rs = [r for r in every if r["knob"] != "reference"]
    # a study run with --reference: its reference is a row of its own (knob "reference")
    external = [r for r in every if r["knob"] == "reference"]
    if not rs or any(r["knob"].startswith("pack.") for r in rs):
        return lines
    coupled = any(r["dem_iterations"] for r in rs)
    numeric = all(num(r["value"]) is not None for r in rs) and rs[0]["knob"] not in NAMED
    for profile in sorted({r["profile"] for r in rs}):
        mine = [r for r in rs if r["profile"] == profile]
        ref = [r for r in mine if r["reference"] == "true"]
        if not ref:
            ref = [r for r in external if r["profile"] == profile]
        if not ref:
            continue
        ref = ref[0]
        # how the reference is named in the advice: its value of the knob, or its settings
        ref_name = f"`{ref['value']}`" if ref["knob"] != "reference" else "the study's reference"
        cost = lambda r: f"{num(r['wall_s']):.2f} s" + (
            f", {int(num(r['dem_iterations'])):,} DEM iterations" if r["dem_iterations"] else ""
        )
        head = f"- {title}, " + (f"`{profile}` profile: " if profile else "the scene's profile: ")
        metrics = [m for m, *_ in TARGETS] + ["final_sw_abs"]
        same = all(
            (num(r.get(m)) or 0.0) == 0.0 for r in mine for m in metrics
        ) and len({r["dem_iterations"] for r in mine}) == 1
        if same and len(mine) > 1:
            lines.append(
                head + f"every value of `{mine[0]['knob']}` gives the reference's results "
                "(not read under this profile's settings, or never binding)."
            )
            continue
        if numeric:
            for metric, bound, ask, only_coupled in TARGETS:
                if only_coupled and not coupled:
                    continue
                ok = [r for r in mine if num(r.get(metric)) is not None and num(r[metric]) <= bound]
                if not ok:
                    lines.append(head + f"no value of `{mine[0]['knob']} = ` tried reaches {ask}.")
                    continue
                best = loosest(ok, ref)
                if best is ref:
                    others = ", ".join(
                        f"`{r['value']}` {num(r[metric]):.2g}" for r in mine
                        if r is not ref and num(r.get(metric)) is not None)
                    lines.append(
                        head + f"for {ask}, only the reference `{best['knob']} = {best['value']}` "
                        f"is within it among the values tried ({metric}: {others}; the "
                        f"reference {cost(ref)})."
                    )
                    continue
                lines.append(
                    head + f"for {ask}, `{best['knob']} = {best['value']}` is enough "
                    f"({metric} {num(best[metric]):.2g}; {cost(best)}, against {cost(ref)} "
                    f"for {ref_name})."
                )
        else:
            for r in mine:
                if r is ref:
                    continue
                moved = f"moves the WRC by up to {num(r['wrc_sw_abs']):.2g} in sw (final sw {num(r['final_sw_abs']):.2g})"
                if coupled and num(r.get("peak_strain_rel")) is not None:
                    moved += f" and the peak ε_yy by {100 * num(r['peak_strain_rel']):.2g} %"
                lines.append(
                    head + f"`{r['knob']} = {r['value']}` instead of {ref_name} {moved}; "
                    f"{cost(r)} against {cost(ref)}."
                )
    return lines


def body(name):
    """The study's own study.md, its headings moved down two levels."""
    with open(os.path.join(out, name, "study.md")) as f:
        text = f.read()
    text = re.sub(r"^# twophase study\n\n", "", text)
    return re.sub(r"^(#+) ", lambda m: "#" * (len(m.group(1)) + 2) + " ", text, flags=re.M)


studies = []
with open(os.path.join(out, "studies.txt")) as f:
    for line in f:
        name, title, args = line.rstrip("\n").split("\t")
        studies.append((name, title, args))

commit = os.environ.get("TWOPHASE_COMMIT") or subprocess.run(
    ["git", "describe", "--always", "--dirty"], capture_output=True, text=True
).stdout.strip()
cpu = next(
    (l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?"
)
adv = [l for name, title, _ in studies for l in advice(name, title)]
# the commits the studies were run at (each study.md names its own)
made_at = {}
for name, _, _ in studies:
    m = re.search(r"\(commit ([^,)]*)", open(os.path.join(out, name, "study.md")).read())
    made_at.setdefault(m.group(1) if m else "not recorded", []).append(name)
if len(made_at) > 1:
    commit = "; ".join(
        f"{c} ({', '.join(ns) if len(ns) < 4 else f'{len(ns)} studies'})" for c, ns in made_at.items()
    )

md = [
    "# Speed against accuracy, knob by knob",
    "",
    "Made by `make study` (`scripts/speed_accuracy.sh`, then `scripts/speed_accuracy.py`), on "
    f"{cpu}, {os.cpu_count()} cores, commit {commit}. Do not edit: run `make study` again.",
    "",
    "One `twophase study` per knob: the scene run once per value, everything else at the "
    "scene's value, the error of each run measured by `twophase compare --resample` against "
    "the study's reference (the knob's tightest value, or the one the study names). Wall times "
    "are whole `twophase run` processes, two at a time (`--jobs 2`) on a shared machine: "
    "read them as ratios within a table, not as benchmarks (`make bench` has those).",
    "",
    "## Advice",
    "",
    "From the tables below. Numeric knobs: the loosest value within the bound (the fewest DEM "
    "iterations, then the farthest from the reference). Named switches (and damping, "
    "rebuilding): how far each moves the results from the reference.",
    "",
    *adv,
    "",
]
for name, title, args in studies:
    md += [f"## {title}", "", f"`twophase study SCENE {args}` (`{out}/{name}`)", "", body(name), ""]
with open(doc, "w") as f:
    f.write("\n".join(md).rstrip("\n") + "\n")

# the README's advice block
begin, end = "<!-- study-advice:begin -->", "<!-- study-advice:end -->"
text = open(readme).read()
if begin in text and end in text:
    keep = [
        l
        for l in adv
        if (" is enough " in l or " tried reaches " in l or "only the reference" in l)
        and any(f"`{k} = " in l or f"{k})" in l for k in README_KNOBS)
    ]
    block = (
        begin
        + f"\n(`make study`, commit {commit}; all tables in docs/speed-accuracy.md)\n\n"
        + "\n".join(keep)
        + "\n"
        + end
    )
    text = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda m: block, text, flags=re.S)
    open(readme, "w").write(text)
print(f"wrote {doc} ({len(studies)} studies, {len(adv)} advice lines)")
