#!/usr/bin/env bash
# End to end: the demo deck on 1 rank, then the final state is checked (check_demo_final.py).
# The run itself stops with an error if a particle is lost (the count is checked at every
# neighbour rebuild), so finishing is part of the test.
#   run_demo_e2e.sh SEGDEM DECK WORKDIR
set -euo pipefail
segdem=$1 deck=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
"${MPIEXEC:-mpiexec}" -n 1 "$segdem" run "$deck" --out "$work" --set output.snapshot_interval=0 \
  >"$work.log" 2>&1 || { tail -20 "$work.log"; exit 1; }
grep -E "^feed:|^performance:" "$work.log"
target=$(sed -n 's/^target_count = \([0-9]*\).*/\1/p' "$deck")
"${SEGDEM_PYTHON:-/usr/bin/python3}" "$here/check_demo_final.py" "$work/final.h5" "$target"
