#!/bin/sh
# The coupled drainage of n1000 (docs/coupled-protocol.md): how the Rust yade profile compares
# with Yade, against how Yade compares with itself when its start is perturbed by 1e-12; and how
# much the exact profile's interfacial-tension (contact-line) term changes the strain curve.
#
#   scripts/study_coupled.sh [OUT]        (≈ 1 minute: four 150-step coupled runs)
#
# Writes OUT/report.md (default results/study-coupled) with one strain table per comparison
# (peak strain, pc̄ at the peak, final strain, L2 distance of the curves, shape).
set -eu
OUT=${1:-results/study-coupled}
BIN=${BIN:-target/release/twophase}
REF=reference-data/n1000
mkdir -p "$OUT"
root=$(pwd)
scene() { # profile contact_lines dir
  case "$3" in /*) dir=$3 ;; *) dir=$root/$3 ;; esac
  sed "s/profile = \"yade\"/profile = \"$1\"/; s|^\[deformation\]|[forces]\ncontact_lines = \"$2\"\n\n[deformation]|; s|\"../reference-data|\"$root/reference-data|; s|dir = .*|dir = \"$dir\"|; s|^force_steps = .*|force_steps = [0, 50, 149]|" scenes/coupled-n1000.toml
}
scene yade msp "$OUT/rust-yade" > "$OUT/rust-yade.toml"
scene exact msp "$OUT/rust-exact" > "$OUT/rust-exact.toml"
scene exact msp-normal-only "$OUT/rust-exact-normal-only" > "$OUT/rust-exact-normal-only.toml"
scene exact solid-lines "$OUT/rust-exact-no-tension" > "$OUT/rust-exact-no-tension.toml"
for s in rust-yade rust-exact rust-exact-normal-only rust-exact-no-tension; do
  $BIN run "$OUT/$s.toml" >/dev/null 2>&1
done
{
  echo "# Coupled drainage of n1000: agreement and the interfacial-tension term"
  echo
  echo "Made by \`scripts/study_coupled.sh\`; each table is the strain section of \`twophase compare A B\`."
  for pair in "$REF/yade-coupled $REF/yade-coupled-perturbed Yade vs Yade with its start perturbed by 1e-12" \
              "$OUT/rust-yade $REF/yade-coupled Rust yade profile vs Yade" \
              "$OUT/rust-exact $OUT/rust-exact-no-tension exact profile: with vs without the contact-line tension" \
              "$OUT/rust-exact $OUT/rust-exact-normal-only exact profile: full tension vs its normal part only" \
              "$OUT/rust-exact $OUT/rust-yade exact vs yade profile"; do
    set -- $pair
    a=$1; b=$2; shift 2
    echo
    echo "## $*"
    echo
    echo "A = \`$a\`, B = \`$b\`"
    echo
    $BIN compare --no-gate "$a" "$b" | sed -n '/^## wrc.csv: strain_yy/,/^## pore_states/p' | sed '1d;$d'
  done
} > "$OUT/report.md"
echo "report: $OUT/report.md"
