#!/usr/bin/env python3
"""Read a `gearbif run` output directory with pyarrow, polars and DuckDB; check the tables
against the contract of SPEC §5 (column names and types, the job in every file's key-value
metadata, zstd, statistics, task order, no NaN) and the manifest; print a summary.

    python scripts/check_tables.py results/ci-small

Exits non-zero with a message on the first broken rule.
"""
import glob
import json
import math
import os
import sys

import duckdb
import polars as pl
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

TASK_COLUMNS = {
    "task_id": pa.uint64(),
    "seed": pa.uint64(),
    "x0": pa.float64(),
    "v0": pa.float64(),
    "realization": pa.uint32(),
}
RESULT_COLUMNS = {"status": pa.string(), "rhs_evals": pa.uint64(), "events": pa.uint64()}
# The labeller's columns (SPEC §5): checked when present.
LABEL_COLUMNS = {
    "label": pa.string(),
    "period": pa.uint32(),
    "attractor_id": pa.uint32(),
    "lyapunov_max": pa.float64(),
    "lyapunov_min": pa.float64(),
    "regular_fraction": pa.float64(),
    "jumps": pa.uint32(),
}
# Columns after the contract's, documented in docs/jobs.md.
EXTRA_COLUMNS = {
    "periods": pa.uint64(),
    "stop_reason": pa.string(),
    "mean_dwell_regular": pa.float64(),
    "mean_dwell_chaotic": pa.float64(),
    "clamped": pa.uint64(),
    "label_reason": pa.string(),
}
WINDOW_COLUMNS = {
    "task_id": pa.uint64(),
    "window": pa.uint32(),
    "label": pa.string(),
    "attractor_id": pa.uint32(),
    "ftle": pa.float64(),
}
LABELS = {"periodic", "quasiperiodic", "chaotic", "unresolved"}
LABEL_REASONS = {
    "escaped", "chattering", "step-underflow", "no-exponents", "too-short",
    "transient", "slow-convergence", "long-period",
}
STROBE_COLUMNS = {"task_id": pa.uint64(), "n": pa.uint32(), "tau": pa.float64(), "x": pa.float64(), "v": pa.float64()}
STATUSES = {"ok", "escaped", "step-underflow", "chattering"}


def fail(msg: str) -> None:
    sys.exit(f"check_tables: {msg}")


def check(cond: bool, msg: str) -> None:
    if not cond:
        fail(msg)


def file_job(path: str) -> dict:
    """The job JSON in a Parquet file's key-value metadata; also checks zstd and statistics."""
    meta = pq.read_metadata(path)
    kv = {k.decode(): v.decode() for k, v in (meta.metadata or {}).items()}
    check("gearbif.job" in kv, f"{path}: no gearbif.job in the key-value metadata")
    for rg in range(meta.num_row_groups):
        for c in range(meta.num_columns):
            col = meta.row_group(rg).column(c)
            check(col.compression == "ZSTD", f"{path}: column {col.path_in_schema} is {col.compression}, not ZSTD")
            check(col.is_stats_set, f"{path}: column {col.path_in_schema} has no statistics")
    return json.loads(kv["gearbif.job"])


def check_schema(path: str, schema: pa.Schema, expected: dict) -> None:
    got = {f.name: f.type for f in schema}
    check(got == expected, f"{path}: columns {got} != {expected}")


