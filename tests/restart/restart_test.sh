#!/usr/bin/env bash
# End-to-end restart and crash tests through the real command line. Each case compares the
# final state bit for bit with an uninterrupted run of the same deck (tests/restart/restart.toml).
#
#   restart_test.sh CASE SEGDEM MERGE DECK WORKDIR [NP_FIRST NP_SECOND]
# CASE: exact (run half, resume to the end), stop_file, walltime, kill (SIGKILL mid-run, resume),
#       deck_change (a changed physics key is refused and named),
#       ranks (one checkpoint of NP_FIRST ranks resumed on 1, 2 and 3 ranks: each rank reads its
#       own particles; the run continues on the stored cell->rank map only on NP_FIRST ranks),
#       stored_map (a checkpoint's map moved to other ranks is the map the resumed run uses, by
#       the owner_rank its next snapshot records; without a map, or with a damaged one, the
#       default map; the same final state every time).
set -euo pipefail
case_name=$1 segdem=$2 merge=$3 deck=$4 work=$5
np_a=${6:-1} np_b=${7:-1}
here=$(cd "$(dirname "$0")" && pwd)
python=${SEGDEM_PYTHON:-/usr/bin/python3}
mpiexec=${MPIEXEC:-mpiexec}
full=0.08 half=0.04

rm -rf "$work"
mkdir -p "$work"
run() { # run NP ARGS...
  local np=$1
  shift
  "$mpiexec" -n "$np" --oversubscribe "$segdem" run "$deck" "$@"
}
fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# The reference: one uninterrupted run on NP_FIRST ranks.
run "$np_a" --out "$work/ref" >"$work/ref.log" 2>&1 || fail "reference run failed: $(tail -5 "$work/ref.log")"

case "$case_name" in
exact)
  run "$np_a" --out "$work/split" --set time.duration=$half >"$work/a.log" 2>&1 || fail "first half failed"
  [ -f "$work/split/checkpoint_a.h5" ] || fail "no checkpoint after the first half"
  run "$np_b" --resume "$work/split" --set time.duration=$full >"$work/b.log" 2>&1 ||
    fail "resume failed: $(tail -5 "$work/b.log")"
  "$python" "$here/compare_states.py" "$work/ref/final.h5" "$work/split/final.h5"
  # Every snapshot of the split run equals the uninterrupted one, none is duplicated or missing.
  ref_snaps=$(cd "$work/ref" && ls snap_*.h5)
  split_snaps=$(cd "$work/split" && ls snap_*.h5)
  [ "$ref_snaps" = "$split_snaps" ] || fail "snapshot sets differ: $ref_snaps vs $split_snaps"
  for s in $ref_snaps; do "$python" "$here/compare_states.py" "$work/ref/$s" "$work/split/$s" >/dev/null ||
    fail "snapshot $s differs"; done
  ;;
stop_file)
  mkdir -p "$work/stopped"
  touch "$work/stopped/STOP"
  run "$np_a" --out "$work/stopped" --overwrite >"$work/a.log" 2>&1 || fail "stopped run exited non-zero"
  grep -q "STOP file" "$work/a.log" || fail "the run did not say it stopped for the STOP file"
  [ ! -f "$work/stopped/final.h5" ] || fail "a stopped run must not write final.h5"
  # The honoured STOP file is renamed, so the resume below is not stopped again by it.
  [ ! -e "$work/stopped/STOP" ] || fail "the honoured STOP file is still there"
  [ -e "$work/stopped/STOP.honoured" ] || fail "the STOP file was not renamed to STOP.honoured"
  grep -q "renamed to .*STOP.honoured" "$work/a.log" || fail "the log does not say the STOP file was renamed"
  run "$np_b" --resume "$work/stopped" >"$work/b.log" 2>&1 || fail "resume failed: $(tail -5 "$work/b.log")"
  "$python" "$here/compare_states.py" "$work/ref/final.h5" "$work/stopped/final.h5"
  ;;
walltime)
  run "$np_a" --out "$work/budget" --walltime 0.05s >"$work/a.log" 2>&1 || fail "budgeted run exited non-zero"
  grep -q "walltime" "$work/a.log" || fail "the run did not say the walltime budget stopped it"
  run "$np_b" --resume "$work/budget" >"$work/b.log" 2>&1 || fail "resume failed: $(tail -5 "$work/b.log")"
  "$python" "$here/compare_states.py" "$work/ref/final.h5" "$work/budget/final.h5"
  ;;
