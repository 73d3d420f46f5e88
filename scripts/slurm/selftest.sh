#!/usr/bin/env bash
# Checks a Slurm cluster end to end and times it: a 4-task job array, a job that depends on it
# (afterok), and, given a job file, the whole gearbif pipeline of submit.sh and wait-job.sh.
#
#   scripts/slurm/selftest.sh [JOB.toml [N]]
#
# With GEARBIF_SLURM_LOCAL=1 (the default when SLURM_CONF is unset) it first starts the one-node
# cluster of local-cluster.sh and stops it at the end (keep it with GEARBIF_SLURM_KEEP=1).
# The gearbif part needs GEARBIF (default `gearbif` on PATH) with `run --shard` and `merge`.
# Exit status 0 when everything ran and succeeded. See docs/cluster.md.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
job=${1:-}
shards=${2:-4}
local_cluster=${GEARBIF_SLURM_LOCAL:-$([[ -z ${SLURM_CONF:-} ]] && echo 1 || echo 0)}
work=$(mktemp -d "${TMPDIR:-/tmp}/gearbif-selftest.XXXXXX")
export GEARBIF_POLL=${GEARBIF_POLL:-0.5}

say() { printf 'selftest: %s\n' "$*" >&2; }
fail() {
    printf 'selftest: FAILED: %s\n' "$*" >&2
    exit 1
}
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN {printf "%.1f", b - a}'; }

cleanup() {
    local rc=$?
    if [[ $local_cluster == 1 && ${GEARBIF_SLURM_KEEP:-0} != 1 ]]; then
        "$here/local-cluster.sh" stop || true
    fi
    if ((rc == 0)); then rm -rf "$work"; else say "outputs kept in $work"; fi
    exit "$rc"
}
trap cleanup EXIT

if [[ $local_cluster == 1 ]]; then
    t=$(now)
    eval "$("$here/local-cluster.sh" start | tail -n 1)"
    say "cluster up in $(since "$t") s"
fi
command -v sbatch >/dev/null 2>&1 || fail "no sbatch on PATH"
say "$(sinfo --version), partition $(sinfo -h -o '%P' | head -n 1), $(sinfo -h -o '%C' | head -n 1) CPUs (allocated/idle/other/total)"

# 1. A plain array: each task writes its index.
t=$(now)
array=$(sbatch --parsable --array=0-3 --output="$work/array-%A_%a.out" --job-name=selftest-array \
    --wrap "echo \$SLURM_ARRAY_TASK_ID > $work/task-\$SLURM_ARRAY_TASK_ID.txt") || fail "sbatch of the array"
array=${array%%;*}
# 2. A job that may run only after every task of the array succeeded.
dep=$(sbatch --parsable --dependency="afterok:$array" --output="$work/dep-%j.out" --job-name=selftest-dep \
    --wrap "cat $work/task-*.txt | sort -n | tr '\\n' ' ' > $work/after.txt") || fail "sbatch of the dependent job"
dep=${dep%%;*}
"$here/wait-job.sh" "$array,$dep" 120 || fail "jobs $array,$dep (outputs in $work)"
for i in 0 1 2 3; do
    [[ $(cat "$work/task-$i.txt" 2>/dev/null) == "$i" ]] || fail "array task $i wrote no $work/task-$i.txt"
done
[[ $(cat "$work/after.txt") == "0 1 2 3 " ]] || fail "the dependent job saw '$(cat "$work/after.txt")', not all four outputs"
say "array of 4 and its afterok job: ok in $(since "$t") s"

# 3. The gearbif pipeline.
if [[ -n $job ]]; then
    t=$(now)
    ids=$("$here/submit.sh" "$job" "$work/out" "$shards") || fail "submit.sh"
    read -r a m <<<"$ids"
    "$here/wait-job.sh" "$a,$m" 1800 "$work/out.slurm" || {
        tail -n 5 "$work"/out.slurm/*.out >&2 || true
        fail "gearbif jobs $a,$m"
    }
    say "gearbif $job in $shards shards and its merge: ok in $(since "$t") s"
fi
say "all ok"
