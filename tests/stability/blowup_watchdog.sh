#!/usr/bin/env bash
# H10 (issue #11): a run forced to a time step ~5 Rayleigh times (time.allow_large_dt) blows up
# within a few steps; the run must notice, stop with exit 3 naming the step and a particle id,
# write no final state (nothing that looks like a finished run), and keep the state at the stop
# as lost_step_N.h5 for a post-mortem.
#   blowup_watchdog.sh SEGDEM DECK WORKDIR
set -uo pipefail
segdem=$1 deck=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
timeout 120 "$segdem" run "$deck" --out "$work/run" --set time.dt=2.5e-4 \
  --set time.allow_large_dt=true --set time.duration=0.2 >"$work/log" 2>&1
status=$?
fail() { echo "FAIL: $*"; tail -5 "$work/log"; exit 1; }
[[ $status -eq 3 ]] || fail "exit $status, expected 3"
grep -Eq "^error: .*(particle id [0-9]+ at step [0-9]+|step [0-9]+.*particle)" "$work/log" ||
  fail "no step and particle id in the message"
[[ ! -e "$work/run/final.h5" ]] || fail "a final.h5 was written for a run that blew up"
# The state at the stop is kept for a post-mortem: a readable snapshot of that step.
dump=$(ls "$work"/run/lost_step_*.h5 2>/dev/null | head -n 1)
[[ -n "$dump" ]] || fail "no lost_step_*.h5 post-mortem"
/usr/bin/python3 -c "
import h5py, sys
f = h5py.File(sys.argv[1], 'r')
assert f.attrs['format'] == b'segdem-snapshot' or f.attrs['format'] == 'segdem-snapshot'
assert f.attrs['n_particles'] > 0 and 'force' in f['particles/all']
" "$dump" || fail "$dump is not a readable snapshot with forces"
echo "H10: stopped with exit 3: $(grep -m1 '^error:' "$work/log" | cut -c1-160)"