kill)
  # Checkpoint every 0.01 s; SIGKILL the whole run once a few snapshots exist.
  "$mpiexec" -n "$np_a" --oversubscribe "$segdem" run "$deck" --out "$work/killed" \
    --set checkpoint.interval=0.01 >"$work/a.log" 2>&1 &
  launcher=$!
  for _ in $(seq 1 600); do
    [ -f "$work/killed/snap_000004.h5" ] && break
    sleep 0.05
  done
  # SIGKILL the ranks (children of the launcher) and the launcher: nothing gets to clean up.
  pkill -KILL -P "$launcher" 2>/dev/null || true
  kill -KILL "$launcher" 2>/dev/null || true
  wait "$launcher" 2>/dev/null || true
  sleep 0.5
  if pgrep -f -- "--out $work/killed" >/dev/null; then fail "the killed run is still running"; fi
  [ -f "$work/killed/snap_000004.h5" ] || fail "the run never got to snapshot 4: $(tail -5 "$work/a.log")"
  [ ! -f "$work/killed/final.h5" ] || fail "the run finished before it was killed; nothing was tested"
  # Nothing already written is damaged: every complete snapshot and checkpoint reads.
  for s in "$work"/killed/snap_*.h5 "$work"/killed/checkpoint_?.h5; do
    [ -f "$s" ] || continue
    "$python" -c "import h5py,sys; h5py.File(sys.argv[1],'r').close()" "$s" || fail "$s is damaged"
  done
  # A kill in the middle of a write leaves half-written .part files: plant some, as if the kill
  # had hit a snapshot and a checkpoint being written. The complete files must win.
  head -c 2000 "$work/killed/snap_000001.h5" >"$work/killed/snap_000099.h5.part"
  head -c 2000 "$work/killed/snap_000001.h5" >"$work/killed/checkpoint_b.h5.part"
  run "$np_b" --resume "$work/killed" >"$work/b.log" 2>&1 || fail "resume failed: $(tail -5 "$work/b.log")"
  "$python" "$here/compare_states.py" "$work/ref/final.h5" "$work/killed/final.h5"
  "$merge" "$work/killed" -o "$work/merged0.h5" >"$work/m0.log" 2>&1 || fail "merge of the resumed run failed: $(cat "$work/m0.log")"
  grep -q "snap_000099.h5.part" "$work/m0.log" || fail "merge did not warn about the leftover .part file"
  # A half-written snapshot is named by the merge tool, and --skip-bad goes on without it.
  cp "$work/killed/snap_000002.h5" "$work/killed/snap_000002.full"
  head -c 3000 "$work/killed/snap_000002.full" >"$work/killed/snap_000002.h5"
  if "$merge" "$work/killed" -o "$work/merged.h5" >"$work/m.log" 2>&1; then fail "merge accepted a truncated snapshot"; fi
  grep -q "snap_000002.h5" "$work/m.log" || fail "merge did not name the truncated file: $(cat "$work/m.log")"
  "$merge" "$work/killed" -o "$work/merged.h5" --skip-bad >"$work/m2.log" 2>&1 || fail "merge --skip-bad failed"
  ;;
deck_change)
  run "$np_a" --out "$work/changed" --set time.duration=$half >"$work/a.log" 2>&1 || fail "first half failed"
  if run "$np_b" --resume "$work/changed" --set contact.mu_pp=0.4 >"$work/b.log" 2>&1; then
    fail "a resume with a changed friction coefficient was accepted"
  fi
  grep -q "contact.mu_pp: 0.6 in the checkpoint, 0.4 in the deck" "$work/b.log" ||
    fail "the refusal does not name the change: $(cat "$work/b.log")"
  run "$np_b" --resume "$work/changed" --set contact.mu_pp=0.4 --allow-deck-change contact.mu_pp \
    >"$work/c.log" 2>&1 || fail "an explicitly allowed change was refused: $(tail -3 "$work/c.log")"
  ;;
