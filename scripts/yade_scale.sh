#!/bin/bash
# Yade 2023.02a on a large packing: the work of the Rust scale bench (initialization() + 150
# invasion() calls, yade-scripts/bench_yade.py), under a wall-clock timeout and an address-space
# cap so a run that cannot fit ends instead of taking the machine's memory from its other users.
# Samples Yade's resident memory every 5 s and writes a one-line summary (time, peak RSS, how it
# ended) for scripts/bench_report.py.
#
#   scripts/yade_scale.sh PACKING OUTDIR [TIMEOUT_S] [CAP_GB]     (defaults 2700 s, 12 GB)
#
# CAP_GB caps the address space (ulimit -v); CAP_GB=0 sets no such cap and instead ends the run
# (SIGKILL) once its resident memory passes RSS_KILL_GB (default 21).
#
# STACK=KB (or unlimited) sets the stack limit: Yade's invasion() floods the phases
# recursively, which overflows the default 8 MB stack (a segmentation fault) on large packings.
#
# OUTDIR gets yade.json (when Yade finished), yade.log (its output), rss.tsv (seconds, RSS in
# MB) and summary.json {status, wall_s, peak_rss_mb, last_stage, ...}.
set -u
PACKING=$1
OUT=$2
TIMEOUT=${3:-2700}
CAP_GB=${4:-12}
mkdir -p "$OUT"
rm -f "$OUT/yade.json" "$OUT/rss.tsv" "$OUT/summary.json"
start=$(date +%s.%N)
(
  [ "$CAP_GB" != 0 ] && ulimit -v $((CAP_GB * 1024 * 1024))
  [ -n "${STACK:-}" ] && ulimit -s "$STACK"
  PACKING=$PACKING OUT=$OUT/yade.json exec timeout --signal=KILL "$TIMEOUT" \
    /usr/bin/time -v -o "$OUT/time.txt" yade -x -n yade-scripts/bench_yade.py
) >"$OUT/yade.log" 2>&1 &
wrapper=$!
descendants() { for c in $(ps -o pid= --ppid "$1"); do echo "$c"; descendants "$c"; done; }
peak=0
while kill -0 $wrapper 2>/dev/null; do
  sleep 5
  now=$(date +%s.%N)
  # the largest resident memory among the run's processes (yade is python under time/timeout)
  rss=0
  for p in $(descendants $wrapper); do
    r=$(awk '/VmRSS/ {print $2}' /proc/$p/status 2>/dev/null)
    [ -n "$r" ] && [ "$r" -gt "$rss" ] && rss=$r
  done
  mb=$((rss / 1024))
  [ $mb -gt $peak ] && peak=$mb
  if [ "$CAP_GB" = 0 ] && [ $mb -gt $((${RSS_KILL_GB:-21} * 1024)) ]; then
    echo "resident memory $mb MB > ${RSS_KILL_GB:-21} GB: killed" >>"$OUT/yade.log"
    for p in $(descendants $wrapper); do kill -KILL "$p" 2>/dev/null; done
  fi
  printf "%.0f\t%d\n" "$(echo "$now - $start" | bc)" $mb >>"$OUT/rss.tsv"
done
wait $wrapper
rc=$?
end=$(date +%s.%N)
wall=$(echo "$end - $start" | bc)
python3 - "$OUT" "$rc" "$wall" "$peak" "$TIMEOUT" "$CAP_GB" "$PACKING" "${STACK:-default}" <<'EOF'
import json, os, re, sys
out, rc, wall, peak, timeout, cap, packing, stack = sys.argv[1:]
rc, wall, peak = int(rc), float(wall), int(peak)
log = open(os.path.join(out, "yade.log"), errors="replace").read().splitlines()
stages = [l for l in log if l.startswith(("scene built", "initialization()", "invasion()", "wrote", "resident memory"))]
tv = os.path.join(out, "time.txt")
maxrss = None
if os.path.exists(tv):
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(tv).read())
    maxrss = int(m.group(1)) // 1024 if m else None
status = "finished" if rc == 0 and os.path.exists(os.path.join(out, "yade.json")) else (
    "timeout after %s s" % timeout if rc in (124, 137) and wall >= float(timeout) - 5 else
    "failed (exit %d)" % rc)
tail = [l for l in log if l.strip()][-3:]
s = {"packing": packing, "status": status, "exit": rc, "wall_s": wall,
     "peak_rss_mb": maxrss or peak, "sampled_peak_rss_mb": peak, "address_space_cap_gb": float(cap), "stack_limit": stack,
     "timeout_s": float(timeout), "last_stage": stages[-1] if stages else None, "log_tail": tail}
json.dump(s, open(os.path.join(out, "summary.json"), "w"), indent=1)
print(json.dumps(s, indent=1))
EOF
