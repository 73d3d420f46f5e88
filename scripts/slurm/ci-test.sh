#!/usr/bin/env bash
# CI: a gearbif job as a real Slurm job array of shards and its merge, against a run of the same
# job on this machine; the tables must be identical.
#
#   scripts/slurm/ci-test.sh [JOB.toml [N]]     # default: jobs/ci-small.toml in 3 shards
#
# 1. Starts the one-node cluster of local-cluster.sh (which installs slurmctld, slurmd,
#    slurm-client and munge with apt-get when they are missing), unless SLURM_CONF points at a
#    cluster already (then the work directory must be on a file system the nodes share).
# 2. Runs JOB here: `gearbif run JOB --out WORK/single`, the reference.
# 3. Submits it with submit.sh as an array of N shards (`gearbif run --shard I/N`) and the merge
#    (`gearbif merge`, afterok on the array), and waits with wait-job.sh (squeue and scontrol; no
#    accounting database).
# 4. Compares the merged directory with the reference: tasks.parquet, attractors.parquet,
#    windows.parquet and every strobe part byte for byte (the engine writes no timings into
#    them, so equal contents are equal bytes), the figures/*.png that run and merge draw, and
#    manifest.json's job, counts, chunks and basins.
# 5. Stops the cluster it started (by a trap, so on failure too) and prints how long each step
#    took and the total.
#
# Exit status: 0 when the tables are identical; 1 on any difference or failure. When Slurm is not
# installed and cannot be (not root, no apt-get, or apt-get fails), it prints "skipped" and exits
# 0; GEARBIF_SLURM_REQUIRED=1 makes that a failure.
# Environment: GEARBIF, the binary (default: target/release/gearbif, built with cargo if GEARBIF is
# unset); GEARBIF_CI_WORK, the work directory (default: a new one under target/); GEARBIF_SLURM_KEEP=1
# leaves the cluster running; and those of local-cluster.sh. See docs/cluster.md.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
job=${1:-$root/jobs/ci-small.toml}
shards=${2:-3}
export GEARBIF_POLL=${GEARBIF_POLL:-0.5}

say() { printf 'ci-test: %s\n' "$*" >&2; }
fail() {
    printf 'ci-test: FAILED: %s\n' "$*" >&2
    exit 1
}
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN {printf "%.1f", b - a}'; }
t_start=$(now)
times=()
step() { times+=("$1: $2 s"); }

[[ -f $job ]] || fail "no job file $job"
[[ $shards =~ ^[1-9][0-9]*$ ]] || fail "N must be a positive integer, not '$shards'"
job=$(realpath "$job")

have_slurm() {
    command -v sbatch >/dev/null 2>&1 && command -v slurmctld >/dev/null 2>&1 &&
        command -v slurmd >/dev/null 2>&1 && { command -v munged >/dev/null 2>&1 || [[ -x /usr/sbin/munged ]]; }
}
skip() {
    if [[ ${GEARBIF_SLURM_REQUIRED:-0} == 1 ]]; then
        fail "$* (GEARBIF_SLURM_REQUIRED=1)"
    fi
    say "skipped: $*"
    exit 0
}

local_cluster=0
[[ -z ${SLURM_CONF:-} ]] && local_cluster=1
if ((local_cluster == 1)) && ! have_slurm; then
    [[ $(id -u) -eq 0 ]] || skip "Slurm is not installed, and installing it needs root"
    command -v apt-get >/dev/null 2>&1 || skip "Slurm is not installed, and there is no apt-get to install it"
fi

# The binary, fresh.
if [[ -z ${GEARBIF:-} ]]; then
    t=$(now)
    (cd "$root" && cargo build --release --quiet) || fail "cargo build --release"
    export GEARBIF=$root/target/release/gearbif
    step "build (cargo build --release, usually a no-op in CI)" "$(since "$t")"
fi
[[ -x $GEARBIF ]] || fail "no gearbif binary at $GEARBIF"
GEARBIF=$(realpath "$GEARBIF")
export GEARBIF

work=${GEARBIF_CI_WORK:-}
if [[ -z $work ]]; then
    mkdir -p "$root/target"
    work=$(mktemp -d "$root/target/slurm-ci.XXXXXX")
fi
mkdir -p "$work"
work=$(realpath "$work")

stopped=0
stop_cluster() {
    if ((local_cluster == 1 && stopped == 0)) && [[ ${GEARBIF_SLURM_KEEP:-0} != 1 ]]; then
        stopped=1
        "$here/local-cluster.sh" stop || true
    fi
}
cleanup() {
    local rc=$?
    stop_cluster
    if ((rc == 0)); then rm -rf "$work"; else say "outputs kept in $work"; fi
    exit "$rc"
}
trap cleanup EXIT

