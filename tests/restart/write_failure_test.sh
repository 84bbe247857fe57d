#!/usr/bin/env bash
# A write that fails on one rank in the middle of a collective HDF5 write (disk full, quota, an
# I/O error there) must stop every rank with one clear message naming the file, exit non-zero,
# never hang, and leave every file written before exactly as it was (the failed file's .part is
# removed, nothing is renamed). The failure is real to the code above the HDF5 layer: the
# test-only hook SEGDEM_TEST_FAIL_WRITE (io/h5_file.hpp) makes one rank's H5Dwrite, or its
# H5Fclose, report an error after the collective call, as an I/O error on that rank would.
#
#   write_failure_test.sh CASE SEGDEM DECK WORKDIR
# CASE: checkpoint (rank 1 fails writing /particles/position of a checkpoint)
#       snapshot   (rank 0, the one that renames, fails writing /particles/all/velocity)
#       close      (rank 1 fails closing the first file it writes)
# Each case then resumes without the failure and must end bit for bit where an uninterrupted
# run ends: what was kept is a valid state.
set -euo pipefail
case_name=$1 segdem=$2 deck=$3 work=$4
here=$(cd "$(dirname "$0")" && pwd)
python=${SEGDEM_PYTHON:-/usr/bin/python3}
mpiexec=${MPIEXEC:-mpiexec}
first=0.03 full=0.05

fail() {
  echo "FAIL: $case_name: $*" >&2
  exit 1
}
run() { # run ARGS... (2 ranks, bounded: a hang is a failure)
  timeout 120 "$mpiexec" -n 2 --oversubscribe -x SEGDEM_TEST_FAIL_WRITE "$segdem" run "$deck" \
    --set checkpoint.interval=0.01 "$@"
}
# The balancer's logs are appended to by every run, a failed one too: they are checked apart
# (what they held before must still be there, unchanged, at their start).
appended_logs="balance.csv rebalance.csv"
listing() { # name and checksum of every file in a folder but the appended logs
  (cd "$1" && for f in $(ls -A); do
    case " $appended_logs " in *" $f "*) continue ;; esac
    echo "$f $(cksum <"$f")"
  done)
}
keep_logs() { for f in $appended_logs; do [ ! -f "out/$f" ] || cp "out/$f" "before.$f"; done; }
check_logs() {
  for f in $appended_logs; do
    [ -f "before.$f" ] || continue
    cmp -s -n "$(stat -c %s "before.$f")" "before.$f" "out/$f" ||
      fail "out/$f: its earlier content changed (it may only grow)"
  done
}

rm -rf "$work"
mkdir -p "$work"
cd "$work"
export SEGDEM_TEST_FAIL_WRITE=
run --out ref --set time.duration=$full >ref.log 2>&1 || fail "reference run failed: $(tail -5 ref.log)"
run --out out --set time.duration=$first >a.log 2>&1 || fail "first run failed: $(tail -5 a.log)"
before=$(listing out)
keep_logs

case "$case_name" in
checkpoint)
  inject=1:particles/position:1 file=out/checkpoint_
  ;;
snapshot)
  inject=0:particles/all/velocity:1 file=out/snap_000004.h5
  ;;
close)
  inject=1:@close:1 file=out/snap_000004.h5
  ;;
*) fail "unknown case" ;;
esac

set +e
SEGDEM_TEST_FAIL_WRITE=$inject run --resume out --set time.duration=$full >b.log 2>&1
status=$?
set -e
[ "$status" -ne 124 ] || fail "the run hung after the injected failure (killed by timeout)"
[ "$status" -ne 0 ] || fail "the run exited 0 after a failed write: $(tail -5 b.log)"
grep -q "^error: .*'$file.*' was not written: .*test failure injected by SEGDEM_TEST_FAIL_WRITE=$inject" b.log ||
  fail "no error naming $file: $(grep -v '^ *step\|^ *[0-9]' b.log | tail -8)"
[ "$(grep -c '^error' b.log)" = 1 ] || fail "not one error message: $(grep '^error' b.log)"
! ls out/*.part >/dev/null 2>&1 || fail "a .part file was left: $(ls out/*.part)"
after=$(listing out)
check_logs
if [ "$case_name" = checkpoint ]; then
  # The snapshot before the checkpoint was written, and the XDMF index with it; every file that
  # existed is unchanged.
  [ -f out/snap_000004.h5 ] || fail "the snapshot before the failed checkpoint is missing"
  while read -r line; do
    name=${line%% *}
    [ "$name" = particles.xdmf ] && continue
    grep -qxF -- "$line" <<<"$after" || fail "$name changed: before '$line', after '$(grep "^$name " <<<"$after")'"
  done <<<"$before"
else
  [ "$after" = "$before" ] || fail "the run directory changed:
before:
$before
after:
$after"
fi

# What was kept resumes to the same end as the uninterrupted run.
run --resume out --set time.duration=$full >c.log 2>&1 || fail "the resume after the failure failed: $(tail -5 c.log)"
"$python" "$here/compare_states.py" ref/final.h5 out/final.h5 || fail "the resumed run differs from the uninterrupted one"
echo "PASS: $case_name"
