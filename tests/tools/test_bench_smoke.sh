#!/usr/bin/env bash
# segdem-bench smoke test: a few steps of a small deck with --json, every documented field present
# and sane; bad step counts are refused with exit 2.
#   test_bench_smoke.sh BENCH DECK WORKDIR
set -euo pipefail
bench=$1 deck=$2 work=$3
python=${SEGDEM_PYTHON:-/usr/bin/python3}
mpiexec=${MPIEXEC:-mpiexec}
here=$(cd "$(dirname "$0")" && pwd)
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
rm -rf "$work"
mkdir -p "$work"
"$mpiexec" -n 2 --oversubscribe "$bench" "$deck" --settle-steps 400 --steps 60 \
  --json "$work/bench.json" >"$work/bench.log" 2>&1 || fail "segdem-bench failed: $(tail -5 "$work/bench.log")"
grep -q "per 1000 steps" "$work/bench.log" || fail "the text output lacks rebuilds per 1000 steps"
grep -q "force passes per rebuild" "$work/bench.log" || fail "the text output lacks the rebuild cost"
"$python" "$here/check_bench_json.py" "$work/bench.json" 2 60 400
# Every copy refreshed every step (--refresh-all) gives the same physics as only the listed
# ones; --per-rank prints one column per rank.
"$mpiexec" -n 2 --oversubscribe "$bench" "$deck" --settle-steps 400 --steps 60 --refresh-all \
  --per-rank --json "$work/bench-all.json" >"$work/bench-all.log" 2>&1 ||
  fail "segdem-bench --refresh-all --per-rank failed: $(tail -5 "$work/bench-all.log")"
grep -Eq "^  rank +0 +1$" "$work/bench-all.log" || fail "--per-rank printed no column per rank"
"$python" - "$work/bench.json" "$work/bench-all.json" <<'PY' || fail "--refresh-all changed the physics"
import json, sys
a, b = (json.load(open(f))["timed"] for f in sys.argv[1:3])
keys = ("particles", "kinetic_energy_J", "max_overlap_ratio", "pair_contacts", "wall_contacts")
diff = [k for k in keys if a[k] != b[k]]
if diff:
    sys.exit("differ: " + ", ".join(f"{k} {a[k]!r} vs {b[k]!r}" for k in diff))
PY
# Bad command lines: exit 2 with a message.
for bad in "--steps 99999999999999999999" "--steps -5" "--steps 0" "--settle-steps -1" "--steps abc"; do
  set +e
  # shellcheck disable=SC2086
  "$bench" "$deck" $bad >"$work/bad.log" 2>&1
  code=$?
  set -e
  [ "$code" = 2 ] || fail "segdem-bench $bad: exit $code, expected 2: $(cat "$work/bad.log")"
  [ -s "$work/bad.log" ] || fail "segdem-bench $bad: no message"
  grep -q "^error: " "$work/bad.log" || fail "segdem-bench $bad: no 'error:' prefix: $(cat "$work/bad.log")"
done
"$bench" --version >"$work/version.log" 2>&1 || fail "segdem-bench --version: exit $?"
grep -q "(git " "$work/version.log" || fail "segdem-bench --version printed: $(cat "$work/version.log")"
echo "PASS"
