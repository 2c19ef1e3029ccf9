#!/bin/sh
# Make one reference case folder: packing.txt, yade-network/, yade-drainage/, provenance.toml,
# tolerances.toml.  Run from the repository root.
#
#   N=1000 SEED=1 yade-scripts/make_case.sh reference-data/n1000
#   N=30 SEED=1 BOX=1 COMPACT=0 PSD_SCALE=0.3 yade-scripts/make_case.sh reference-data/loose30
#
# N, SEED, BOX, COMPACT, PSD_SCALE go to make_packing.py; the drainage uses drainage.py's
# defaults (the example's schedule).  SKIP_PACKING=1 keeps an existing packing.txt.
# NOTE="text" is stored in provenance.toml.
set -eu
case_dir=${1:?usage: make_case.sh CASE_DIR}
here=$(dirname "$0")
mkdir -p "$case_dir"
if [ "${SKIP_PACKING:-0}" != 1 ]; then
    OUT="$case_dir/packing.txt" nice yade -x -n "$here/make_packing.py"
fi
PACKING="$case_dir/packing.txt" OUT="$case_dir/yade-network" nice yade -x -n "$here/network.py"
PACKING="$case_dir/packing.txt" OUT="$case_dir/yade-drainage" nice yade -x -n "$here/drainage.py"
python3 "$here/write_provenance.py" "$case_dir" ${NOTE:-}
if [ ! -e "$case_dir/tolerances.toml" ]; then
    cp "$here/tolerances.toml" "$case_dir/tolerances.toml"
fi
