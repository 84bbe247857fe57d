#!/usr/bin/env bash
# tools/paper_study refuses bad options with exit 2 and a message naming the option, before it
# generates or runs anything (no fill runs here: the study itself is hours of compute).
#   test_paper_study_cli.sh PAPER_STUDY WORK_DIR
set -uo pipefail
tool=$1 work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fails=0
expect() { # MESSAGE ARGS...: exit 2 and MESSAGE on stderr, nothing created in $work
  local msg=$1 err rc
  shift
  err=$("$tool" "$@" 2>&1 >/dev/null)
  rc=$?
  if [[ $rc == 2 && $err == *"$msg"* && -z $(ls -A .) ]]; then
    echo "ok   $*"
  else
    echo "FAIL $* -> exit $rc, '$err', created: $(ls -A .)"
    fails=$((fails + 1))
  fi
}
expect "unknown option '--bogus'" --bogus
expect "--ranks 'x': expected a positive integer" --ranks x
expect "--ranks '0': expected a positive integer" --ranks 0
expect "--reading 'pyramid': expected slot or cone" --paper-size --reading pyramid
expect "--only 'everything': expected base, grid or chi" --paper-size --only everything
expect "--reading, --results and --only belong to --paper-size" --results out
expect "--reading, --results and --only belong to --paper-size" --only grid
help=$("$tool" --help) || { echo "FAIL --help exit $?"; fails=$((fails + 1)); }
[[ $help == *"--paper-size"* && $help != *"set -euo"* ]] && echo "ok   --help" ||
  { echo "FAIL --help: $help"; fails=$((fails + 1)); }
((fails == 0)) && echo "all checks passed" || echo "$fails checks failed"
exit $((fails > 0))
