#!/usr/bin/env bash
# Checks tools/setup without touching the system: dpkg-query, apt-get, sudo, id and cmake are
# replaced by fakes on PATH that record their calls, and sudo can be made to disappear.
#
# usage: test_setup_idempotent.sh REPO_ROOT WORK_DIR
set -euo pipefail

repo="$1"
work="$2"
setup="$repo/tools/setup"
rm -rf "$work"
mkdir -p "$work/fake" "$work/state"
state="$work/state"

failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }

# PATH for the runs: the fakes first (they shadow dpkg-query, apt-get, id, cmake), then the
# system folders; a folder holding a real sudo is replaced by a copy of symlinks without it.
sys_path=""
for d in /usr/local/sbin /usr/local/bin /usr/sbin /usr/bin /sbin /bin; do
  [[ -d "$d" ]] || continue
  if [[ -e "$d/sudo" ]]; then
    farm="$work/sys${d//\//_}"
    mkdir -p "$farm"
    cp -s "$d"/* "$farm"/ 2>/dev/null || true
    rm -f "$farm/sudo"
    d="$farm"
  fi
  sys_path="${sys_path:+$sys_path:}$d"
done
real_id="$(command -v id)"

cat >"$work/fake/dpkg-query" <<'EOF'
#!/usr/bin/env bash
# fake: dpkg-query -W -f=FORMAT PKG -> "install ok installed" if PKG is in $FAKE_STATE/installed
pkg="${@: -1}"
if grep -qx -- "$pkg" "$FAKE_STATE/installed" 2>/dev/null; then
  printf 'install ok installed'
else
  echo "dpkg-query: no packages found matching $pkg" >&2
  exit 1
fi
EOF
cat >"$work/fake/apt-get" <<'EOF'
#!/usr/bin/env bash
echo "apt-get $*" >>"$FAKE_STATE/apt.log"
echo "DEBIAN_FRONTEND=${DEBIAN_FRONTEND:-}" >>"$FAKE_STATE/apt.log"
if [[ "$1" == install ]]; then
  for a in "$@"; do
    case "$a" in install | -*) ;; *) echo "$a" >>"$FAKE_STATE/installed" ;; esac
  done
fi
EOF
cat >"$work/fake/sudo" <<'EOF'
#!/usr/bin/env bash
echo "sudo $*" >>"$FAKE_STATE/sudo.log"
exec "$@"
EOF
cat >"$work/fake/id" <<EOF
#!/usr/bin/env bash
if [[ "\$*" == "-u" ]]; then echo "\${FAKE_UID:-0}"; else exec "$real_id" "\$@"; fi
EOF
cat >"$work/fake/cmake" <<'EOF'
#!/usr/bin/env bash
echo "cmake $*" >>"$FAKE_STATE/cmake.log"
EOF
chmod +x "$work/fake"/*

# run_setup [VAR=value...] -- ARGS... : runs tools/setup from an unrelated cwd with the fakes.
run_setup() {
  local envs=()
  while [[ "$1" != -- ]]; do envs+=("$1"); shift; done
  shift
  rm -f "$state/apt.log" "$state/cmake.log" "$state/sudo.log"
  touch "$state/apt.log" "$state/cmake.log" "$state/sudo.log"
  local rc=0
  (cd "$work" && env -u SEGDEM_JOBS PATH="$work/fake:$sys_path" FAKE_STATE="$state" \
    "${envs[@]}" bash "$setup" "$@" </dev/null >"$state/out" 2>&1) || rc=$?
  echo "$rc" >"$state/rc"
}
rc() { cat "$state/rc"; }

mapfile -t packages < <(PATH="$work/fake:$sys_path" bash "$setup" --print-packages)
((${#packages[@]} >= 10)) && pass "--print-packages lists ${#packages[@]} packages" ||
  fail "--print-packages gave ${#packages[@]} packages"
for p in build-essential libhdf5-openmpi-dev libmetis-dev clang-format python3-h5py; do
  printf '%s\n' "${packages[@]}" | grep -qx "$p" || fail "required package $p not listed"
done

jobs_default="$(nproc)"
((jobs_default <= 2)) || jobs_default=2

# 1. As root with two packages missing: installs exactly those, then configures and builds.
printf '%s\n' "${packages[@]}" | grep -vx -e libmetis-dev -e clang-format >"$state/installed"
run_setup FAKE_UID=0 --
if [[ "$(rc)" == 0 ]]; then pass "first run exits 0"; else fail "first run exited $(rc)"; cat "$state/out"; fi
grep -q "libmetis-dev" "$state/out" && grep -q "clang-format" "$state/out" &&
  pass "first run says what it will install" || fail "first run does not name the missing packages"
if [[ "$(sed -n 1p "$state/apt.log")" == "apt-get update" &&
  "$(grep '^apt-get install' "$state/apt.log")" == \
  "apt-get install -y --no-install-recommends libmetis-dev clang-format" ]]; then
  pass "apt-get update, then install of just the missing packages"
else
  fail "unexpected apt-get calls:"; cat "$state/apt.log" >&2
fi
grep -qx "DEBIAN_FRONTEND=noninteractive" "$state/apt.log" && pass "apt-get is non-interactive" ||
  fail "DEBIAN_FRONTEND=noninteractive not set for apt-get"
if [[ "$(sed -n 1p "$state/cmake.log")" == "cmake -S $repo -B $repo/build -DCMAKE_BUILD_TYPE=Release -DSEGDEM_SANITIZE=OFF" &&
  "$(sed -n 2p "$state/cmake.log")" == "cmake --build $repo/build -j$jobs_default" ]]; then
  pass "configures and builds $repo/build from another cwd with -j$jobs_default"
else
  fail "unexpected cmake calls:"; cat "$state/cmake.log" >&2
fi

# 2. Second run: nothing to install, no apt-get at all, says so; still builds.
run_setup FAKE_UID=0 --
[[ "$(rc)" == 0 ]] && pass "second run exits 0" || fail "second run exited $(rc)"
[[ ! -s "$state/apt.log" ]] && pass "second run calls no apt-get" ||
  { fail "second run called apt-get:"; cat "$state/apt.log" >&2; }
grep -qi "nothing to install" "$state/out" && pass "second run says nothing to install" ||
  { fail "second run does not say nothing to install:"; cat "$state/out" >&2; }
[[ "$(wc -l <"$state/cmake.log")" == 2 ]] && pass "second run still configures and builds" ||
  fail "second run cmake calls: $(cat "$state/cmake.log")"

# 3. --no-install with packages missing: no dpkg/apt work, build with --build-dir and SEGDEM_JOBS.
echo build-essential >"$state/installed"
run_setup FAKE_UID=0 SEGDEM_JOBS=5 -- --no-install --build-dir rel-build
[[ "$(rc)" == 0 ]] && pass "--no-install exits 0" || fail "--no-install exited $(rc)"
[[ ! -s "$state/apt.log" ]] && pass "--no-install calls no apt-get" || fail "--no-install called apt-get"
if [[ "$(sed -n 1p "$state/cmake.log")" == "cmake -S $repo -B $work/rel-build -DCMAKE_BUILD_TYPE=Release -DSEGDEM_SANITIZE=OFF" &&
  "$(sed -n 2p "$state/cmake.log")" == "cmake --build $work/rel-build -j5" ]]; then
  pass "--build-dir (relative to cwd) and SEGDEM_JOBS=5 are honoured"
else
  fail "unexpected cmake calls:"; cat "$state/cmake.log" >&2
fi

# 3b. --sanitize: the ASan + UBSan configuration (-O1 -g), in the directory given.
run_setup FAKE_UID=0 -- --no-install --sanitize --build-dir asan-build
[[ "$(rc)" == 0 ]] && pass "--sanitize exits 0" || fail "--sanitize exited $(rc)"
if [[ "$(sed -n 1p "$state/cmake.log")" == "cmake -S $repo -B $work/asan-build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g -DSEGDEM_SANITIZE=ON" ]]; then
  pass "--sanitize configures the sanitizer build"
else
  fail "unexpected cmake calls for --sanitize:"; cat "$state/cmake.log" >&2
fi

# 4. Not root, sudo available: goes through sudo.
printf '%s\n' "${packages[@]}" | grep -vx libeigen3-dev >"$state/installed"
run_setup FAKE_UID=1000 --
[[ "$(rc)" == 0 ]] && pass "non-root run with sudo exits 0" || fail "non-root run with sudo exited $(rc)"
grep -q "^sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends libeigen3-dev$" \
  "$state/sudo.log" && pass "non-root run installs through sudo" ||
  { fail "sudo not used as expected:"; cat "$state/sudo.log" >&2; }

# 5. Not root and no sudo: prints the exact apt command, exits 1, installs and builds nothing.
rm -f "$work/fake/sudo"
printf '%s\n' "${packages[@]}" | grep -vx libeigen3-dev >"$state/installed"
run_setup FAKE_UID=1000 --
[[ "$(rc)" == 1 ]] && pass "non-root run without sudo exits 1" || fail "non-root run without sudo exited $(rc)"
grep -qF "apt-get update && apt-get install -y --no-install-recommends libeigen3-dev" "$state/out" &&
  pass "prints the exact apt command" || { fail "apt command not printed:"; cat "$state/out" >&2; }
[[ ! -s "$state/apt.log" && ! -s "$state/cmake.log" ]] && pass "nothing run without root" ||
  fail "apt-get or cmake ran without root"

# 6. Not root, no sudo, nothing missing: fine (no root needed for a build).
printf '%s\n' "${packages[@]}" >"$state/installed"
run_setup FAKE_UID=1000 --
[[ "$(rc)" == 0 ]] && pass "non-root run with everything installed exits 0" ||
  fail "non-root run with everything installed exited $(rc)"

# 7. Bad arguments.
run_setup -- --frobnicate
[[ "$(rc)" == 2 ]] && pass "unknown flag exits 2" || fail "unknown flag exited $(rc)"
run_setup SEGDEM_JOBS=zero -- --no-install
[[ "$(rc)" == 2 ]] && pass "bad SEGDEM_JOBS exits 2" || fail "bad SEGDEM_JOBS exited $(rc)"

if ((failures > 0)); then
  echo "tools/setup: $failures check(s) failed" >&2
  exit 1
fi
echo "tools/setup: all checks passed"
