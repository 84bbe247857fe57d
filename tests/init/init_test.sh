#!/usr/bin/env bash
# [init] from and damaged checkpoints, through the real command line.
#
#   init_test.sh CASE SEGDEM DECK WORKDIR
# CASE: roundtrip  (final.h5 -> [init] -> the state at step 0 equals the file bit for bit; the
#                   same run started from the checkpoint of the same step, and on 2 ranks, is
#                   bitwise identical; a feed on top keeps the ids and numbers on)
#       reject     (species names, out of domain, wall penetration, overlap with an explicit
#                   particle, a pinned sha256 and a resume with another bed: exit 2, named)
#       corrupt    (a checkpoint with a species out of range, a duplicate id, a NaN position:
#                   --resume exits 2 naming file, dataset and row)
set -euo pipefail
case_name=$1 segdem=$2 deck=$3 work=$4
here=$(cd "$(dirname "$0")" && pwd)
python=${SEGDEM_PYTHON:-/usr/bin/python3}
mpiexec=${MPIEXEC:-mpiexec}
check() { "$python" "$here/check_init.py" "$@"; }
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
run() { # run NP ARGS...
  local np=$1
  shift
  "$mpiexec" -n "$np" --oversubscribe "$segdem" run "$@"
}
# expect_refusal LOG PATTERN... : the last command exited 2 and its log names every pattern.
expect_refusal() {
  local code=$1 log=$2
  shift 2
  [ "$code" = 2 ] || fail "expected exit 2, got $code: $(tail -5 "$log")"
  for p in "$@"; do grep -qF -- "$p" "$log" || fail "message lacks '$p': $(cat "$log")"; done
}

rm -rf "$work"
mkdir -p "$work"
cd "$work"
# The source state: the restart deck's feed, 0.1 s (300 particles, most of them on the heap).
run 1 "$deck" --out src --set time.duration=0.1 >src.log 2>&1 || fail "source run failed: $(tail -5 src.log)"
[ -f src/final.h5 ] && [ -f src/checkpoint_a.h5 ] || fail "the source run wrote no final.h5 / checkpoint"
check nofeed "$deck" nofeed.toml
bed=$work/src/final.h5

case "$case_name" in
roundtrip)
  # Step 0 of a run from the file is the file, bit for bit (ids, species, x, v, omega).
  run 1 nofeed.toml --out a --set init.from="$bed" --set time.duration=0.002 \
    --set output.snapshot_interval=0.001 >a.log 2>&1 || fail "init run failed: $(tail -5 a.log)"
  check same-state "$bed" a/snap_000000.h5
  grep -q "^\[init\]" a/deck.resolved.toml || fail "the resolved deck has no [init]"
  grep -q "sha256 = \"$(sha256sum "$bed" | cut -c1-64)\"" a/deck.resolved.toml ||
    fail "the resolved deck does not pin the file's sha256"
  # The checkpoint of the same step holds the same particles: both starts evolve identically
  # (contact history is not carried from either), also on 2 ranks.
  run 1 nofeed.toml --out b --set init.from="$work/src/checkpoint_a.h5" --set time.duration=0.002 \
    --set output.snapshot_interval=0.001 >b.log 2>&1 || fail "init from checkpoint failed: $(tail -5 b.log)"
  check same-state "$bed" b/snap_000000.h5
  check same-state a/final.h5 b/final.h5
  run 2 nofeed.toml --out c --set init.from="$bed" --set time.duration=0.002 >c.log 2>&1 ||
    fail "2-rank init run failed: $(tail -5 c.log)"
  check same-state a/final.h5 c/final.h5
  # A relative path is taken from the deck's directory.
  mkdir -p decks
  sed 's/^\[time\]/[init]\nfrom = "..\/src\/final.h5"\n\n[time]/' nofeed.toml >decks/rel.toml
  run 1 decks/rel.toml --out d --set time.duration=0.002 >d.log 2>&1 || fail "relative path: $(tail -5 d.log)"
  check same-state a/final.h5 d/final.h5
  # The feed on top of the bed: ids kept, new ids continue after the largest.
  run 2 "$deck" --out e --set init.from="$bed" --set time.duration=0.02 --set feed.target_count=50 \
    >e.log 2>&1 || fail "feed on an init bed failed: $(tail -5 e.log)"
  check ids-kept "$bed" e/final.h5
  # Independent expectation: particles with no contacts continue from their saved state exactly
  # as an uninterrupted run does (Verlet's state is x, v and the force, and the force is gravity
  # alone both ways), so half a run + [init] + the other half equals the whole run bit for bit.
  { cat nofeed.toml
    printf '\n[[particle]]\nspecies = "small"\nposition = [0.01, 0.0, 0.1]\nvelocity = [0.1, -0.2, 0.3]\nomega = [5.0, -3.0, 1.0]\n'
    printf '\n[[particle]]\nspecies = "large"\nposition = [-0.01, 0.01, 0.11]\nvelocity = [-0.3, 0.0, -0.1]\nomega = [0.0, 2.0, 0.0]\n'
  } >freefall.toml
  run 1 freefall.toml --out ff_whole --set time.duration=0.02 >ff1.log 2>&1 || fail "free fall run failed: $(tail -5 ff1.log)"
  run 1 freefall.toml --out ff_half --set time.duration=0.01 >ff2.log 2>&1 || fail "free fall half failed"
  run 2 nofeed.toml --out ff_rest --set init.from="$work/ff_half/final.h5" --set time.duration=0.01 >ff3.log 2>&1 ||
    fail "free fall continued from init failed: $(tail -5 ff3.log)"
  check same-state ff_whole/final.h5 ff_rest/final.h5
  # segdem check reports it.
  "$segdem" check nofeed.toml --set init.from="$bed" >check.log 2>&1 || fail "check failed: $(cat check.log)"
  grep -q "Initial state (\[init\] from)" check.log || fail "segdem check does not report [init]"
  grep -q "^  \[init\] " check.log || fail "segdem check does not count the [init] particles"
  ;;
