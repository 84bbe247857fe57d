#!/bin/bash
# segdem: a parameter sweep as a Slurm job array, one array task per row of a CSV file.
#
# sweep.csv (first line is the header; no blank lines; one row per case):
#   case_id,overrides
#   mus0.3_mur0.01,contact.mu_pp=0.3;contact.mu_pw=0.3;contact.rolling.coefficient_pp=0.01;contact.rolling.coefficient_pw=0.01
#   mus0.5_mur0.01,contact.mu_pp=0.5;contact.mu_pw=0.5;contact.rolling.coefficient_pp=0.01;contact.rolling.coefficient_pw=0.01
# "overrides" is a ';'-separated list of key=value, each passed on as `--set key=value`
# (the whole field may be wrapped in double quotes, e.g. when a value holds a comma).
# case_id names the output folder: letters, digits, '.', '_' and '-' only.
#
# Submit with the array range 0 .. (rows - 1), at most 8 running at once:
#   mkdir -p logs
#   n=$(( $(grep -c . sweep.csv) - 1 ))
#   sbatch --array=0-$((n - 1))%8 \
#          --export=ALL,DECK=decks/hopper-paper-cone.toml,SWEEP=sweep.csv,OUTDIR=sweep-out \
#          jobs/slurm/sweep-array.sbatch
#
# Resume: as in run.sbatch, each case checkpoints on SIGUSR1 before the time limit; submit the
# same array (or only the unfinished indices, e.g. --array=3,7) again and every case whose
# folder exists continues with `segdem run DECK --resume OUT`.
#
#SBATCH --job-name=segdem-sweep
#SBATCH --ntasks=8                   # MPI ranks per case: about one per 10,000 particles
#SBATCH --cpus-per-task=1
#SBATCH --time=12:00:00
#SBATCH --signal=USR1@300            # USR1 to every rank 300 s before the limit: checkpoint, exit
#SBATCH --output=logs/%x_%A_%a.out   # %A job id, %a array index; logs/ must exist
##SBATCH --partition=compute        # site specific: remove one '#' to use
##SBATCH --account=myproject

set -euo pipefail

# module load openmpi hdf5-mpi      # site specific

DECK="${DECK:?set DECK, the base deck every case starts from}"
SWEEP="${SWEEP:-sweep.csv}"
OUTDIR="${OUTDIR:-sweep-out}"
SEGDEM="${SEGDEM:-${SLURM_SUBMIT_DIR:-.}/build/segdem}"
: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-N (see the top of this file)}"

export HDF5_USE_FILE_LOCKING=FALSE
cd "${SLURM_SUBMIT_DIR:-.}"

row=$((SLURM_ARRAY_TASK_ID + 2)) # line 1 is the header
line="$(sed -n "${row}p" "$SWEEP" | tr -d '\r')"
[[ -n "$line" ]] || { echo "no row $SLURM_ARRAY_TASK_ID in $SWEEP (line $row)" >&2; exit 1; }
case_id="${line%%,*}"
overrides=""
[[ "$line" == *,* ]] && overrides="${line#*,}"
overrides="${overrides#\"}"
overrides="${overrides%\"}"
[[ "$case_id" =~ ^[A-Za-z0-9._-]+$ ]] ||
  { echo "bad case_id '$case_id' in $SWEEP line $row" >&2; exit 1; }

set_args=()
IFS=';' read -r -a pairs <<<"$overrides"
for kv in "${pairs[@]}"; do
  kv="$(echo "$kv" | sed 's/^[[:space:]]*//; s/[[:space:]]*$//')"
  [[ -z "$kv" ]] && continue
  [[ "$kv" == *=* ]] || { echo "bad override '$kv' in $SWEEP line $row (want key=value)" >&2; exit 1; }
  set_args+=(--set "$kv")
done

OUT="$OUTDIR/$case_id"
mkdir -p "$OUTDIR"
echo "segdem sweep: task $SLURM_ARRAY_TASK_ID case $case_id: ${set_args[*]:-no overrides}"
if [[ -d "$OUT" ]]; then
  srun "$SEGDEM" run "$DECK" "${set_args[@]}" --resume "$OUT"
else
  srun "$SEGDEM" run "$DECK" "${set_args[@]}" --out "$OUT"
fi
# A collect/plot job after the whole array:
#   sbatch --dependency=afterok:<array job id> --wrap "segdem-analyze ..."