# 1. The cluster.
if ((local_cluster == 1)); then
    t=$(now)
    installed=0
    have_slurm && installed=1
    if ! env_line=$("$here/local-cluster.sh" start | tail -n 1); then
        have_slurm || skip "Slurm is not installed, and apt-get could not install it (see ${GEARBIF_SLURM_DIR:-/tmp/gearbif-slurm}/apt.log)"
        fail "the local cluster did not start"
    fi
    eval "$env_line"
    if ((installed == 1)); then
        step "cluster start (Slurm already installed)" "$(since "$t")"
    else
        step "cluster install and start" "$(since "$t")"
    fi
fi
command -v sbatch >/dev/null 2>&1 || fail "no sbatch on PATH"
say "$(sinfo --version), $(sinfo -h -o '%C' | head -n 1) CPUs (allocated/idle/other/total); $("$GEARBIF" --version)"

# 2. The reference, on this machine.
t=$(now)
"$GEARBIF" run "$job" --out "$work/single" --quiet || fail "gearbif run $job (the single-machine reference)"
step "single-machine run" "$(since "$t")"

# 3. The array of shards and the merge, through Slurm.
t=$(now)
ids=$(GEARBIF_SLURM_LOGS="$work/slurm-logs" "$here/submit.sh" "$job" "$work/sharded" "$shards") || fail "submit.sh"
read -r array merge <<<"$ids"
if ! "$here/wait-job.sh" "$array,$merge" 900 "$work/slurm-logs"; then
    for f in "$work"/slurm-logs/*.out; do
        [[ -f $f ]] && { say "--- $f"; tail -n 20 "$f" >&2; }
    done
    fail "the Slurm jobs $array (array of $shards) and $merge (merge)"
fi
step "Slurm: $shards shards and the merge (submit to merge done)" "$(since "$t")"

# 4. The same tables.
t=$(now)
single=$work/single sharded=$work/sharded
[[ -f $sharded/manifest.json ]] || fail "the merge wrote no $sharded/manifest.json"
[[ ! -e $sharded/chunks ]] || fail "the merge left $sharded/chunks behind"
n=$(find "$sharded/shards" -name 'shard-*-of-*.json' | wc -l)
((n == shards)) || fail "$sharded/shards holds $n shard manifests, not $shards"
differ=0
compare() {
    if ! cmp "$single/$1" "$sharded/$1"; then
        say "differs: $1"
        differ=1
    fi
}
for f in tasks.parquet attractors.parquet windows.parquet; do
    [[ -f $sharded/$f ]] || fail "the merge wrote no $f"
    compare "$f"
done
parts_single=$(cd "$single" && find strobe -name '*.parquet' 2>/dev/null | sort)
parts_sharded=$(cd "$sharded" && find strobe -name '*.parquet' 2>/dev/null | sort)
[[ $parts_single == "$parts_sharded" ]] || fail "the strobe parts differ: $(echo "$parts_single" | wc -l) here, $(echo "$parts_sharded" | wc -l) merged"
for p in $parts_single; do compare "$p"; done
# The figures that run and merge draw at their end.
figs_single=$(cd "$single" && find figures -name '*.png' 2>/dev/null | sort)
figs_sharded=$(cd "$sharded" && find figures -name '*.png' 2>/dev/null | sort)
[[ $figs_single == "$figs_sharded" ]] || fail "the figures differ: '$figs_single' here, '$figs_sharded' merged"
for p in $figs_single; do compare "$p"; done
python3 - "$single/manifest.json" "$sharded/manifest.json" "$shards" <<'EOF' || differ=1
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
bad = [k for k in ("format", "state", "fingerprint", "job", "chunks", "counts", "basins") if a.get(k) != b.get(k)]
if b.get("shards") != int(sys.argv[3]):
    bad.append("shards")
for k in bad:
    print(f"ci-test: manifest.json's {k} differs: {a.get(k)!r} here, {b.get(k)!r} merged", file=sys.stderr)
sys.exit(1 if bad else 0)
EOF
((differ == 0)) || fail "the merged tables differ from the single-machine run's"
rows=$(python3 -c 'import json,sys; c=json.load(open(sys.argv[1]))["counts"]; print(c["tasks"], "tasks,", c["strobe_rows"], "strobe rows,", c["attractors"], "attractors")' "$sharded/manifest.json")
step "comparison" "$(since "$t")"
say "identical: tasks, attractors, windows, $(echo "$parts_single" | grep -c .) strobe parts, $(echo "$figs_single" | grep -c .) figures and the manifest's counts and basins ($rows)"

# 5. Stop, and the times.
if ((local_cluster == 1)) && [[ ${GEARBIF_SLURM_KEEP:-0} != 1 ]]; then
    t=$(now)
    stop_cluster
    step "cluster stop" "$(since "$t")"
fi
for s in "${times[@]}"; do say "  $s"; done
say "ok: $(basename "$job") in $shards Slurm shards = one run; total $(since "$t_start") s"