ranks)
  run "$np_a" --out "$work/half" --set time.duration=$half >"$work/a.log" 2>&1 || fail "first half failed"
  for np in 1 2 3; do
    cp -r "$work/half" "$work/r$np"
    run "$np" --resume "$work/r$np" --set time.duration=$full >"$work/r$np.log" 2>&1 ||
      fail "resume on $np ranks failed: $(tail -5 "$work/r$np.log")"
    "$python" "$here/compare_states.py" "$work/ref/final.h5" "$work/r$np/final.h5" ||
      fail "the resume on $np ranks differs"
    if [ "$np" = "$np_a" ]; then
      want="decomposition: the checkpoint's cell->rank map ($np_a ranks, "
    else
      want="decomposition: the default map (the checkpoint's map is for $np_a ranks, this run has $np)"
    fi
    grep -qF -- "$want" "$work/r$np.log" || fail "the $np-rank resume does not say '$want': $(grep decomposition "$work/r$np.log")"
  done
  ;;
stored_map)
  # Static balance throughout: the first half's map is the default one, and no rebalance moves
  # a map before the snapshot that shows it. The resumes change balance.check_every back to the
  # deck's, which a resume accepts (balance.* moves ownership only).
  run "$np_a" --out "$work/half" --set time.duration=$half --set balance.method=static --set balance.check_every=50 >"$work/a.log" 2>&1 || fail "first half failed"
  cp "$work/half/checkpoint_a.h5" "$work/original_checkpoint.h5"
  cp -r "$work/half" "$work/nomap"
  cp -r "$work/half" "$work/damaged"
  for c in "$work"/half/checkpoint_?.h5; do "$python" "$here/cell_map.py" shift "$c"; done
  for c in "$work"/nomap/checkpoint_?.h5; do "$python" "$here/cell_map.py" drop "$c"; done
  for c in "$work"/damaged/checkpoint_?.h5; do "$python" "$here/cell_map.py" damage "$c"; done
  # Every cell moved to the next rank: the resumed run must continue on that map.
  run "$np_a" --resume "$work/half" --set time.duration=$full --set balance.method=static >"$work/b.log" 2>&1 || fail "resume failed: $(tail -5 "$work/b.log")"
  grep -qF "decomposition: the checkpoint's cell->rank map ($np_a ranks, " "$work/b.log" ||
    fail "the resume does not say it uses the stored map: $(grep decomposition "$work/b.log")"
  "$python" "$here/cell_map.py" owners "$work/half/snap_000005.h5" "$work/half/checkpoint_a.h5" ||
    fail "the snapshot after the resume was not written by the ranks of the stored map"
  "$python" "$here/compare_states.py" "$work/ref/final.h5" "$work/half/final.h5" || fail "the resume on the stored map differs"
  # A checkpoint without a map (an older segdem's) resumes on the default map.
  run "$np_a" --resume "$work/nomap" --set time.duration=$full --set balance.method=static >"$work/c.log" 2>&1 || fail "resume without a map failed: $(tail -5 "$work/c.log")"
  grep -qF "decomposition: the default map (the checkpoint holds no cell->rank map)" "$work/c.log" ||
    fail "the resume without a map does not say so: $(grep decomposition "$work/c.log")"
  "$python" "$here/cell_map.py" owners "$work/nomap/snap_000005.h5" "$work/original_checkpoint.h5" ||
    fail "the resume without a map did not continue on the default map"
  "$python" "$here/compare_states.py" "$work/ref/final.h5" "$work/nomap/final.h5" || fail "the resume without a map differs"
  # A damaged map is named and left out; the particle state is all a resume needs.
  run "$np_a" --resume "$work/damaged" --set time.duration=$full --set balance.method=static >"$work/d.log" 2>&1 || fail "resume with a damaged map failed: $(tail -5 "$work/d.log")"
  grep -qE "^warning: the cell->rank map of .*checkpoint_.\.h5 cannot be used \(.*/decomposition/owner row 5: rank 99, expected 0 \.\. $((np_a - 1))" "$work/d.log" ||
    fail "no warning naming the damaged row: $(grep -i 'warning\|decomposition' "$work/d.log")"
  "$python" "$here/compare_states.py" "$work/ref/final.h5" "$work/damaged/final.h5" || fail "the resume with a damaged map differs"
  ;;
*)
  fail "unknown case $case_name"
  ;;
esac
echo "PASS: $case_name ($np_a -> $np_b ranks)"
