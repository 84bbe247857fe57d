#!/usr/bin/env bash
# segdem-make-checkpoint: a synthetic checkpoint that segdem resumes (its state passes every
# check of a resume), on the stored map at the writer's rank count and on the default map at
# another, to the same final state bit for bit; --report-memory prints every rank's peak after
# reading; a count the box cannot hold is refused.
#
#   test_make_checkpoint.sh MAKE SEGDEM DECK WORKDIR
set -euo pipefail
make=$1 segdem=$2 deck=$3 work=$4
here=$(cd "$(dirname "$0")" && pwd)
python=${SEGDEM_PYTHON:-/usr/bin/python3}
mpiexec=${MPIEXEC:-mpiexec}
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
mpi() { # mpi NP PROGRAM ARGS... (bounded: a hang is a failure)
  local np=$1
  shift
  timeout 300 "$mpiexec" -n "$np" --oversubscribe "$@"
}
rm -rf "$work"
mkdir -p "$work"
cd "$work"

mpi 2 "$make" "$deck" gen --particles 6000 >gen.log 2>&1 || fail "generator failed: $(cat gen.log)"
grep -q "wrote gen/checkpoint_a.h5: 6000 particles" gen.log || fail "no summary: $(cat gen.log)"
"$python" - gen/checkpoint_a.h5 <<'PY' || fail "the checkpoint is not what the generator says"
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    ids = f["particles/id"][...]
    assert ids.size == 6000 and np.unique(ids).size == 6000, ids.size
    assert f.attrs["expected_particles"] == 6000 and f.attrs["next_id"] == 6000
    m = f["history/owner"].shape[0]
    assert 1.9 * 6000 < m <= 2 * 6000, m
    d = f["decomposition/owner"]
    assert d.attrs["n_ranks"] == 2 and set(np.unique(d[...])) == {0, 1}
PY
for np in 2 3; do
  cp -r gen "r$np"
  mpi "$np" "$segdem" run "$deck" --resume "r$np" --report-memory --set output.final_state=true \
    >"r$np.log" 2>&1 || fail "resume on $np ranks failed: $(tail -5 "r$np.log")"
  grep -qE "^memory after loading the checkpoint: peak resident set \(VmHWM\) rank 0 [0-9.]+ MiB(, rank [0-9] [0-9.]+ MiB){$((np - 1))}$" "r$np.log" ||
    fail "no memory line for $np ranks: $(grep memory "r$np.log")"
done
grep -qF "decomposition: the checkpoint's cell->rank map (2 ranks" r2.log || fail "2 ranks: not on the stored map"
grep -qF "decomposition: the default map (the checkpoint's map is for 2 ranks, this run has 3)" r3.log ||
  fail "3 ranks: not on the default map"
"$python" "$here/../restart/compare_states.py" r2/final.h5 r3/final.h5 || fail "2 and 3 ranks differ"
# A resume that only reads and checks (the checkpoint is at the end of the run).
cp -r gen done
mpi 2 "$segdem" run "$deck" --resume done --report-memory --set time.duration=1e-5 >done.log 2>&1 ||
  fail "read-only resume failed: $(tail -5 done.log)"
grep -q "is already complete" done.log && grep -q "^memory after reading the checkpoint: " done.log ||
  fail "read-only resume: $(cat done.log)"
set +e
mpi 1 "$make" "$deck" big --particles 100000000 >big.log 2>&1
status=$?
set -e
[ "$status" = 2 ] && grep -q "^error: .*the domain box holds at most [0-9]* particles" big.log ||
  fail "an impossible count was not refused (exit $status): $(cat big.log)"
echo "PASS"
