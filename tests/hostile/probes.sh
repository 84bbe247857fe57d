#!/usr/bin/env bash
# Hostile-input probes through the real command line (issue 9, "Found" items 2-8): each case runs
# segdem or segdem-merge the way a new user did, and checks the exit status, the message and
# that nothing already written is lost. Every case failed (crash, hang, silent NaN, exit 0 for a
# run that did nothing, an input overwritten) before the fix it guards.
#
#   probes.sh CASE SEGDEM MERGE DECK WORKDIR
# DECK is tests/hostile/two_spheres.toml. CASE is one of the names in the table at the bottom.
set -uo pipefail
case_name=$1 segdem=$2 merge=$3 deck=$4 work=$5
python=${SEGDEM_PYTHON:-/usr/bin/python3}
mpiexec=${MPIEXEC:-mpiexec}

rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1

fail() {
  echo "FAIL: $case_name: $*" >&2
  exit 1
}
# expect STATUS LOG REGEX...: the last command's status, and each regex in LOG (stdout + stderr).
expect() {
  local want=$1 log=$2
  shift 2
  [ "$status" -eq "$want" ] || fail "exit status $status, expected $want; output:
$(tail -n 20 "$log")"
  for re in "$@"; do
    grep -Eq -- "$re" "$log" || fail "no /$re/ in the output:
$(tail -n 20 "$log")"
  done
}
# run LOG ARGS...: segdem with a time bound (a hang is a failure, not a stuck test).
run() {
  local log=$1
  shift
  timeout 120 "$segdem" "$@" >"$log" 2>&1
  status=$?
}
listing() { # names, sizes and checksums of every file in a folder
  (cd "$1" && for f in $(ls -A); do echo "$f $(cksum <"$f")"; done)
}

case "$case_name" in
check_dev_zero)
  # Read forever (memory grew ~190 MB/s) before; now a device is refused at once.
  run log check /dev/zero
  expect 2 log "^error: cannot read deck '/dev/zero': not a regular file" "expected a TOML file"
  ;;
check_huge_deck)
  head -c 17000000 /dev/zero | tr '\0' '#' >huge.toml
  run log check huge.toml
  expect 2 log "^error: cannot read deck 'huge.toml': 17000000 bytes: expected a deck of at most 16 MiB"
  ;;
check_step_overflow)
  # Printed -9223372036854775808 steps and "deck OK" before.
  run log check "$deck" --set time.dt=1e-30
  expect 2 log "^error: --set time.dt=1e-30: time.dt = 1e-30: time.duration / time.dt = 0.004 s / 1e-30 s = 4e\+27 steps: expected at most 1e\+12 steps"
  run log2 check "$deck" --set time.duration=1e30
  expect 2 log2 "^error: --set time.duration=1e30: time.duration = 1e30: .* steps: expected at most 1e\+12 steps"
  ;;
run_step_overflow)
  # Ran 0 steps, wrote final.h5 and exited 0 before. Now refused before any output exists.
  run log run "$deck" --out out --set time.duration=1e30
  expect 2 log "^error: --set time.duration=1e30: .*expected at most 1e\+12 steps"
  [ ! -e out ] || fail "a refused run left an output folder: $(ls -A out)"
  ;;
check_feed_attempts)
  # A feed with 1e9 attempts per particle ignored SIGTERM for minutes; now bounded.
  run log check "$deck" --set feed.shape=circle --set 'feed.center=[0,0,0.02]' \
    --set feed.diameter=0.01 --set feed.region_height=0.005 --set feed.mass_rate=0.01 \
    --set feed.target_count=10 --set feed.max_attempts=1000000000
  expect 2 log "feed.max_attempts = 1000000000: expected 1 <= max_attempts <= 10000"
  ;;
check_coincident_particles)
  # Two [[particle]]s at the same position gave NaN in every snapshot, exit 0.
  run log check "$deck" --set 'particle[1].position=[0.0,0.0,0.005]'
  expect 2 log "particle\[1\].position = \[0.0,0.0,0.005\]: at the same position as particle\[0\]: expected explicit particles not to overlap"
  run log2 check "$deck" --set 'particle[1].position=[0.001,0.0,0.005]'
  expect 2 log2 "overlaps particle\[0\] .*centre distance 0.001 m < sum of radii 0.002 m"
  ;;
