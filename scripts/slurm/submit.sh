#!/usr/bin/env bash
# Submits a gearbif job as a Slurm job array of N shards, and the merge that runs after them.
#
#   scripts/slurm/submit.sh JOB.toml OUTDIR N [CPUS] [-- SBATCH_OPTION...]
#
# - N shards: array tasks 0..N-1, each `gearbif run JOB.toml --shard I/N --threads CPUS --resume`.
# - CPUS: --cpus-per-task of each array task and of the merge, handed to gearbif as --threads
#   (default 1).
# - SBATCH_OPTION...: passed to both sbatch calls, e.g. -- --partition=compute --account=proj
#   --time=04:00:00 (a --time applies to each shard and to the merge).
# Prints "ARRAY_JOB_ID MERGE_JOB_ID" on stdout; what to run next goes to stderr.
#
# Environment:
#   GEARBIF             the binary on the compute nodes (default: `gearbif` on PATH)
#   GEARBIF_SLURM_LOGS  Slurm logs and exit files (default: OUTDIR.slurm beside OUTDIR)
#   GEARBIF_ARRAY       the array indices to submit (default 0-(N-1)); e.g. 3,7 to rerun two shards
#   GEARBIF_ARRAY_LIMIT at most this many shards running at once (sbatch --array=...%LIMIT)
#   GEARBIF_CHECK=0     skip `gearbif check JOB.toml` before submitting
# The environment of this shell goes with the jobs (sbatch's default --export=ALL), so load the
# modules gearbif needs before submitting. See docs/cluster.md.
set -euo pipefail

die() {
    printf 'submit: error: %s\n' "$*" >&2
    exit 2
}
usage() {
    sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
}

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
(($# >= 3)) || usage
job=$1 out=$2 shards=$3
shift 3
cpus=1
if (($# > 0)) && [[ $1 != -- ]]; then
    cpus=$1
    shift
fi
if (($# > 0)); then
    [[ $1 == -- ]] || die "unexpected argument '$1'; sbatch options go after --"
    shift
fi
extra=("$@")

[[ -f $job ]] || die "no job file $job"
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "N (the shard count) must be a positive integer, not '$shards'"
[[ $cpus =~ ^[1-9][0-9]*$ ]] || die "CPUS must be a positive integer, not '$cpus'"
command -v sbatch >/dev/null 2>&1 || die "no sbatch on PATH: is this a Slurm login node (module load slurm?)"

# Absolute paths, so that neither job depends on the directory it starts in.
job=$(realpath "$job")
out=$(realpath -m "$out")
logs=$(realpath -m "${GEARBIF_SLURM_LOGS:-$out.slurm}")
export GEARBIF_SLURM_LOGS=$logs
mkdir -p "$logs" || die "cannot create the log directory $logs"

gearbif=${GEARBIF:-gearbif}
if [[ $gearbif == */* ]]; then
    gearbif=$(realpath -m "$gearbif") # a path: absolute, for the jobs
    export GEARBIF=$gearbif
fi
if command -v "$gearbif" >/dev/null 2>&1; then
    if [[ ${GEARBIF_CHECK:-1} != 0 ]]; then
        "$gearbif" check "$job" >&2 || die "'$gearbif check $job' failed; fix the job file (or set GEARBIF_CHECK=0 to skip the check)"
    fi
else
    printf "submit: warning: '%s' is not on PATH here; the jobs will fail unless the compute nodes have it (set GEARBIF)\n" "$gearbif" >&2
fi

array=${GEARBIF_ARRAY:-0-$((shards - 1))}
[[ -n ${GEARBIF_ARRAY_LIMIT:-} ]] && array+="%$GEARBIF_ARRAY_LIMIT"

array_id=$(sbatch --parsable --array="$array" --cpus-per-task="$cpus" \
    --output="$logs/%A_%a.out" "${extra[@]}" \
    "$here/gearbif-array.sbatch" "$job" "$out" "$shards") || die "sbatch of the array failed"
array_id=${array_id%%;*} # --parsable prints "id;cluster" on a multi-cluster site
merge_id=$(sbatch --parsable --dependency="afterok:$array_id" --kill-on-invalid-dep=yes \
    --cpus-per-task="$cpus" --output="$logs/%j.out" "${extra[@]}" \
    "$here/gearbif-merge.sbatch" "$out") || die "sbatch of the merge failed (the array $array_id is queued: scancel $array_id)"
merge_id=${merge_id%%;*}
# Which tasks were submitted, for wait-job.sh to notice one that left no trace.
echo "array $array" >"$logs/$array_id.submitted"
echo "single" >"$logs/$merge_id.submitted"

{
    echo "submit: array job $array_id: $shards shards (tasks $array) of $job, $cpus CPUs each, into $out"
    echo "submit: merge job $merge_id after the array succeeds"
    echo "submit: logs and exit codes in $logs"
    echo "submit: wait with: $here/wait-job.sh $array_id,$merge_id 0 $logs"
} >&2
echo "$array_id $merge_id"
