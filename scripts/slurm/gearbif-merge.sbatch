#!/usr/bin/env bash
#SBATCH --job-name=gearbif-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
# Joins the shards of a sharded gearbif job once its array has finished:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/gearbif-merge.sbatch OUTDIR
#
# Runs `gearbif merge OUTDIR --threads C` ($GEARBIF, default `gearbif` on PATH; C is --cpus-per-task,
# default 1), which checks that every shard is there and finished and writes the tables and
# manifest.json of a single run (exit 2 when a shard is missing, unfinished or of another job:
# the log says which). It records its exit status in
# LOGDIR/<job id>.exit (LOGDIR: $GEARBIF_SLURM_LOGS or OUTDIR.slurm beside OUTDIR), for
# scripts/slurm/wait-job.sh. scripts/slurm/submit.sh submits it for you. See docs/cluster.md.
set -euo pipefail

die() {
    printf 'gearbif-merge: error: %s\n' "$*" >&2
    exit 2
}

(($# == 1)) || die "usage: sbatch --dependency=afterok:ARRAY_JOB_ID gearbif-merge.sbatch OUTDIR"
out=${1%/}
[[ -n $out ]] || die "OUTDIR is empty"
logs=${GEARBIF_SLURM_LOGS:-$out.slurm}

mkdir -p "$logs" || die "cannot create the log directory $logs"
exit_file=$logs/${SLURM_JOB_ID:-local}.exit
started=$(date -u +%FT%TZ)
record() {
    printf '%s\nhost=%s merge started=%s ended=%s\n' "$1" "$(hostname)" "$started" "$(date -u +%FT%TZ)" \
        >"$exit_file.tmp" && mv -f "$exit_file.tmp" "$exit_file"
}
trap 'record $?' EXIT
trap 'exit 143' TERM
trap 'exit 130' INT

[[ -d $out ]] || die "no output directory $out (relative paths are taken from $(pwd))"
gearbif=${GEARBIF:-gearbif}
command -v "$gearbif" >/dev/null 2>&1 || die "gearbif binary '$gearbif' not found on $(hostname); set GEARBIF to its path or put it on PATH"

threads=${SLURM_CPUS_PER_TASK:-1}

echo "gearbif-merge: merging the shards in $out with $threads threads on $(hostname) (job ${SLURM_JOB_ID:-?})"
"$gearbif" merge "$out" --threads "$threads"