nan_stops_the_run)
  # With the opt-in the pair is accepted and the state turns NaN: the run must stop with the
  # step, the particle id and a last state, exit non-zero, no checkpoint or final state. The
  # forces of the initial state are evaluated before the first step (issue 11), so the
  # coincident pair's NaN force is found at once, at step 0, before any snapshot is written.
  timeout 120 "$mpiexec" -n 2 --oversubscribe "$segdem" run "$deck" --out out \
    --set 'particle[1].position=[0.0,0.0,0.005]' --set 'particle[1].allow_overlap=true' \
    >log 2>&1
  status=$?
  expect 3 log "^error: the state is not finite at step 0 " \
    "particle 0 \(species 'small', rank [01]\): non-finite force \[nan, nan, nan\]" \
    "2 particles have non-finite values" "the last state written to out/nonfinite_step_000000000.h5"
  "$python" - out/nonfinite_step_000000000.h5 <<'PY' || fail "the last state is not readable or not the NaN state"
import h5py, math, sys
with h5py.File(sys.argv[1], "r") as f:
    x = f["particles/all/position"][...]
    force = f["particles/all/force"][...]
    assert len(x) == 2 and all(math.isfinite(v) for v in x.flatten()), x
    assert all(math.isnan(v) for v in force.flatten()), force
PY
  [ ! -e out/final.h5 ] || fail "a NaN run wrote final.h5"
  ! ls out/checkpoint_* >/dev/null 2>&1 || fail "a NaN run wrote a checkpoint"
  ;;
stop_file_is_consumed)
  # The STOP file stayed, so every --resume stopped again after 10 steps and exited 0.
  mkdir out && touch out/STOP
  run log run "$deck" --out out --overwrite --set time.duration=0.003
  expect 0 log "the STOP file was honoured and renamed to out/STOP.honoured" \
    "stopped at step 10 by a STOP file" \
    "continue with: segdem run .* --resume out --set time.duration=0.003$"
  [ ! -e out/STOP ] || fail "the STOP file is still there"
  [ -e out/STOP.honoured ] || fail "no STOP.honoured"
  # The hint, as printed, continues the run to its end.
  hint=$(grep -o -- '--resume out.*$' log)
  # shellcheck disable=SC2086
  run log2 run "$deck" $hint
  expect 0 log2 "final state: out/final.h5"
  ! grep -q "stopped at step" log2 || fail "the resume stopped again: $(grep 'stopped at' log2)"
  [ -f out/final.h5 ] || fail "no final.h5 after the resume"
  ;;
resume_complete)
  # Ran 0 steps, rewrote final.h5 (keeping an undocumented final_step_N.h5) and printed a timing
  # table with %wall 50131.7 before. Now: says it is complete, writes nothing, exit 0 (a job
  # chain that resubmits a finished job must not fail, and must not loop on it either).
  run log run "$deck" --out out --set time.duration=0.003
  expect 0 log "final state: out/final.h5"
  before=$(listing out)
  run log2 run "$deck" --resume out --set time.duration=0.003 --set contact.mu_pw=0.6
  expect 0 log2 "^run out is already complete: its newest checkpoint out/checkpoint_.\.h5 is at step 300 \(t = 0.003 s\)" \
    "nothing to do, nothing written" \
    "To run it longer: segdem run .* --resume out --set contact.mu_pw=0.6 --set time.duration=<a longer time in s>"
  ! grep -q "phase .*%wall" log2 || fail "a run that did nothing printed a timing table"
  [ "$(listing out)" = "$before" ] || fail "the folder of a complete run changed"
  ;;
