#!/bin/sh
# `make bench`: the study of issue 12's target — the default scene (coupled, both profiles) with
# 6 values of the check interval and 6 of the pc step, --jobs 2 (target: ≤ 3 min) — and the
# study's overhead per run: each run's process wall time (the study's logs/NAME.json) against
# the work its run.json records (read + profile time of every profile; target: ≤ 5 %).
# Writes target/bench/rows-study.txt for scripts/bench_report.py.
#
#   scripts/bench_study.sh [BIN]
set -eu
BIN=${1:-target/release/twophase}
OUT=target/bench/study
rm -rf "$OUT"
mkdir -p target/bench
start=$(date +%s.%N)
"$BIN" study scenes/default.toml --out "$OUT" --jobs 2 \
  --vary deformation.step_equilibrium.check_interval=1000,500,200,100,50,20 \
  --vary schedule.step=0.3,0.2,0.1,0.05,0.03,0.01 >/dev/null 2>&1
end=$(date +%s.%N)
python3 - "$OUT" "$start" "$end" > target/bench/rows-study.txt <<'EOF'
import glob, json, os, sys
out, start, end = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
over = []
for log in glob.glob(os.path.join(out, "logs", "*.json")):
    name = os.path.basename(log)[:-5]
    wall = json.load(open(log))["wall_s"]
    work = 0.0
    for rj in glob.glob(os.path.join(out, "runs", name, "*", "run.json")):
        t = json.load(open(rj))["timings"]
        work += (t.get("profile_s") or 0) + (t.get("read_s") or 0)
    if work > 0:
        over.append((wall - work) / work)
print()
print("twophase study, default scene, 6 check_interval + 6 schedule.step, both profiles, --jobs 2")
print("%-62s %12s" % ("whole study (target <= 180 s)", "%.1f s" % (end - start)))
if over:
    print("%-62s %12s" % ("overhead per run: mean (target <= 5 %)", "%.1f %%" % (100 * sum(over) / len(over))))
    print("%-62s %12s" % ("overhead per run: largest", "%.1f %%" % (100 * max(over))))
EOF
cat target/bench/rows-study.txt
