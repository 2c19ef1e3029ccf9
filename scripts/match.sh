#!/bin/sh
# `make match`: Yade (yade-scripts/, run with `yade -x -n`) and twophase on one packing at one
# stage, with the same schedule and surface tension, then `twophase compare` as the gate: the
# exit status is compare's (1 when a gated tolerance fails, 2 on unusable input).
#
#   STAGE=network   yade-scripts/network.py      vs  twophase network
#   STAGE=drainage  yade-scripts/drainage.py     vs  twophase run scenes/reference-drainage.toml
#   STAGE=coupled   yade-scripts/drainage_dem.py vs  twophase run scenes/coupled-n1000.toml
#
# Environment (the Makefile's variables): PACKING (required), STAGE (network), PROFILE (yade),
# RESULTS (results), TOLERANCES (compare's built-in gate of the profile when empty), BIN
# (target/release/twophase); the schedule pg in numpy.arange(PC_START, PC_END, PC_STEP)
# (1e-5, 0.1, 15; pc = pg·γ/L with L = (r_max + r_min)/2, Yade's example), SURFACE_TENSION γ
# (10); coupled only: FORCE_STEPS (0,40,45,50,55,60,80,100,149). Results in
# RESULTS/match/{yade,rust}-STAGE and the report RESULTS/match/report-STAGE.md.
set -eu
: "${PACKING:?usage: make match PACKING=FILE [STAGE=network|drainage|coupled] [PROFILE=yade] [TOLERANCES=FILE]}"
STAGE=${STAGE:-network}
PROFILE=${PROFILE:-yade}
RESULTS=${RESULTS:-results}
BIN=${BIN:-target/release/twophase}
PC_START=${PC_START:-1e-5}
PC_STEP=${PC_STEP:-0.1}
PC_END=${PC_END:-15}
SURFACE_TENSION=${SURFACE_TENSION:-10}
FORCE_STEPS=${FORCE_STEPS:-0,40,45,50,55,60,80,100,149}
out=$RESULTS/match
yade_dir=$out/yade-$STAGE
rust_dir=$out/rust-$STAGE
mkdir -p "$out"
export PACKING PC_START PC_STEP PC_END SURFACE_TENSION FORCE_STEPS
schedule() {
  echo --set "schedule.start=$PC_START" --set "schedule.step=$PC_STEP" --set "schedule.end=$PC_END" \
    --set "surface_tension=$SURFACE_TENSION" --set "profile=$PROFILE" --set "packing=$PACKING"
}
case $STAGE in
  network)
    OUT=$yade_dir yade -x -n yade-scripts/network.py
    "$BIN" network --packing "$PACKING" --out "$rust_dir" --profile "$PROFILE"
    ;;
  drainage)
    OUT=$yade_dir yade -x -n yade-scripts/drainage.py
    # shellcheck disable=SC2046
    "$BIN" run scenes/reference-drainage.toml $(schedule) --out "$rust_dir"
    ;;
  coupled)
    OUT=$yade_dir yade -x -n yade-scripts/drainage_dem.py
    # shellcheck disable=SC2046
    "$BIN" run scenes/coupled-n1000.toml $(schedule) --set "output.force_steps=[$FORCE_STEPS]" \
      --out "$rust_dir"
    ;;
  *)
    echo "make match: STAGE=$STAGE: expected network, drainage or coupled" >&2
    exit 2
    ;;
esac
report=$out/report-$STAGE.md
status=0
"$BIN" compare "$rust_dir" "$yade_dir" ${TOLERANCES:+--tolerances "$TOLERANCES"} --report "$report" || status=$?
echo "match ($STAGE): report $report, exit $status"
exit $status
