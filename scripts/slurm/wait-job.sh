#!/usr/bin/env bash
# Waits until Slurm jobs, every task of an array included, have left the queue, then tells whether
# each of them succeeded.
#
#   scripts/slurm/wait-job.sh JOBID[,JOBID...] [TIMEOUT] [LOGDIR]
#
# TIMEOUT in seconds, 0 (the default) for none. LOGDIR holds the <job>_<task>.exit and <job>.exit
# files that gearbif-array.sbatch and gearbif-merge.sbatch write (submit.sh prints it).
#
# How a task's outcome is known, with no accounting database (sacct) needed:
#   1. `scontrol show job` while Slurm still remembers the job (MinJobAge, 300 s by default):
#      JobState must be COMPLETED;
#   2. the task's exit file in LOGDIR, if given: its first line, the exit code, must be 0.
# A task fails if either source says so, and also if neither knows it (purged from slurmctld and
# no exit file: a task killed before it could write one). The tasks are those seen in the queue,
# in scontrol or in LOGDIR, and those that submit.sh recorded in LOGDIR/<job>.submitted. A job held forever by a dependency that
# can no longer be met (DependencyNeverSatisfied) counts as failed at once.
#
# Exit status: 0 all succeeded; 1 a task failed or its outcome is unknown; 2 bad arguments;
# 3 the timeout passed with tasks still queued or running (they go on: scancel them if need be).
# Environment: GEARBIF_POLL, seconds between squeue calls (default 2).
set -euo pipefail

die() {
    printf 'wait-job: error: %s\n' "$*" >&2
    exit 2
}
log() { printf 'wait-job: %s\n' "$*" >&2; }

