#!/bin/bash
# Training across 4 nodes, one MPI rank per node using all its cores (docs/training.md,
# "On a cluster"). Submit with `sbatch docs/slurm_train.sbatch`; submit it again after a
# time limit: it resumes the run in $RUN.
#SBATCH --job-name=cascade-train
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --time=02:00:00
#SBATCH --output=cascade-train-%j.out
set -euo pipefail

CASCADE=${CASCADE:-$HOME/cascade/build/apps/cascade/cascade}
RUN=${RUN:-$HOME/runs/cassie-cluster}   # On a file system every node sees.
ROBOT=${ROBOT:-cassie}
UPDATES=${UPDATES:-2000}

if [ -f "$RUN/checkpoint.json" ]; then
  args=(train --resume "$RUN" --updates "$UPDATES")
else
  # A population of a multiple of the cores in use keeps every core busy.
  args=(train --robot "$ROBOT" --out "$RUN" --updates "$UPDATES" --set es.population=128)
fi
mpirun -n "$SLURM_NNODES" --map-by ppr:1:node "$CASCADE" "${args[@]}" --threads "$SLURM_CPUS_PER_TASK"
