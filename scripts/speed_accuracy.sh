#!/bin/sh
# `make study`: what every knob costs and loses, measured by `twophase study`, written to
# docs/speed-accuracy.md (and the advice block of the README, between its study-advice markers).
#
#   scripts/speed_accuracy.sh [OUT]          (OUT: target/study)
#
# One study per knob, so that each error is that knob's alone (everything else at the scene's
# value, the reference at the knob's tightest value, or the one named with --reference):
#   drainage, both profiles, on reference-data/n1000 and reference-data/bench40k (rigid);
#   the coupled drainage, both profiles, on n1000 (and on bench40k with STUDY_40K_COUPLED=1:
#   Yade's protocol takes ~5 min there per run);
#   the REV ladder: twophase pack N = 1k, 5k, 20k, 40k × seeds 1, 2, 3, drained rigid.
# STUDY_QUICK=1 runs the n1000 drainage studies only (a minute; for trying the script).
# Every study starts afresh; STUDY_RESUME=1 keeps the finished runs of an interrupted one.
# STUDY_ONLY="NAME NAME ..." runs only the studies named; the others keep the directories of
# their last run (their study.md names the commit they were run at, and so does the document).
set -eu
OUT=${1:-target/study}
BIN=${BIN:-target/release/twophase}
JOBS=${JOBS:-2}
TWOPHASE_COMMIT=$(git describe --always --dirty 2>/dev/null || echo unknown)
export TWOPHASE_COMMIT
mkdir -p "$OUT"
LIST="$OUT/studies.txt"
: > "$LIST"

# study NAME TITLE SCENE ARGS...: one `twophase study`, its directory listed for the document
study() {
  name=$1 title=$2 scene=$3
  shift 3
  if [ -n "${STUDY_ONLY:-}" ] && ! printf ' %s ' $STUDY_ONLY | grep -q " $name "; then
    if [ -f "$OUT/$name/study.md" ]; then
      echo "== $name: kept from its last run" >&2
      printf '%s\t%s\t%s\n' "$name" "$title" "$*" >> "$LIST"
    else
      echo "== $name: not in STUDY_ONLY and never run: left out" >&2
    fi
    return 0
  fi
  echo "== $name: $title" >&2
  # a study resumes the finished runs it finds: only with STUDY_RESUME=1 (twophase study
  # itself refuses finished runs of another build: build.json)
  if [ "${STUDY_RESUME:-0}" = 0 ]; then rm -rf "${OUT:?}/$name"; fi
  "$BIN" study "$scene" --out "$OUT/$name" --jobs "$JOBS" "$@"
  printf '%s\t%s\t%s\n' "$name" "$title" "$*" >> "$LIST"
}

# the drainage knobs on one rigid scene (both profiles)
drainage_knobs() {
  tag=$1 scene=$2
  study "$tag-step" "$tag, rigid: pc step (schedule.step)" "$scene" --set profile=both \
    --vary schedule.step=1,0.3,0.1,0.03,0.01,0.003,0.001
  study "$tag-invasion" "$tag, rigid: stepped or event-resolved invasion" "$scene" \
    --set profile=both --vary drainage.invasion=stepped,event-resolved
  study "$tag-trapping" "$tag, rigid: when trapping is decided" "$scene" --set profile=both \
    --vary drainage.trapping_at=step-end,level,event
  study "$tag-msp" "$tag, rigid: tolerance of the MS-P root" "$scene" --set profile=both \
    --vary network.msp_tolerance=1e-2,1e-4,1e-6,1e-8,1e-10,1e-12,1e-14
  study "$tag-body" "$tag, rigid: pore-body radius" "$scene" --set profile=both \
    --vary network.body_radius=yade-scan,in-cell,exact
}