(($# >= 1 && $# <= 3)) || die "usage: wait-job.sh JOBID[,JOBID...] [TIMEOUT] [LOGDIR]"
jobs=$1
timeout=${2:-0}
logs=${3:-}
poll=${GEARBIF_POLL:-2}
[[ $jobs =~ ^[0-9]+(_[0-9]+)?(,[0-9]+(_[0-9]+)?)*$ ]] || die "bad job id list '$jobs' (expected e.g. 12 or 12,13)"
[[ $timeout =~ ^[0-9]+$ ]] || die "TIMEOUT must be a whole number of seconds, not '$timeout'"
for tool in squeue scontrol; do
    command -v "$tool" >/dev/null 2>&1 || die "no $tool on PATH (is SLURM_CONF set, is this a Slurm node?)"
done
IFS=, read -r -a ids <<<"$jobs"

declare -A queued_state=() # task key (JOB or JOB_TASK) -> last state seen in squeue
declare -A slurm_state=()  # task key -> JobState and ExitCode from scontrol
declare -A exit_code=()    # task key -> first line of its exit file
err=$(mktemp)
trap 'rm -f "$err"' EXIT

# Polls squeue once: fills queued_state and sets $active to the tasks that may still run.
active=0
poll_queue() {
    local out line key st reason
    active=0
    if ! out=$(squeue -h -r -j "$jobs" -o '%i|%T|%r' 2>"$err"); then
        # An id that slurmctld has already forgotten is "invalid": it has left the queue.
        if grep -qi 'invalid job id' "$err"; then
            return 0
        fi
        log "squeue failed ($(head -n 1 "$err")); retrying"
        active=1
        return 0
    fi
    while IFS='|' read -r key st reason; do
        [[ -n $key ]] || continue
        queued_state[$key]=$st
        if [[ $st == PENDING && $reason == DependencyNeverSatisfied ]]; then
            queued_state[$key]="PENDING (DependencyNeverSatisfied: what it depends on failed)"
        else
            active=$((active + 1))
        fi
    done <<<"$out"
}

t0=$SECONDS
last_report=$t0
while :; do
    poll_queue
    ((active == 0)) && break
    if ((timeout > 0 && SECONDS - t0 >= timeout)); then
        log "timeout after ${timeout} s: $active task(s) of $jobs still queued or running"
        squeue -r -j "$jobs" >&2 || true
        exit 3
    fi
    if ((SECONDS - last_report >= 60)); then
        log "$active task(s) of $jobs still queued or running after $((SECONDS - t0)) s"
        last_report=$SECONDS
    fi
    sleep "$poll"
done

# What slurmctld still remembers of the finished jobs.
field() { [[ $1 =~ (^|[[:space:]])$2=([^[:space:]]*) ]] && printf '%s' "${BASH_REMATCH[2]}"; }
for id in "${ids[@]}"; do
    out=$(scontrol -o show job "$id" 2>/dev/null) || continue
    while IFS= read -r line; do
        [[ -n $line ]] || continue
        job_id=$(field "$line" JobId) || continue
        key=$job_id
        if array_job=$(field "$line" ArrayJobId) && task=$(field "$line" ArrayTaskId); then
            key=${array_job}_$task
        fi
        slurm_state[$key]="$(field "$line" JobState || true) $(field "$line" ExitCode || true)"
    done <<<"$out"
done

# expected_tasks ID SPEC: the keys of the tasks of array ID submitted as --array=SPEC (0-9:2,12).
declare -A expected=()
expected_tasks() {
    local id=$1 part lo hi step i parts
    IFS=, read -r -a parts <<<"${2%%%*}"
    for part in "${parts[@]}"; do
        [[ $part =~ ^([0-9]+)(-([0-9]+)(:([0-9]+))?)?$ ]] || {
            log "cannot read the array spec '$2' of job $id; ignoring it"
            return 0
        }
        lo=${BASH_REMATCH[1]} hi=${BASH_REMATCH[3]:-${BASH_REMATCH[1]}} step=${BASH_REMATCH[5]:-1}
        for ((i = lo; i <= hi; i += step)); do expected[${id}_$i]=1; done
    done
}

# What the jobs' own exit files say, and which tasks submit.sh submitted (LOGDIR/<id>.submitted).
[[ -z $logs || -d $logs ]] || log "no log directory $logs: no task wrote an exit file"
if [[ -n $logs && -d $logs ]]; then
    shopt -s nullglob
    for id in "${ids[@]}"; do
        if [[ -f $logs/$id.submitted ]]; then
            read -r kind spec <"$logs/$id.submitted" || true
            case $kind in
                array) expected_tasks "$id" "$spec" ;;
                single) expected[$id]=1 ;;
            esac
        fi
        for f in "$logs/$id".exit "$logs/${id}"_*.exit; do
            [[ -f $f ]] || continue
            key=$(basename "$f" .exit)
            exit_code[$key]=$(head -n 1 "$f")
        done
    done
fi

declare -A keys=()
for key in "${!queued_state[@]}" "${!slurm_state[@]}" "${!exit_code[@]}" "${!expected[@]}"; do keys[$key]=1; done
((${#keys[@]} > 0)) || {
    log "no record of job(s) $jobs: unknown ids, or finished more than MinJobAge ago with no exit files${logs:+ in $logs}"
    exit 1
}

ok=0 failed=0
while IFS= read -r key; do
    st=${slurm_state[$key]:-} code=${exit_code[$key]:-} q=${queued_state[$key]:-}
    why=""
    if [[ $q == *DependencyNeverSatisfied* ]]; then
        why=$q
    elif [[ -z $st && -z $code ]]; then
        why="outcome unknown: purged from slurmctld and no exit file${logs:+ in $logs}"
    elif [[ -n $st && $st != "COMPLETED "* ]]; then
        why="JobState=${st% *} ExitCode=${st#* }"
    elif [[ -n $code && $code != 0 ]]; then
        why="exit code $code"
    fi
    if [[ -z $why ]]; then
        ok=$((ok + 1))
    else
        failed=$((failed + 1))
        where=""
        [[ -n $logs && -f $logs/$key.out ]] && where=" (log: $logs/$key.out)"
        log "$key failed: $why$where"
    fi
done < <(printf '%s\n' "${!keys[@]}" | sort -t_ -k1,1n -k2,2n)

log "$jobs: $ok of $((ok + failed)) task(s) succeeded, $failed failed ($((SECONDS - t0)) s waited)"
((failed == 0))
