#!/bin/sh
# Runs `segdem check` on every deck in a folder of bad decks, from an empty scratch directory.
# Each run must exit with status 2 (a rejected deck), print "error: " on stderr and create no
# file or directory, neither in the working directory nor next to the deck.
# Usage: check_bad_decks.sh <segdem executable> <folder of bad decks>
set -u

if [ $# -ne 2 ]; then
  echo "usage: $0 <segdem executable> <folder of bad decks>" >&2
  exit 64
fi
case $1 in
  /*) segdem=$1 ;;
  */*) segdem=$(pwd)/$1 ;; # relative path: the runs happen in a scratch directory
  *) segdem=$1 ;;          # a name found on PATH
esac
decks=$(cd "$2" && pwd) || exit 1

scratch=$(mktemp -d) || exit 1
trap 'rm -rf "$scratch"' EXIT INT TERM
mkdir "$scratch/work"

failures=0
count=0
fail() {
  echo "FAIL: $1"
  failures=$((failures + 1))
}

before=$(ls -A "$decks")
for deck in "$decks"/*.toml; do
  [ -e "$deck" ] || continue
  count=$((count + 1))
  name=$(basename "$deck")
  failures_before=$failures
  (cd "$scratch/work" && "$segdem" check "$deck" >"$scratch/out" 2>"$scratch/err")
  status=$?
  if [ "$status" -ne 2 ]; then
    fail "$name: exit status $status, expected 2"
    sed 's/^/    /' "$scratch/err"
  fi
  if ! grep -q '^error: ' "$scratch/err"; then
    fail "$name: no 'error: ' line on stderr"
  fi
  if [ -n "$(ls -A "$scratch/work")" ]; then
    fail "$name: created in the working directory: $(ls -A "$scratch/work" | tr '\n' ' ')"
    rm -rf "$scratch/work" && mkdir "$scratch/work"
  fi
  if [ "$(ls -A "$decks")" != "$before" ]; then
    fail "$name: the deck folder changed"
    before=$(ls -A "$decks")
  fi
  if [ "$failures" -eq "$failures_before" ]; then
    echo "ok: $name: $(head -n 1 "$scratch/err")"
  fi
done

if [ "$count" -eq 0 ]; then
  echo "FAIL: no *.toml in $decks"
  exit 1
fi
echo "$count bad decks, $failures failures"
[ "$failures" -eq 0 ]
