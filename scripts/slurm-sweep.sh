#!/usr/bin/env bash
# Runs one rubsim sweep map as a Slurm job array: each array task runs the
# deterministic shard i/N of the map, and a dependent job merges the shards.
#
#   scripts/slurm-sweep.sh CONFIG.toml OUTPUT.h5 N_TASKS [CPUS_PER_TASK]
#
# submits the array (N_TASKS tasks, CPUS_PER_TASK threads each, default 4) and the
# merge job. Shards go to OUTPUT.shards/shard-<i>.h5. A task that was killed (time
# limit, pre-emption) resumes where it stopped when the array task is requeued,
# because every finished sweep is already persisted and --resume runs only the rest.
# Results do not depend on N_TASKS or the thread count.
set -euo pipefail
if [ "$#" -lt 3 ]; then
    sed -n '2,12p' "$0"; exit 2
fi
config=$(realpath "$1"); output=$(realpath -m "$2"); tasks=$3; cpus=${4:-4}
rubsim=${RUBSIM:-$(command -v rubsim || echo "$(dirname "$0")/../target/release/rubsim")}
shards="${output%.h5}.shards"
mkdir -p "$shards"

array_job=$(sbatch --parsable --array=0-$((tasks - 1)) --cpus-per-task="$cpus" \
    --job-name=rubsim-sweep --requeue --output="$shards/slurm-%A_%a.out" \
    --wrap "set -e; out=$shards/shard-\${SLURM_ARRAY_TASK_ID}.h5; \
            if [ -e \"\$out\" ]; then resume=--resume; else resume=; fi; \
            $rubsim sweep $config --shard \${SLURM_ARRAY_TASK_ID}/$tasks -o \"\$out\" \$resume \
                --threads \${SLURM_CPUS_PER_TASK} --quiet --no-figure")
echo "submitted array job $array_job ($tasks shards of $config)"

merge_job=$(sbatch --parsable --dependency=afterok:"$array_job" --job-name=rubsim-merge \
    --output="$shards/slurm-merge-%j.out" \
    --wrap "$rubsim merge $shards/shard-*.h5 -o $output --force")
echo "submitted merge job $merge_job -> $output"
