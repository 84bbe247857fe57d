#!/usr/bin/env bash
# Benchmark of the output path (figures only, no pass/fail):
#   1. bench-io writes SNAPSHOTS x PARTICLES synthetic snapshots collectively on RANKS ranks;
#   2. segdem-merge merges them, timed by /usr/bin/time -v (wall time, peak RSS).
# Usage: tools/merge/bench_merge.sh [BUILD_DIR] [WORK_DIR] [RANKS] [SNAPSHOTS] [PARTICLES]
# BUILD_DIR defaults to the repository's build/.
set -euo pipefail
build=${1:-$(cd "$(dirname "$0")/../.." && pwd)/build}
work=${2:-$(mktemp -d /tmp/segdem-bench-io.XXXXXX)}
ranks=${3:-2}
snapshots=${4:-100}
particles=${5:-80000}
bench=$(find "$build" -name bench-io -type f -perm -u+x | head -n1)
merge=$(find "$build" -name segdem-merge -type f -perm -u+x | head -n1)
[[ -x "$bench" && -x "$merge" ]] || { echo "error: build bench-io and segdem-merge in $build" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 HDF5_USE_FILE_LOCKING=FALSE
rm -rf "$work/run"
mpiexec -n "$ranks" --oversubscribe "$bench" "$work/run" "$snapshots" "$particles"
/usr/bin/time -v "$merge" "$work/run" --overwrite 2> "$work/time.txt"
wall=$(grep "Elapsed (wall clock)" "$work/time.txt" | awk '{print $NF}')
rss=$(grep "Maximum resident set size" "$work/time.txt" | awk '{print $NF}')
size=$(stat -c %s "$work/run/run.h5")
echo "segdem-merge: $snapshots snapshots x $particles particles"
echo "  wall time: $wall (m:ss)"
echo "  peak RSS: $((rss / 1024)) MiB"
echo "  merged file: $((size / 1024 / 1024)) MiB"
echo "  one snapshot's particle data in memory: ~$((particles * 100 / 1024 / 1024)) MiB (100 B/particle)"
echo "files kept in $work"
