#!/usr/bin/env bash
# The feed column (docs/physics.md 6), through the command line.
#   feed_column.sh check SEGDEM DECK   segdem check prints the column's solid fraction per
#                                      species and warns, exit 0, when a rate overfills it
#   feed_column.sh run SEGDEM DECK WORKDIR
#                                      the paper's 2 d_L inlet at 0.025 kg/s on 2 ranks with the
#                                      default rule: every event places what it owes; then a
#                                      rate 4x higher, whose progress lines say the feed is behind
set -euo pipefail
mode=$1 segdem=$2 deck=$3
fail() { echo "FAIL: $*" >&2; exit 1; }

if [[ $mode == check ]]; then
  out=$("$segdem" check "$deck" 2>&1) || fail "segdem check exited $?: $out"
  grep -q "column solid fraction  per event  steady stream" <<<"$out" || fail "no column table: $out"
  grep -qE "^    small +[0-9.e-]+ +[0-9.e-]+ +[0-9.e-]+ s$" <<<"$out" || fail "no small row: $out"
  grep -qE "^    large +[0-9.e-]+ +[0-9.e-]+ +[0-9.e-]+ s$" <<<"$out" || fail "no large row: $out"
  # The deck's column holds 0.16 (the sum of the species' rows): below the limit, no warning.
  all=$(sed -n 's/^    all  *[0-9.e-]*  *\([0-9.e-]*\) .*/\1/p' <<<"$out")
  /usr/bin/python3 -c "import sys; v=float('$all'); sys.exit(0 if 0.12 < v < 0.2 else 1)" ||
    fail "steady column fraction $all, expected 0.12-0.2 (0.025 kg/s in a 10 mm x 50 mm column)"
  grep -q "random placement reaches in a narrow column" <<<"$out" && fail "warned at 0.025 kg/s"
  # Four times the rate: four times the column, a warning naming the key, still exit 0.
  out=$("$segdem" check "$deck" --set feed.mass_rate=0.1 2>&1) || fail "check at 0.1 kg/s exited $?"
  grep -q "warning: --set feed.mass_rate=0.1: feed.mass_rate = 0.1: in a steady stream the insertion region holds a solid fraction of 0.63" <<<"$out" ||
    fail "no warning at 0.1 kg/s: $out"
  echo "check: column table and warning as expected"
  exit 0
fi

work=$4
rm -rf "$work" "$work-fast"
mpi=("${MPIEXEC:-mpiexec}" -n 2)
"${mpi[@]}" "$segdem" run "$deck" --out "$work" >"$work.log" 2>&1 || { tail -20 "$work.log"; fail "run"; }
line=$(grep "^feed:" "$work.log") || fail "no feed line"
echo "$line"
grep -q " 0 events could not place all they asked for" <<<"$line" || fail "events came short"
grep -q "FALLING BEHIND" "$work.log" && fail "a progress line said the feed was falling behind"
# 0.1 kg/s for 0.1 s: the column overfills within a few events, and the progress lines say so.
"${mpi[@]}" "$segdem" run "$deck" --out "$work-fast" --set feed.mass_rate=0.1 \
  --set time.duration=0.1 --set output.progress_interval=0.01 >"$work-fast.log" 2>&1 ||
  { tail -20 "$work-fast.log"; fail "fast run"; }
grep -E "feed: [0-9]+ of [0-9]+ events short, [0-9.e-]+ kg owed \([0-9.]+ events' mass\): FALLING BEHIND" \
  "$work-fast.log" | tail -1 ||
  fail "no progress line said the feed was behind: $(tail -5 "$work-fast.log")"
echo "run: every event placed at 0.025 kg/s; the overfilled feed said it was behind"
