#!/usr/bin/env bash
#SBATCH --job-name=gearbif
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
# One shard of a gearbif job per array task. The array is given on the command line:
#
#   sbatch --array=0-$((N-1)) scripts/slurm/gearbif-array.sbatch JOB.toml OUTDIR [N]
#
# Task I runs `gearbif run JOB.toml --shard I/N --threads C --out OUTDIR --quiet --resume`, where
# C is --cpus-per-task (default 1). N is, first found: the third argument, GEARBIF_SHARDS, or the
# size of an array 0..N-1 (resubmitting a subset such as --array=3,7 needs N given explicitly).
# The binary is $GEARBIF (default `gearbif` on PATH). Resubmitting the same array after a failure
# is safe: --resume keeps the chunks already written.
#
# Each task records its exit status in LOGDIR/<array job id>_<task id>.exit (first line: the exit
# code), LOGDIR being $GEARBIF_SLURM_LOGS or OUTDIR.slurm beside OUTDIR; scripts/slurm/wait-job.sh
# reads them. scripts/slurm/submit.sh sets all of this up. See docs/cluster.md.
set -euo pipefail

die() {
    printf 'gearbif-array: error: %s\n' "$*" >&2
    exit 2
}

(($# == 2 || $# == 3)) || die "usage: sbatch --array=0-\$((N-1)) gearbif-array.sbatch JOB.toml OUTDIR [N]"
job=$1
out=${2%/}
[[ -n $out ]] || die "OUTDIR is empty"
[[ -n ${SLURM_ARRAY_TASK_ID:-} ]] || die "not an array task (no SLURM_ARRAY_TASK_ID): submit with sbatch --array=0-\$((N-1))"
task=$SLURM_ARRAY_TASK_ID
array_job=${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-local}}
logs=${GEARBIF_SLURM_LOGS:-$out.slurm}

mkdir -p "$logs" || die "cannot create the log directory $logs"
exit_file=$logs/${array_job}_${task}.exit
started=$(date -u +%FT%TZ)
record() {
    local rc=$1
    printf '%s\nhost=%s shard=%s/%s started=%s ended=%s\n' "$rc" "$(hostname)" "$task" "${shards:-?}" \
        "$started" "$(date -u +%FT%TZ)" >"$exit_file.tmp" && mv -f "$exit_file.tmp" "$exit_file"
}
trap 'record $?' EXIT
# scancel, a time limit or a node shutdown sends SIGTERM: record it as 143.
trap 'exit 143' TERM
trap 'exit 130' INT

if (($# == 3)); then
    shards=$3
elif [[ -n ${GEARBIF_SHARDS:-} ]]; then
    shards=$GEARBIF_SHARDS
else
    shards=${SLURM_ARRAY_TASK_COUNT:?"no SLURM_ARRAY_TASK_COUNT; give N as the third argument or GEARBIF_SHARDS"}
    # The array must be exactly 0..N-1, else its size is not the shard count.
    if [[ ${SLURM_ARRAY_TASK_MIN:-0} != 0 || ${SLURM_ARRAY_TASK_MAX:-} != $((shards - 1)) ]]; then
        die "the array ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} (${shards} tasks) is not 0-$((shards - 1)); give the shard count N as the third argument or in GEARBIF_SHARDS"
    fi
fi
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "the shard count '$shards' is not a positive integer"
((task < shards)) || die "array task $task is outside the $shards shards 0-$((shards - 1))"
[[ -f $job ]] || die "no job file $job (relative paths are taken from $(pwd))"

gearbif=${GEARBIF:-gearbif}
command -v "$gearbif" >/dev/null 2>&1 || die "gearbif binary '$gearbif' not found on $(hostname); set GEARBIF to its path or put it on PATH"
threads=${SLURM_CPUS_PER_TASK:-1}

echo "gearbif-array: shard $task/$shards of $job into $out with $threads threads on $(hostname) (job ${SLURM_JOB_ID:-?})"
"$gearbif" run "$job" --shard "$task/$shards" --threads "$threads" --out "$out" --quiet --resume
