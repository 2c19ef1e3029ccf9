#!/bin/sh
# How the drainage of the yade and exact profiles differ, and how the yade profile's stepped
# result approaches the event-resolved one as the pc step shrinks (issue 3's measurements).
#
#   scripts/study_drainage.sh [PACKING] [OUT]
#
# Yade's example schedule: pc = pg·γ/L, L = (r_max + r_min)/2, γ = 10, pg from 1e-5 to 15.
# Runs, for steps 0.1, 0.01, 0.001: (1) both profiles; (2) the exact profile's event-resolved
# drainage on the yade network, which isolates the stepping from the network differences.
# Prints |Δsw| max and final (residual) sw of each pair.
set -eu
PACKING=${1:-reference-data/n1000/packing.txt}
OUT=${2:-results/study-drainage}
BIN=${BIN:-target/release/twophase}
mkdir -p "$OUT"
for step in 0.1 0.01 0.001; do
  d="$OUT/step-$step"
  $BIN drain --packing "$PACKING" --out "$d" --profile both --surface-tension 10 \
    --length yade-example --schedule "arange:1e-5,$step,15" >/dev/null
  # Event-resolved drainage on the yade network: a scene that keeps the yade switches.
  cat > "$d/events-on-yade-network.toml" <<TOML
packing = "$(realpath "$PACKING")"
profile = "exact"
surface_tension = 10.0
[normalisation]
length = "yade-example"
[schedule]
start = 1e-5
step = $step
end = 15.0
[network]
body_radius = "yade-scan"
msp_solver = "yade-bisection"
wall_throats = "inscribed-huge-spheres"
wall_volume_constants = "yade-literal"
solid_volume = "yade-far-centres"
[output]
plots = false
events = false
TOML
  $BIN run "$d/events-on-yade-network.toml" --out "$d/exact-drainage-yade-network" >/dev/null
  for pair in "yade exact" "yade exact-drainage-yade-network"; do
    set -- $pair
    $BIN compare --no-gate "$d/$1" "$d/$2" --report "$d/compare-$1-vs-$2.md" >/dev/null
    python3 - "$d/$1/wrc.csv" "$d/$2/wrc.csv" "$step" "$1" "$2" <<'PY'
import csv, sys
a = list(csv.DictReader(open(sys.argv[1]))); b = list(csv.DictReader(open(sys.argv[2])))
d = [(abs(float(x["sw"]) - float(y["sw"])), float(x["pc_norm"])) for x, y in zip(a, b)]
worst = max(d)
print("step %-6s %-5s vs %-33s steps %5d  max|Δsw| %.4f at pc_norm %.3f  final sw %.4f vs %.4f (Δ %+.4f)  trapped %s vs %s"
      % (sys.argv[3], sys.argv[4], sys.argv[5], len(a), worst[0], worst[1],
         float(a[-1]["sw"]), float(b[-1]["sw"]), float(b[-1]["sw"]) - float(a[-1]["sw"]),
         a[-1]["n_trapped"], b[-1]["n_trapped"]))
PY
  done
done
