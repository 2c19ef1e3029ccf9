#!/bin/bash
# The scale rows of `make bench`: whole commands as a user times them (wall clock and peak RSS
# from /usr/bin/time, each stage from the run's run.json), on
#   * the 40k bench packing: `twophase network` (best of 3);
#   * the 1M case (bench40k tiled 3x3x3 by scripts/tile_packing.py into target/bench/, built
#     here when missing): `twophase drain` with the default outputs, 150 steps of Yade's
#     example schedule, yade profile and exact profile;
# and prints them, with Yade's figures on the same work where a run of scripts/yade_scale.sh
# left them (target/bench/yade-<case>/summary.json, yade.json), into target/bench/rows-scale.txt
# for scripts/bench_report.py.
#
#   scripts/bench_scale.sh [BIN]        (default target/release/twophase)
#   SCALE_PROFILES="yade exact"  SCALE_1M=0 (skip the 1M runs)
set -eu
BIN=${1:-target/release/twophase}
B=target/bench
mkdir -p $B
P40=reference-data/bench40k/packing.txt
P1M=$B/tiled1m.txt
[ -f $P1M ] || python3 scripts/tile_packing.py $P40 $P1M 3 3 3

timed() { # OUTFILE CMD...: runs CMD under /usr/bin/time -v, its report in OUTFILE
  local out=$1
  shift
  /usr/bin/time -v -o "$out" "$@" >/dev/null
}

for i in 1 2 3; do
  timed $B/scale-net40k-$i.time $BIN network --packing $P40 --out $B/scale-net40k-$i --profile yade
done
if [ "${SCALE_1M:-1}" != 0 ]; then
  for prof in ${SCALE_PROFILES:-yade exact}; do
    rm -rf $B/scale-1m-$prof
    timed $B/scale-1m-$prof.time $BIN drain --packing $P1M --out $B/scale-1m-$prof --profile $prof \
      --schedule arange:0.00001,0.1,15 --surface-tension 10
  done
fi

python3 - "$B" <<'EOF'
import glob, json, os, re, sys
b = sys.argv[1]

def time_v(path):
    t = open(path).read()
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", t).group(1)
    parts = [float(x) for x in wall.split(":")]
    secs = sum(p * 60 ** i for i, p in enumerate(reversed(parts)))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1)) / 1024
    return secs, rss

def stages(run_json):
    t = json.load(open(run_json))["timings"]
    keys = ["read_s", "triangulation_cgal_s", "triangulation_copy_s", "volumes_s", "body_radius_s",
            "throats_s", "drainage_s", "render_s", "write_s"]
    return ", ".join("%s %.2f" % (k[:-2], t[k]) for k in keys if t.get(k) is not None)

def yade(case):
    s = os.path.join(b, "yade-%s" % case, "summary.json")
    if not os.path.exists(s):
        return "—"
    s = json.load(open(s))
    j = os.path.join(b, "yade-%s" % case, "yade.json")
    if s["status"] == "finished" and os.path.exists(j):
        t = json.load(open(j))["timings"]
        return "%.0f s (initialization %.0f s + 150 invasion() %.0f s), %.1f GB" % (
            t["initialization_s"] + t["invasion_loop_s"], t["initialization_s"], t["invasion_loop_s"],
            s["peak_rss_mb"] / 1024)
    return "%s after %.0f s at %.1f GB (stack %s; last: %s)" % (
        s["status"], s["wall_s"], s["peak_rss_mb"] / 1024, s.get("stack_limit", "default"), s["last_stage"])

rows = []
runs = sorted(glob.glob(os.path.join(b, "scale-net40k-*.time")))
if runs:
    best = min(time_v(r) for r in runs)
    k = runs[[time_v(r) for r in runs].index(best)].replace(".time", "")
    rows.append(("network command, N=40k (whole: read, build, write; best of %d)" % len(runs),
                 "%.2f s, %.0f MB" % best, stages(os.path.join(k, "run.json"))))
for prof in ("yade", "exact"):
    t = os.path.join(b, "scale-1m-%s.time" % prof)
    if os.path.exists(t):
        secs, rss = time_v(t)
        rows.append(("drain command, N=1.08M, 150 steps, %s profile, default outputs" % prof,
                     "%.1f s, %.2f GB" % (secs, rss / 1024),
                     stages(os.path.join(b, "scale-1m-%s" % prof, "run.json"))))
text = "\nScale (whole commands; /usr/bin/time; stages from run.json, seconds)\n"
for work, rust, st in rows:
    text += "%-78s %s\n    stages: %s\n" % (work, rust, st)
for case, label in (("320k", "N=320k (bench40k 2x2x2)"), ("1m", "N=1.08M")):
    # the run of `make bench` (yade-<case>), then any earlier attempts kept beside it
    dirs = sorted(glob.glob(os.path.join(b, "yade-%s*" % case)), key=lambda d: d != os.path.join(b, "yade-" + case))
    dirs = [d for d in dirs if os.path.exists(os.path.join(d, "summary.json"))] or [os.path.join(b, "yade-" + case)]
    for d in dirs:
        text += "%-78s %s\n" % ("Yade, %s, same work [%s]" % (label, os.path.basename(d)), yade(os.path.basename(d)[5:]))
open(os.path.join(b, "rows-scale.txt"), "w").write(text)
sys.stdout.write(text)
EOF