reject)
  # Species matched by name: a renamed deck species is refused, naming file and both lists.
  sed 's/name = "small"/name = "fine"/' nofeed.toml >renamed.toml
  set +e
  run 1 renamed.toml --out x1 --set init.from="$bed" >x1.log 2>&1
  expect_refusal $? x1.log "$bed" 'species "small"' 'the deck has "fine" and "large"' "init.from"
  # Out of the domain box.
  run 1 nofeed.toml --out x2 --set init.from="$bed" --set "domain.hi=[0.05, 0.05, 0.01]" >x2.log 2>&1
  expect_refusal $? x2.log "$bed" "/particles/all/position row" "outside the domain box"
  # Through a wall: the outlet plate raised by 3 mm under the heap.
  run 1 nofeed.toml --out x3 --set init.from="$bed" --set "wall[1].point=[0, 0, 0.003]" >x3.log 2>&1
  expect_refusal $? x3.log "$bed" "penetrates wall 'outlet-plate'" "particle id" "of its diameter"
  # An explicit particle on top of one of the bed.
  { cat nofeed.toml; printf '\n[[particle]]\nspecies = "small"\nposition = [%s]\n' "$(check position "$bed" 0)"; } >explicit.toml
  run 1 explicit.toml --out x4 --set init.from="$bed" >x4.log 2>&1
  expect_refusal $? x4.log "overlaps particle id" "particle[0].position"
  # A pinned hash that the file does not have.
  run 1 nofeed.toml --out x5 --set init.from="$bed" --set init.sha256=0000 >x5.log 2>&1
  expect_refusal $? x5.log "init.sha256" "$(sha256sum "$bed" | cut -c1-64)"
  # Not a segdem state; a missing file.
  echo "not hdf5" >junk.h5
  run 1 nofeed.toml --out x6 --set init.from="$work/junk.h5" >x6.log 2>&1
  expect_refusal $? x6.log "junk.h5" "init.from"
  run 1 nofeed.toml --out x7 --set init.from=missing/final.h5 >x7.log 2>&1
  expect_refusal $? x7.log "no such file" "missing/final.h5" "current directory"
  set -e
  # Resuming with another bed is refused (the sha256 is physics; the path is not).
  run 1 nofeed.toml --out y --set init.from="$bed" --set time.duration=0.002 >y.log 2>&1 || fail "init run failed"
  cp "$bed" moved.h5
  run 1 nofeed.toml --resume y --set init.from="$work/moved.h5" --set time.duration=0.003 >y2.log 2>&1 ||
    fail "resume with the same bed at another path was refused: $(tail -5 y2.log)"
  set +e
  run 1 nofeed.toml --resume y --set init.from="$work/src/checkpoint_a.h5" --set time.duration=0.004 >y3.log 2>&1
  expect_refusal $? y3.log "init.sha256"
  set -e
  ;;
corrupt)
  # A parallel resume checks each rank's block of rows: the refusal must name the same first bad
  # row of the file whichever rank read it (the last row is the last rank's), on 2 and 3 ranks.
  rm -f src/checkpoint_b.h5
  for np in 2 3; do
    for kind in species duplicate nan duplicate_far species_last next_id; do
      c="c${np}_$kind"
      rm -rf "$c"
      cp -r src "$c"
      rm -f "$c/final.h5"
      info=$(check corrupt "$c/checkpoint_a.h5" "$kind")
      last=$(sed -n 's/.*last_row=\([0-9]*\).*/\1/p' <<<"$info")
      next=$(sed -n 's/.*next_id=\([0-9]*\).*/\1/p' <<<"$info")
      set +e
      timeout 120 "$mpiexec" -n "$np" --oversubscribe "$segdem" run "$deck" --resume "$c" \
        --set time.duration=0.11 >"$c.log" 2>&1
      code=$?
      set -e
      case $kind in
      species) expect_refusal $code "$c.log" "$c/checkpoint_a.h5" "/particles/species row 3" "species index 7" ;;
      duplicate) expect_refusal $code "$c.log" "$c/checkpoint_a.h5" "/particles/id row 5" "duplicate id: row 4" ;;
      nan) expect_refusal $code "$c.log" "$c/checkpoint_a.h5" "/particles/position row 2" "not finite" ;;
      duplicate_far) expect_refusal $code "$c.log" "$c/checkpoint_a.h5" "/particles/id row $last (id " "duplicate id: row 0 has it too" ;;
      species_last) expect_refusal $code "$c.log" "$c/checkpoint_a.h5" "/particles/species row $last (id " "species index 7, expected 0 .. 1" ;;
      next_id) expect_refusal $code "$c.log" "$c/checkpoint_a.h5" "/particles/id row $last: id $next is not below the header's next_id $next" ;;
      esac
      [ "$(grep -c '^error' "$c.log")" = 1 ] || fail "not one error message: $(grep '^error' "$c.log")"
      grep -q "bug in migration" "$c.log" && fail "blamed on migration: $(cat "$c.log")"
    done
  done
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
