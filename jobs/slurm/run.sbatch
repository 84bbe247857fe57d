#!/bin/bash
# segdem: one run under Slurm. Fill in the #SBATCH lines for your site, then
#
#   mkdir -p logs
#   sbatch --export=ALL,DECK=decks/hopper-paper-cone.toml,OUT=runs/cone jobs/slurm/run.sbatch
#
# Resume: segdem checkpoints and exits cleanly when it gets SIGUSR1 (sent 300 s before the time
# limit by --signal below), SIGTERM (preemption) or finds a STOP file in the output folder.
# Submitting the same command again continues the run: when $OUT already exists this script
# runs `segdem run DECK --resume OUT`, which picks the newest valid checkpoint in OUT.
#
#SBATCH --job-name=segdem
#SBATCH --ntasks=8                   # MPI ranks: about one per 10,000 particles (docs/scaling.md)
#SBATCH --cpus-per-task=1
#SBATCH --time=12:00:00
#SBATCH --signal=USR1@300            # USR1 to every rank 300 s before the limit: checkpoint, exit
#SBATCH --output=logs/%x_%j.out      # the logs/ folder must exist before sbatch
##SBATCH --partition=compute        # site specific: remove one '#' to use
##SBATCH --account=myproject
##SBATCH --mem-per-cpu=2G

set -euo pipefail

# module load openmpi hdf5-mpi      # site specific: whatever segdem was built against

DECK="${DECK:?set DECK, e.g. sbatch --export=ALL,DECK=decks/x.toml,OUT=runs/x ...}"
OUT="${OUT:?set OUT, the output folder of the run}"
SEGDEM="${SEGDEM:-${SLURM_SUBMIT_DIR:-.}/build/segdem}"   # or just: segdem, if installed

# Parallel HDF5 on Lustre/GPFS/NFS: POSIX file locking is often unsupported or slow.
export HDF5_USE_FILE_LOCKING=FALSE

cd "${SLURM_SUBMIT_DIR:-.}"
echo "segdem: job ${SLURM_JOB_ID:-?} on ${SLURM_NTASKS:-?} ranks, deck $DECK, output $OUT"

if [[ -d "$OUT" ]]; then
  # Continue from the newest valid checkpoint in $OUT (bitwise identical to an unbroken run,
  # also on a different number of ranks).
  srun "$SEGDEM" run "$DECK" --resume "$OUT"
else
  srun "$SEGDEM" run "$DECK" --out "$OUT"
fi
# To chain jobs until the run is done, submit the next one up front:
#   sbatch --dependency=afterany:<this job id> --export=ALL,DECK=...,OUT=... jobs/slurm/run.sbatch