resume_over_run)
  # A duration behind the checkpoint ran 0 steps and "finished" with exit 0 before.
  run log run "$deck" --out out --set time.duration=0.003
  before=$(listing out)
  run log2 run "$deck" --resume out --set time.duration=0.001
  expect 2 log2 "^error: --resume out: time.duration = 0.001 s ends at step 100, before its newest checkpoint out/checkpoint_.\.h5 is at step 300 \(t = 0.003 s\): nothing would run; expected time.duration > 0.003 s"
  [ "$(listing out)" = "$before" ] || fail "the refused resume changed the folder"
  ;;
resume_unreadable_newest)
  # An unreadable newest checkpoint was skipped without a word before: the resume went back to
  # the older one and ran its steps again silently. Now it says which file and why.
  run log run "$deck" --out out --set time.duration=0.003 --set checkpoint.interval=0.001
  expect 0 log "final state: out/final.h5"
  newest=$(ls -t out/checkpoint_?.h5 | head -n1)
  head -c 3000 "$newest" >cut.h5 && mv cut.h5 "$newest"
  run log2 run "$deck" --resume out --set time.duration=0.004 --set checkpoint.interval=0.001
  expect 0 log2 "^warning: skipped $newest: .* \(resumed from out/checkpoint_.\.h5 instead: any steps the skipped file had beyond it are run again\)"
  ;;
no_checkpoint_yet)
  # A run that ended before its first checkpoint left a folder that --resume refused and that
  # --out sent back to --resume. Now both say there is nothing to continue and how to restart.
  mkdir out && echo "partial" >out/snap_000000.h5
  run log run "$deck" --resume out
  expect 2 log "^error: --resume out: no valid checkpoint" "start the run again with --out out --overwrite"
  run log2 run "$deck" --out out
  expect 2 log2 "^error: output directory 'out' already exists and holds no checkpoint to continue from; choose another --out or pass --overwrite"
  ;;
cli_errors_prefixed)
  # Command-line errors had no "error:" prefix before (deck errors had it).
  run log run "$deck"
  expect 2 log "^error: run: needs --out DIR" "--help' for the usage"
  run log2 run "$deck" --out x --no-such-flag
  expect 2 log2 "^error: The following argument was not expected: --no-such-flag"
  run log3 check
  expect 2 log3 "^error: deck is required"
  run log5 nosuchcmd
  expect 2 log5 "^error: unknown command 'nosuchcmd': expected one of check, keys, run"
  run log4 keys no_such_table
  expect 2 log4 "^error: unknown deck table 'no_such_table': expected one of run, domain"
  ;;
check_and_run_report)
  # check gave no cost in core-hours, a failed --write-resolved exited 1 (a write failure is 4
  # everywhere now), and run printed the whole resolved deck instead of one line.
  run log check "$deck"
  # 2 particles x 400 steps x 110 ns = 2.444e-8 core-hours
  expect 0 log "particle-steps +800 " "core-hours +2\.444e-08 +at 110 ns per particle-step"
  run log2 check "$deck" --write-resolved no/such/dir/deck.toml
  expect 4 log2 "^error: --write-resolved: cannot write 'no/such/dir/deck.toml'"
  run log3 run "$deck" --out out --set time.duration=0.001
  expect 0 log3 "^scene: two-spheres: 1 species \(small 2 mm\), 1 wall, 2 \[\[particle\]\], dt 1e-05 s, duration 0.001 s \(100 steps\); resolved deck in out/deck.resolved.toml"
  ! grep -q "^\[contact\]" log3 || fail "the run printed the resolved deck"
  grep -q "^\[contact\]" out/deck.resolved.toml || fail "no resolved deck file"
  ;;
deck_change_merges)
  # --allow-deck-change made a run segdem-merge refused; --skip-bad then dropped every later
  # snapshot. Now the change is recorded and merges, and is named in the merged file.
  run log run "$deck" --out out --set time.duration=0.002
  expect 0 log
  run log2 run "$deck" --resume out --set contact.mu_pp=0.4 --allow-deck-change contact.mu_pp
  expect 0 log2 "deck change allowed \(--allow-deck-change\), recorded in out/deck_changes.toml: contact.mu_pp: 0.6 in the checkpoint, 0.4 in the deck" \
    "^warning: the checkpoint was written by a run with --set time.duration=0.002, which this resume does not repeat"
  "$merge" out >mlog 2>&1
  status=$?
  expect 0 mlog "merged 5 snapshots, 2 particles across 1 recorded deck change"
  "$python" - out/run.h5 <<'PY' || fail "the merged file does not record the change"
