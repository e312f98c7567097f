#!/usr/bin/env bash
# Experiment 2 (all 16 TAR x ORPP pairs x 100 worlds) as a Slurm array of 8 shards.
#
#   cargo build --release -p armsp          # once, on a login node, from the repository root
#   sbatch scripts/cluster/montecarlo.sbatch
#   # when every task has finished:
#   target/release/armsp merge mc-shards/shard-* --out mc
#
# Each task runs the shard (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN) of
# SLURM_ARRAY_TASK_COUNT, so any evenly spaced range works (--array=1-8 or 0-7, or 0-14:2).
# The merged result equals a single-machine run with the same --runs and --seed (timing
# columns aside).
#SBATCH --job-name=armsp-mc
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=01:00:00
#SBATCH --output=armsp-mc-%a.log
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
mkdir -p mc-shards
exec target/release/armsp montecarlo \
  --runs 100 \
  --config configs/chapter5-montecarlo.toml \
  --threads "${SLURM_CPUS_PER_TASK:-2}" \
  --out "mc-shards/shard-${SLURM_ARRAY_TASK_ID}"
