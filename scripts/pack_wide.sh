#!/bin/bash
# Times `twophase pack` on the wide PSDs of issue 13 (2000 spheres, radius ratios 20 and 50, by
# number and by mass) and prints one row per case: target, reached porosity, wall time, exit
# status, last stderr line. Usage: scripts/pack_wide.sh [BIN] [OUTDIR]
set -u
BIN=${1:-target/release/twophase}
OUT=${2:-target/pack_wide}
N=${N:-2000}
mkdir -p "$OUT"
printf '| PSD (diameters) | by | target | porosity reached | wall s | exit | last line |\n|---|---|--:|--:|--:|--:|---|\n'
run() { # name psd by target
    local name=$1 psd=$2 by=$3 target=$4 flag=""
    [ "$by" = number ] && flag=--psd-by-number
    rm -rf "$OUT/$name"; mkdir -p "$OUT/$name"
    local t0 t1 rc
    t0=$(date +%s.%N)
    "$BIN" pack --n "$N" --psd "$psd" $flag --porosity "$target" --out "$OUT/$name/packing.txt" \
        >"$OUT/$name/stdout" 2>"$OUT/$name/stderr"
    rc=$?
    t1=$(date +%s.%N)
    local phi="—"
    [ -f "$OUT/$name/run.json" ] && phi=$(python3 -c "import json,sys;print('%.4f'%json.load(open(sys.argv[1]))['porosity'])" "$OUT/$name/run.json")
    printf '| %s | %s | %s | %s | %.1f | %s | %s |\n' "$psd" "$by" "$target" "$phi" "$(echo "$t1 - $t0" | bc)" "$rc" \
        "$(tail -n 1 "$OUT/$name/stderr" | cut -c1-160 | sed 's/|/\\|/g')"
}
run r20-number 0.05,1:0,1 number 0.34
run r50-number 0.02,1:0,1 number 0.34
run r20-mass 0.05,1:0,1 mass 0.34
run r20-mass-026 0.05,1:0,1 mass 0.26
run r50-mass 0.02,1:0,1 mass 0.34
run r50-mass-020 0.02,1:0,1 mass 0.20
