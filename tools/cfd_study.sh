#!/bin/bash
# The coupled CFD's baseline study and scenario subset (docs/validation.md, section
# "The coupled CFD"): three resolutions at a fixed 2 mm clearance, the domain doubled,
# the sub-grid film's parameter, and the scenario cases, each a `capsim run`, then
# `tools/cfd_table.py OUT` prints the tables. ~4-5 CPU hours on this machine; runs two
# at a time. Usage: tools/cfd_study.sh OUT [JOBS]
set -euo pipefail
out=${1:?usage: tools/cfd_study.sh OUT [JOBS]}
jobs=${2:-2}
mkdir -p "$out"
bin=${CAPSIM:-target/release/capsim}
B2="--set fluid.model=cfd --set fluid.cfd.cell=2e-3 --set fluid.cfd.clearance=2e-3"
run() { # name, args...
  local name=$1; shift
  /usr/bin/time -v "$bin" run --out "$out" --name "$name" "$@" > "$out/$name.log" 2> "$out/$name.time"
}
export -f run; export out bin
{
  echo "h2.0 $B2"
  echo "h2.0L $B2 --set fluid.cfd.length=0.16"
  echo "h1.5 --set fluid.model=cfd --set fluid.cfd.cell=1.5e-3 --set fluid.cfd.clearance=2e-3 --set fluid.cfd.length=0.081"
  echo "h1.0 --set fluid.model=cfd --set fluid.cfd.cell=1e-3 --set fluid.cfd.clearance=2e-3"
  echo "h2.0f2e-4 $B2 --set fluid.cfd.film=2e-4"
  echo "h2.0f2e-3 $B2 --set fluid.cfd.film=2e-3"
  S="$B2 --set fluid.cfd.pictures=[0.0,0.4,0.8] --set fluid.cfd.fields=false --set fluid.cfd.checkpoint_interval=0"
  echo "s1_c0.2_v0.3 $S --set fluid.coverage=0.2"
  echo "s1_c0.8_v0.3 $S --set fluid.coverage=0.8"
  for la in 0.0025 0.004 0.0055 0.007 0.0085; do
    echo "s3_la$la $S --set fluid.viscosity=0.2 --set fluid.density=1040.0 --set capsule.end_semi_axis=$la"
  done
  echo "s1_c0.5_v0.1 $S --set fluid.viscosity=0.1 --set fluid.density=1010.0"
  echo "s1_c0.5_v0.5 $S --set fluid.viscosity=0.5 --set fluid.density=1090.0"
} | xargs -P "$jobs" -L 1 bash -c 'run "$@"' _
python3 tools/cfd_table.py "$out"