drainage_knobs n1000 scenes/reference-drainage.toml
if [ "${STUDY_QUICK:-0}" = 0 ]; then
  drainage_knobs bench40k scenes/drainage-bench40k.toml
  c=scenes/coupled-n1000.toml
  study n1000-check "n1000, coupled: iterations between equilibrium checks" $c \
    --set profile=both --vary deformation.step_equilibrium.check_interval=1000,300,100,30,10
  study n1000-unbalanced "n1000, coupled: unbalanced-force tolerance" $c --set profile=both \
    --vary deformation.step_equilibrium.unbalanced_tolerance=0.1,0.01,1e-3,1e-4,1e-5
  study n1000-damping "n1000, coupled: damping (reference: the scene's 0.4)" $c \
    --set profile=both --vary deformation.dem.damping=0.2,0.4,0.6,0.8,0.9
  study n1000-timestep "n1000, coupled: time-step safety factor" $c --set profile=both \
    --vary deformation.dem.timestep_safety=0.3,0.5,0.7,0.8,0.9
  study n1000-rebuild "n1000, coupled: re-triangulation every k steps (reference: every step)" \
    $c --set profile=both --vary deformation.rebuild_every=0,1,5,10 \
    --reference deformation.rebuild_every=1
  # the quasi-static criterion (docs/quasi-static.md) against a tight fixed-checks reference
  tight=deformation.step_equilibrium.mode=fixed-checks,deformation.step_equilibrium.check_interval=4000,deformation.step_equilibrium.unbalanced_tolerance=1e-5
  study n1000-mode "n1000, coupled: equilibrium criterion (reference: 4000 a check, unbalanced < 1e-5)" \
    $c --set profile=both --vary deformation.step_equilibrium.mode=fixed-checks,converged \
    --reference "$tight"
  study n1000-strain-tol "n1000, coupled, converged: strain tolerance (reference as above)" $c \
    --set profile=both --set deformation.step_equilibrium.mode=converged \
    --vary deformation.step_equilibrium.strain_tolerance=0.5,0.2,0.1,0.05,0.02 --reference "$tight"
  # the drainage's first pc steps run to the tight criterion (deformation.start_equilibrium)
  study n1000-start "n1000, coupled, converged: pc steps run to the start criterion first (reference as above)" \
    $c --set profile=both --set deformation.step_equilibrium.mode=converged \
    --vary deformation.start_steps=0,1,3,6 --reference "$tight"
  if [ "${STUDY_40K_COUPLED:-0}" != 0 ]; then
    c40=scenes/coupled-bench40k.toml
    study bench40k-check "bench40k, coupled: iterations between equilibrium checks" \
      $c40 --vary deformation.step_equilibrium.check_interval=1000,100,10
    # the other DEM knobs at 100 iterations a check (Yade's 1000 costs ~10 min a run here; the
    # check-interval study above gives what 100 loses against it)
    at100=deformation.step_equilibrium.check_interval=100
    study bench40k-unbalanced "bench40k, coupled, 100 a check: unbalanced-force tolerance" $c40 \
      --set $at100 --vary deformation.step_equilibrium.unbalanced_tolerance=0.1,0.01,1e-3
    study bench40k-damping "bench40k, coupled, 100 a check: damping (reference: the scene's 0.4)" \
      $c40 --set $at100 --vary deformation.dem.damping=0.2,0.4,0.8
    study bench40k-timestep "bench40k, coupled, 100 a check: time-step safety factor" $c40 \
      --set $at100 --vary deformation.dem.timestep_safety=0.3,0.5,0.8
    study bench40k-rebuild "bench40k, coupled, 100 a check: re-triangulation every k steps (reference: every step)" \
      $c40 --set $at100 --vary deformation.rebuild_every=0,1,10 --reference deformation.rebuild_every=1
  fi
  study rev "REV: twophase pack N × seed, rigid drainage" scenes/reference-drainage.toml \
    --set profile=both --grid --vary pack.n=1000,5000,20000,40000 --vary pack.seed=1,2,3
fi
python3 scripts/speed_accuracy.py "$OUT" docs/speed-accuracy.md README.md