import h5py, sys
with h5py.File(sys.argv[1], "r") as f:
    a = f["parameters/deck"].attrs
    changes = [c.decode() if isinstance(c, bytes) else c for c in a["deck_changes"]]
    assert len(changes) == 1 and "step 200" in changes[0], changes
    assert "contact.mu_pp: 0.6 in the checkpoint, 0.4 in the deck" in changes[0], changes
    assert len(a["deck_sha256_all"]) == 2
PY
  # Without the record the change is refused, and --skip-bad does not quietly drop the rest.
  cp -r out copy && rm copy/deck_changes.toml copy/run.h5 copy/run.xdmf
  "$merge" copy >m2 2>&1
  status=$?
  expect 2 m2 "copy/snap_000003.h5': deck_sha256 .* records no such change"
  "$merge" copy --skip-bad >m3 2>&1
  status=$?
  expect 2 m3 "1 later snapshots share its deck: the run's deck changed at step 300, and --skip-bad leaves out single bad snapshots, not the rest of a run"
  [ ! -e copy/run.h5 ] || fail "a refused merge wrote run.h5"
  ;;
merge_never_overwrites_input)
  run log run "$deck" --out out
  expect 0 log
  before=$(listing out)
  for target in out/snap_000004.h5 out/./snap_000001.h5 out/final.h5 out/checkpoint_a.h5 \
    out/particles.h5 ../"$(basename "$work")"/out/snap_000000.h5; do
    "$merge" out -o "$target" --overwrite >mlog 2>&1
    status=$?
    expect 2 mlog "^error: '.*' is a file of the run in 'out' .*the merge never writes over its input, not even with --overwrite"
  done
  ln -s snap_000002.h5 out/alias.h5
  before=$(listing out)
  "$merge" out -o out/alias.h5 --overwrite >mlog 2>&1
  status=$?
  expect 2 mlog "'out/alias.h5' is a file of the run"
  [ "$(listing out)" = "$before" ] || fail "an input changed"
  # A target outside the run's files still works, and --overwrite still replaces it.
  "$merge" out -o out/merged.h5 >mlog 2>&1 && "$merge" out -o out/merged.h5 --overwrite >mlog 2>&1
  status=$?
  expect 0 mlog "merged 5 snapshots"
  ;;
sigterm_during_feed)
  # A feed at its largest attempt count against a crowded inlet (a point inlet: every attempt
  # after the first in an event lands on the same spot), an event every step: SIGTERM must stop
  # the run within seconds with a checkpoint, exit 0.
  "$segdem" run "$deck" --out out --set time.duration=100 --set feed.shape=circle \
    --set 'feed.center=[0,0,0.02]' --set feed.diameter=0.002 --set feed.region_height=0.002 \
    --set feed.mass_rate=1000 --set feed.interval=1e-5 --set feed.target_count=100000000 \
    --set feed.max_attempts=10000 --set output.snapshot_interval=0 >log 2>&1 &
  pid=$!
  sleep 3
  kill -0 "$pid" 2>/dev/null || fail "the run ended by itself: $(tail -5 log)"
  kill -TERM "$pid"
  start=$(date +%s)
  for _ in $(seq 1 100); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  if kill -0 "$pid" 2>/dev/null; then
    kill -KILL "$pid"
    fail "SIGTERM was not honoured within 10 s"
  fi
  wait "$pid"
  status=$?
  echo "stopped $(($(date +%s) - start)) s after SIGTERM"
  expect 0 log "stopped at step [0-9]+ by a stop signal" "continue with: segdem run"
  [ -f out/checkpoint_a.h5 ] || fail "no checkpoint"
  ;;
*)
  fail "unknown case"
  ;;
esac
echo "PASS: $case_name"
