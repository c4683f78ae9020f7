#!/bin/bash
# A large α–λ grid as a SLURM job array: each array task runs one deterministic shard of the
# grid (`--shard i/N`: the points whose index in (n_c, r̄, α) order is i mod N) into its own
# directory; a dependent job joins the shards. A task that is killed or requeued resumes
# from its points.jsonl (finished points are skipped).
#
#   jid=$(sbatch --parsable results/alpha_lambda/slurm.sh)
#   sbatch --dependency=afterok:$jid --wrap \
#       'kiri-design study merge out/alpha_lambda_grid/shard-* --out out/alpha_lambda_grid/all'
#
# The grid below: 3 gap counts × 3 inner radius ratios × 20 removed fractions = 180 points,
# 10 tasks of 18 points each.
#SBATCH --job-name=kiri-alpha-lambda
#SBATCH --array=0-9
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --output=kiri-alpha-lambda-%A_%a.log

set -euo pipefail
OUT=${OUT:-out/alpha_lambda_grid}

kiri-design study alpha-lambda \
    --n-c 8,10,12 --rbar 0.3,0.4,0.5 --alpha 0.02:0.40:20 \
    --threads "${SLURM_CPUS_PER_TASK:-2}" \
    --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" \
    --out "$OUT/shard-$SLURM_ARRAY_TASK_ID"