def main(out: str) -> None:
    manifest = json.load(open(os.path.join(out, "manifest.json")))
    check(manifest["state"] == "complete", f"{out}: the run is not complete ({manifest['state']})")
    job = manifest["job"]
    axes = [a["path"] for a in job["sweep"]["axes"]]

    # tasks.parquet with pyarrow
    tasks_path = os.path.join(out, "tasks.parquet")
    tasks = pq.read_table(tasks_path)
    expected = dict(TASK_COLUMNS)
    expected.update({a: pa.float64() for a in axes})
    expected.update(RESULT_COLUMNS)
    expected.update(LABEL_COLUMNS)
    expected.update(EXTRA_COLUMNS)
    check_schema(tasks_path, tasks.schema, expected)
    contract = list(TASK_COLUMNS) + axes + ["status", "label", "period", "attractor_id", "lyapunov_max", "lyapunov_min", "regular_fraction", "jumps", "rhs_evals", "events"]
    check(list(tasks.column_names[: len(contract)]) == contract, f"{tasks_path}: column order {tasks.column_names}")
    inputs = list(TASK_COLUMNS) + axes
    check(list(tasks.column_names[: len(inputs)]) == inputs, f"{tasks_path}: column order {tasks.column_names}")
    check(set(tasks.column("label").to_pylist()) <= LABELS, f"{tasks_path}: unknown label")
    if "label_reason" in tasks.column_names:
        # A reason exactly when the label is unresolved, and a failed run's reason is its status.
        for row in tasks.select(["status", "label", "label_reason"]).to_pylist():
            reason = row["label_reason"]
            check((reason is None) == (row["label"] != "unresolved"), f"{tasks_path}: label_reason {reason!r} with label {row['label']}")
            check(reason is None or reason in LABEL_REASONS, f"{tasks_path}: unknown label_reason {reason!r}")
            check(row["status"] == "ok" or reason == row["status"], f"{tasks_path}: a {row['status']} run with label_reason {reason!r}")
    for name in ["lyapunov_max", "lyapunov_min", "regular_fraction"]:
        if name in tasks.column_names:
            check(not pc.any(pc.is_nan(tasks.column(name))).as_py(), f"{tasks_path}: NaN in {name} (write null)")
    check(file_job(tasks_path) == job, f"{tasks_path}: gearbif.job differs from the manifest's job")
    n_tasks = tasks.num_rows
    check(n_tasks == manifest["counts"]["tasks"], f"{tasks_path}: {n_tasks} rows, manifest says {manifest['counts']['tasks']}")
    ids = tasks.column("task_id").to_pylist()
    check(ids == list(range(n_tasks)), f"{tasks_path}: task_id is not 0..{n_tasks} in order")
    check(set(tasks.column("status").to_pylist()) <= STATUSES, f"{tasks_path}: unknown status")
    for name in ["x0", "v0", *axes]:
        col = tasks.column(name)
        check(col.null_count == 0 and not pc.any(pc.is_nan(col)).as_py(), f"{tasks_path}: {name} has NaN or null")

    # strobe parts with pyarrow
    parts = sorted(glob.glob(os.path.join(out, "strobe", "*.parquet")))
    record = job["run"]["record"]
    check((len(parts) > 0) == (record > 0), f"{out}: {len(parts)} strobe parts with record = {record}")
    strobe_rows = 0
    for p in parts:
        t = pq.read_table(p)
        check_schema(p, t.schema, STROBE_COLUMNS)
        check(file_job(p) == job, f"{p}: gearbif.job differs from the manifest's job")
        strobe_rows += t.num_rows
    check(strobe_rows == manifest["counts"]["strobe_rows"], f"{out}: {strobe_rows} strobe rows, manifest says {manifest['counts']['strobe_rows']}")

    # polars: the same counts, the status column as str, rows in (task_id, n) order, no NaN
    pdf = pl.read_parquet(tasks_path)
    check(pdf.height == n_tasks and pdf.schema["status"] == pl.String and pdf.schema["task_id"] == pl.UInt64, f"polars reads {pdf.schema}")
    status_counts = {r["status"]: r["len"] for r in pdf.group_by("status").len().iter_rows(named=True)}
    check(status_counts == {k: v for k, v in manifest["counts"]["status"].items() if v}, f"status counts {status_counts} vs manifest")
    if parts:
        sdf = pl.read_parquet(os.path.join(out, "strobe", "*.parquet"))
        check(sdf.schema["n"] == pl.UInt32 and sdf.height == strobe_rows, f"polars reads strobe {sdf.schema}")
        keys = sdf.select(["task_id", "n"])
        check(keys.equals(keys.sort(["task_id", "n"])), "strobe rows are not in (task_id, n) order")
        check(not keys.is_duplicated().any(), "duplicate strobe rows")
        check(sdf.select(pl.col(["tau", "x", "v"]).is_nan().any()).sum_horizontal()[0] == 0, "NaN in the strobe rows")

    # DuckDB: a join of the two tables by task_id
    con = duckdb.connect()
    con.execute(f"create view tasks as select * from read_parquet('{tasks_path}')")
    if parts:
        con.execute(f"create view strobe as select * from read_parquet('{os.path.join(out, 'strobe', '*.parquet')}')")
        orphans = con.execute("select count(*) from strobe s anti join tasks t using (task_id)").fetchall()[0][0]
        check(orphans == 0, f"{orphans} strobe rows of no task")
        x_min, x_max = con.execute("select min(x), max(x) from strobe").fetchall()[0]
    else:
        x_min = x_max = math.nan
    types = dict(con.execute("select column_name, column_type from (describe tasks)").fetchall())
    check(types["task_id"] == "UBIGINT" and types["realization"] == "UINTEGER" and types["status"] == "VARCHAR", f"DuckDB types {types}")
    by_axis = ""
    if axes:
        a = axes[0]
        rows = con.execute(f'select "{a}", count(*), avg(rhs_evals) from tasks group by 1 order by 1').fetchall()
        by_axis = f", {len(rows)} values of {a}"

    # The labeller's other tables: readable, with the job in their metadata, ids that resolve.
    extra = []
    windows_path = os.path.join(out, "windows.parquet")
    attractors_path = os.path.join(out, "attractors.parquet")
    windows = pq.read_table(windows_path)
    check_schema(windows_path, windows.schema, WINDOW_COLUMNS)
    attractors = pq.read_table(attractors_path)
    check(attractors.schema.field("attractor_id").type == pa.uint32(), f"{attractors_path}: attractor_id type")
    check(attractors.schema.field("x").type == pa.list_(pa.float64()), f"{attractors_path}: x is not a list of f64")
    known = set(attractors.column("attractor_id").to_pylist())
    check(known == set(range(attractors.num_rows)), f"{attractors_path}: ids are not 0..n")
    used = {i for i in tasks.column("attractor_id").to_pylist() if i is not None}
    used |= {i for i in windows.column("attractor_id").to_pylist() if i is not None}
    check(used <= known, f"{out}: attractor ids {used - known} are not in the catalogue")
    for name, path in [("windows.parquet", windows_path), ("attractors.parquet", attractors_path)]:
        check(file_job(path) == job, f"{path}: gearbif.job differs from the manifest's job")
        extra.append(f"{name} {pq.read_metadata(path).num_rows} rows")
    labels = con.execute("select label, count(*) from tasks group by 1 order by 1").fetchall()
    extra.append("labels " + ", ".join(f"{l} {n}" for l, n in labels))
    if extra:
        by_axis += "; " + ", ".join(extra)

    size = sum(os.path.getsize(p) for p in parts)
    per_row = f"{size / strobe_rows:.1f} bytes/strobe row" if strobe_rows else "no strobe rows"
    print(
        f"{out}: job '{job['name']}' (fingerprint {manifest['fingerprint']}): {n_tasks} tasks {status_counts}{by_axis}; "
        f"{strobe_rows} strobe rows in {len(parts)} parts ({per_row}), x in [{x_min:.4f}, {x_max:.4f}]; "
        f"read by pyarrow {pa.__version__}, polars {pl.__version__}, DuckDB {duckdb.__version__}: OK"
    )


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
