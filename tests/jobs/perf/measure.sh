#!/usr/bin/env bash
# The measurements of the "Batch engine (issue #3)" section of docs/performance-history.md.
# Run from the repository root after `cargo build --release`; needs /usr/bin/time
# (apt-get install -y time). About five minutes on two cores.
set -euo pipefail
B=./target/release/gearbif
W=${TMPDIR:-/tmp}/gearbif-perf
PY=${PYTHON:-.venv/bin/python}   # with pyarrow
rm -rf "$W"; mkdir -p "$W"
date -u; uptime; grep -m1 "model name" /proc/cpuinfo; nproc

echo "== thread scaling: tests/jobs/perf/speedup.toml, 3 rounds of 1 then 2 threads"
for round in 1 2 3; do
  for t in 1 2; do
    rm -rf "$W/s$t"
    /usr/bin/time -f "threads=$t wall=%e user=%U" $B run tests/jobs/perf/speedup.toml --out "$W/s$t" --threads $t --quiet
  done
done
cmp "$W/s1/tasks.parquet" "$W/s2/tasks.parquet" && echo "tasks.parquet identical for 1 and 2 threads"

echo "== control: the same trace alone, then two copies at once (the machine's own 2-core scaling)"
T="$B trace --x0 -9 --v0 -1 --transient 300000 --periods 10"
for round in 1 2 3; do
  /usr/bin/time -f "alone wall=%e" $T >/dev/null
  ( /usr/bin/time -f "pair wall=%e" $T >/dev/null & /usr/bin/time -f "pair wall=%e" $T >/dev/null; wait )
done

echo "== per-core throughput: one long trace vs 200 tasks of the same trajectory on 1 thread"
for round in 1 2 3; do
  $B trace --x0 -9 --v0 1 --transient 199000 --periods 1000 \
    | python3 -c "import json,sys; d=json.load(sys.stdin); print(f'trace: 200000 periods in {d[\"seconds\"]:.3f} s: {200000/d[\"seconds\"]:.0f} periods/s, {d[\"rhs_evals\"]/200000:.1f} rhs evals/period')"
  rm -rf "$W/ov"
  /usr/bin/time -f "engine wall=%e user=%U" $B run tests/jobs/perf/overhead.toml --out "$W/ov" --threads 1 --quiet
  $PY - "$W/ov" <<'PY'
import json, sys, pyarrow.parquet as pq
m = json.load(open(sys.argv[1] + "/manifest.json")); t = m["timings"]
rhs = sum(pq.read_table(sys.argv[1] + "/tasks.parquet").column("rhs_evals").to_pylist())
print(f"engine: 200 tasks x 2000 periods in {t['wall_seconds']:.3f} s wall: {400000/t['wall_seconds']:.0f} periods/s; "
      f"integrating {t['task_seconds']:.3f} s, outside integration {(t['wall_seconds']-t['task_seconds'])/200*1e3:.3f} ms/task "
      f"({(t['wall_seconds']/t['task_seconds']-1)*100:.2f}%); {rhs/400000:.1f} rhs evals/period")
PY
done

echo "== memory and bytes: tests/jobs/perf/rss.toml (2x10^7 strobe rows), 2 threads"
/usr/bin/time -v $B run tests/jobs/perf/rss.toml --out "$W/rss" --quiet 2> "$W/rss.time"
grep -E "Elapsed|Maximum resident|User time|Percent of CPU" "$W/rss.time"
$PY - "$W/rss" <<'PY'
import glob, json, os, sys
d = sys.argv[1]; m = json.load(open(d + "/manifest.json"))
parts = glob.glob(d + "/strobe/*.parquet"); size = sum(os.path.getsize(p) for p in parts)
rows = m["counts"]["strobe_rows"]
print(f"{rows} strobe rows in {len(parts)} parts, {size} bytes: {size/rows:.2f} bytes/row; "
      f"tasks.parquet {os.path.getsize(d + '/tasks.parquet')} bytes for {m['counts']['tasks']} tasks")
PY
rm -rf "$W"
