#!/usr/bin/env python3
"""Read a `gearbif run` output directory with pyarrow, polars and DuckDB; check the tables
against the contract of SPEC §5 (column names and types, the job in every file's key-value
metadata, zstd, statistics, task order, no NaN) and the manifest; print a summary.

    python scripts/check_tables.py results/ci-small
    python scripts/check_tables.py results/continue-period3-omega   # a `gearbif continue` directory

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
    "joined_by": pa.string(),
}
# A task's start (SPEC §8): its place in a quasi-static sweep's chain and the state it began at.
START_COLUMNS = {
    "direction": pa.string(),
    "chain": pa.uint64(),
    "step": pa.uint32(),
    "x_start": pa.float64(),
    "v_start": pa.float64(),
}
HYSTERESIS_COLUMNS = {
    "path": pa.string(),
    "from": pa.float64(),
    "to": pa.float64(),
    "points": pa.uint32(),
    "group": pa.uint64(),
    "chain_up": pa.uint64(),
    "chain_down": pa.uint64(),
    "x0": pa.float64(),
    "v0": pa.float64(),
    "realization": pa.uint32(),
    "up_attractor_id": pa.uint32(),
    "up_label": pa.string(),
    "down_attractor_id": pa.uint32(),
    "down_label": pa.string(),
    "up_period": pa.uint32(),
    "down_period": pa.uint32(),
}
# The response block (SPEC §10), documented in docs/jobs.md.
RESPONSE_COLUMNS = {
    "regime": pa.string(),
    "contact_fraction": pa.float64(),
    "gap_fraction": pa.float64(),
    "back_fraction": pa.float64(),
    "impacts_drive": pa.float64(),
    "impacts_back": pa.float64(),
    "x_rms": pa.float64(),
    "x_mean": pa.float64(),
    "x_min": pa.float64(),
    "x_max": pa.float64(),
}
REGIMES = {"no-impact", "single-sided", "double-sided"}
# The fault indicators (SPEC §12), after the response block in a job that records spectra.
INDICATOR_COLUMNS = {
    "vib_rms": pa.float64(),
    "vib_crest_factor": pa.float64(),
    "vib_kurtosis": pa.float64(),
    "fm0": pa.float64(),
    "fm4": pa.float64(),
}
# A [gear] job's physical block (SPEC §12), between the response block and the indicators.
PHYSICAL_COLUMNS = {
    "dte_mean_um": pa.float64(),
    "dte_rms_um": pa.float64(),
    "dte_pp_um": pa.float64(),
    "mesh_force_mean_n": pa.float64(),
    "mesh_force_max_n": pa.float64(),
    "dynamic_factor": pa.float64(),
    "dte_ac_rms_um": pa.float64(),
    "mesh_force_peak_factor": pa.float64(),
    "mesh_force_peak_over_ka": pa.float64(),
    "application_factor": pa.float64(),
    "kv_iso_b": pa.float64(),
    "resonance_ratio_n": pa.float64(),
    "mesh_frequency_hz": pa.float64(),
    "vib_rms_m_s2": pa.float64(),
    "vib_peak_m_s2": pa.float64(),
}
SPECTRA_COLUMNS = {"task_id": pa.uint64(), "signal": pa.string(), "order": pa.float64(), "amplitude": pa.float64()}
# A [gear] job's lines in the pair's units, after the nondimensional ones.
SPECTRA_PHYSICAL_COLUMNS = {
    "frequency_hz": pa.float64(),
    "pinion_order": pa.float64(),
    "wheel_order": pa.float64(),
    "amplitude_si": pa.float64(),
    "unit": pa.string(),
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


def check_response(path: str, tasks: pa.Table, job: dict, axes: list) -> None:
    """The response block: known regimes that agree with x_min and η, fractions that sum to 1,
    x_min ≤ x_mean ≤ x_max and |x_mean| ≤ x_rms, and no NaN."""
    for name in RESPONSE_COLUMNS:
        if name != "regime":
            check(not pc.any(pc.is_nan(tasks.column(name))).as_py(), f"{path}: NaN in {name} (write null)")
    check(set(tasks.column("regime").drop_null().to_pylist()) <= REGIMES, f"{path}: unknown regime")
    rows = tasks.select(["task_id", *RESPONSE_COLUMNS, *(["model.eta"] if "model.eta" in axes else [])]).to_pylist()
    for r in rows:
        if r["regime"] is None:
            check(all(r[n] is None for n in RESPONSE_COLUMNS), f"{path}: task {r['task_id']}: a partial response")
            continue
        eta = r.get("model.eta", job["model"]["eta"])
        total = r["contact_fraction"] + r["gap_fraction"] + r["back_fraction"]
        check(abs(total - 1.0) < 1e-9, f"{path}: task {r['task_id']}: fractions sum to {total}")
        want = "no-impact" if r["x_min"] > 0 else "double-sided" if r["x_min"] < -eta else "single-sided"
        check(r["regime"] == want, f"{path}: task {r['task_id']}: regime {r['regime']} with x_min {r['x_min']}")
        eps = 1e-9 * (1.0 + abs(r["x_min"]) + abs(r["x_max"]))
        check(r["x_min"] - eps <= r["x_mean"] <= r["x_max"] + eps, f"{path}: task {r['task_id']}: x_mean outside [x_min, x_max]")
        check(abs(r["x_mean"]) <= r["x_rms"] + eps, f"{path}: task {r['task_id']}: |x_mean| > x_rms")
        check(r["impacts_drive"] >= 0 and r["impacts_back"] >= 0, f"{path}: task {r['task_id']}: negative impacts")


def check_spectra(path: str, tasks: pa.Table, job: dict, con) -> str:
    """spectra.parquet: its schema and job, rows in (task_id, signal, order) order as written
    (x before acceleration), each key once, orders in [0, spectrum_max_order], amplitudes
    finite and non-negative above order 0, every task_id a task's; the indicators finite or
    null, and present exactly for the tasks with lines."""
    t = pq.read_table(path)
    expected = dict(SPECTRA_COLUMNS)
    if job.get("gear") is not None:
        expected.update(SPECTRA_PHYSICAL_COLUMNS)
    check_schema(path, t.schema, expected)
    check(list(t.column_names) == list(expected), f"{path}: column order {t.column_names}")
    check(file_job(path) == job, f"{path}: gearbif.job differs from the manifest's job")
    check(set(t.column("signal").to_pylist()) <= {"x", "acceleration"}, f"{path}: unknown signal")
    df = pl.read_parquet(path)
    ranked = df.with_columns(pl.col("signal").replace_strict({"x": 0, "acceleration": 1}, return_dtype=pl.UInt8).alias("s"))
    keys = ranked.select(["task_id", "s", "order"])
    check(keys.equals(keys.sort(["task_id", "s", "order"])), f"{path}: rows not in (task_id, signal, order) order")
    check(not keys.is_duplicated().any(), f"{path}: duplicate (task_id, signal, order) rows")
    max_order = job["analysis"].get("spectrum_max_order", 5.0)
    check(df.filter((pl.col("order") < 0) | (pl.col("order") > max_order + 1e-12)).height == 0, f"{path}: an order outside [0, {max_order}]")
    check(df.select(pl.col("amplitude").is_nan().any() | pl.col("amplitude").is_infinite().any()).item() is False, f"{path}: a non-finite amplitude")
    check(df.filter((pl.col("order") > 0) & (pl.col("amplitude") < 0)).height == 0, f"{path}: a negative amplitude above order 0")
    for name in INDICATOR_COLUMNS:
        check(not pc.any(pc.is_nan(tasks.column(name))).as_py(), f"{path}: NaN in {name} (write null)")
    orphans = con.execute(f"select count(*) from read_parquet('{path}') s anti join tasks t using (task_id)").fetchall()[0][0]
    check(orphans == 0, f"{path}: {orphans} lines of no task")
    with_lines = set(df["task_id"].unique().to_list())
    with_rms = {i for i, v in zip(tasks.column("task_id").to_pylist(), tasks.column("vib_rms").to_pylist()) if v is not None}
    check(with_lines == with_rms, f"{path}: tasks with lines and tasks with vib_rms differ")
    return f"spectra.parquet {t.num_rows} lines of {len(with_lines)} tasks"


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
    expected.update(START_COLUMNS)
    expected.update(RESPONSE_COLUMNS)
    if job.get("gear") is not None:
        expected.update(PHYSICAL_COLUMNS)
    # Spectra: asked for in the job, or the job's default (then spectra.parquet says so).
    spectra_path = os.path.join(out, "spectra.parquet")
    spectra = job["analysis"].get("spectra", os.path.exists(spectra_path))
    check(os.path.exists(spectra_path) == spectra, f"{out}: spectra.parquet with spectra = {spectra}")
    if spectra:
        expected.update(INDICATOR_COLUMNS)
    check_schema(tasks_path, tasks.schema, expected)
    follow = job["sweep"].get("follow")
    directions = set(tasks.column("direction").to_pylist())
    if follow is None:
        check(directions == {None}, f"{tasks_path}: direction set outside a follow job")
        check(tasks.column("x_start").equals(tasks.column("x0")), f"{tasks_path}: x_start differs from x0")
    else:
        check(directions <= {"up", "down"} and None not in directions, f"{tasks_path}: directions {directions}")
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
    if "joined_by" in tasks.column_names:
        # A run joined to an orbit by its end (docs/analysis.md) is periodic, on an attractor.
        for row in tasks.select(["label", "attractor_id", "joined_by"]).to_pylist():
            joined = row["joined_by"]
            check(joined in (None, "ended-on-orbit", "converging"), f"{tasks_path}: unknown joined_by {joined!r}")
            check(joined is None or (row["label"] == "periodic" and row["attractor_id"] is not None), f"{tasks_path}: joined_by {joined!r} on a {row['label']} row")
            check(row["label"] != "unresolved" or row["attractor_id"] is None, f"{tasks_path}: an unresolved run in attractor {row['attractor_id']}")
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

    check_response(tasks_path, tasks, job, axes)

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
    # Ids are matched along the axes: one row per (attractor, sweep point), ids 0..n each used.
    check(known == set(range(len(known))), f"{attractors_path}: ids are not 0..n")
    check(attractors.schema.field("born").type == pa.bool_(), f"{attractors_path}: born is not bool")
    per_point = con.execute(
        f"select attractor_id, {', '.join(chr(34) + a + chr(34) for a in axes) or '0'}, count(*) c from read_parquet('{attractors_path}') group by all having c > 1"
    ).fetchall()
    check(not per_point, f"{attractors_path}: an id holds two attractors of one point: {per_point[:3]}")
    used = {i for i in tasks.column("attractor_id").to_pylist() if i is not None}
    used |= {i for i in windows.column("attractor_id").to_pylist() if i is not None}
    check(used <= known, f"{out}: attractor ids {used - known} are not in the catalogue")
    for name, path in [("windows.parquet", windows_path), ("attractors.parquet", attractors_path)]:
        check(file_job(path) == job, f"{path}: gearbif.job differs from the manifest's job")
        extra.append(f"{name} {pq.read_metadata(path).num_rows} rows")
    hysteresis_path = os.path.join(out, "hysteresis.parquet")
    both = follow is not None and follow["direction"] == "both"
    check(os.path.exists(hysteresis_path) == both, f"{out}: hysteresis.parquet with follow = {follow}")
    if both:
        h = pq.read_table(hysteresis_path)
        others = {a: pa.float64() for a in axes if a != follow["path"]}
        check_schema(hysteresis_path, h.schema, {**HYSTERESIS_COLUMNS, **others})
        check(file_job(hysteresis_path) == job, f"{hysteresis_path}: gearbif.job differs from the manifest's job")
        ids = set(h.column("up_attractor_id").to_pylist()) | set(h.column("down_attractor_id").to_pylist())
        check(ids <= known, f"{hysteresis_path}: attractor ids {ids - known} are not in the catalogue")
        extra.append(f"hysteresis.parquet {h.num_rows} intervals")
    if spectra:
        extra.append(check_spectra(spectra_path, tasks, job, con))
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


def check_continuation(out: str, manifest: dict) -> None:
    """A `gearbif continue` directory (SPEC §9): branches.parquet and special_points.parquet."""
    job = manifest["job"]
    param = job["continuation"]["parameter"]
    f64s = pa.list_(pa.float64())
    orbit = {param: pa.float64(), "period": pa.uint32(), "x": f64s, "v": f64s,
             "multiplier_re": f64s, "multiplier_im": f64s}
    branches = {"branch_id": pa.uint32(), "point": pa.uint32(), "parent_branch": pa.uint32(), **orbit,
                "stable": pa.bool_(), "x_min": pa.float64(), "x_max": pa.float64(), "regime": pa.string(),
                "crossings_drive": pa.uint32(), "crossings_back": pa.uint32(),
                "newton_iterations": pa.uint32(), "residual": pa.float64(), "det_m": pa.float64()}
    special = {"branch_id": pa.uint32(), "point": pa.uint32(), "kind": pa.string(), **orbit, "detail": pa.string()}
    counts = {}
    for name, expected in [("branches", branches), ("special_points", special)]:
        path = os.path.join(out, f"{name}.parquet")
        table = pq.read_table(path)
        check_schema(path, table.schema, expected)
        check(list(table.column_names) == list(expected), f"{path}: column order {table.column_names}")
        check(file_job(path) == job, f"{path}: gearbif.job differs from the manifest's job")
        counts[name] = pl.read_parquet(path).height
    b = pl.read_parquet(os.path.join(out, "branches.parquet"))
    check(set(b["regime"].unique()) <= {"no-impact", "single-sided", "double-sided"}, "branches: unknown regime")
    k = pl.read_parquet(os.path.join(out, "special_points.parquet"))
    check(set(k["kind"].unique()) <= {"fold", "period-doubling", "grazing", "end"}, "special_points: unknown kind")
    joined = duckdb.sql(f"""select count(*) from '{out}/special_points.parquet' s
                            join '{out}/branches.parquet' b using (branch_id, point)""").fetchall()[0][0]
    check(joined == counts["special_points"], "special_points: a row names no point of branches.parquet")
    check(manifest["counts"]["points"] == counts["branches"], "manifest: point count differs")
    print(f"{out}: continuation, {counts['branches']} points, {counts['special_points']} special points: OK")
    if "curves" in manifest:
        check_curves(out, manifest)


def check_curves(out: str, manifest: dict) -> None:
    """The curves in two parameters (SPEC §11): curves.parquet and codim2_points.parquet."""
    job = manifest["job"]
    a, b = manifest["curves"]["parameters"]
    check([a, b] == [job["continuation"]["parameter"], job["continuation"]["curves"]["parameter"]],
          "manifest: curves' parameters differ from the job's")
    f64s = pa.list_(pa.float64())
    orbit = {"period": pa.uint32(), a: pa.float64(), b: pa.float64(), "x": f64s, "v": f64s,
             "multiplier_re": f64s, "multiplier_im": f64s}
    curves = {"curve_id": pa.uint32(), "point": pa.uint32(), "kind": pa.string(), **orbit,
              "from_branch": pa.uint32(), "from_point": pa.uint32(), "condition": pa.float64(),
              "det_m": pa.float64(), "residual": pa.float64(),
              "crossings_drive": pa.uint32(), "crossings_back": pa.uint32(),
              "flip_coefficient": pa.float64()}
    codim2 = {"kind": pa.string(), **orbit, "curve_ids": pa.list_(pa.uint32()), "curve_id": pa.uint32(),
              "point": pa.uint32(), "detail": pa.string()}
    for name, expected in [("curves", curves), ("codim2_points", codim2)]:
        path = os.path.join(out, f"{name}.parquet")
        table = pq.read_table(path)
        check_schema(path, table.schema, expected)
        check(list(table.column_names) == list(expected), f"{path}: column order {table.column_names}")
        check(file_job(path) == job, f"{path}: gearbif.job differs from the manifest's job")
    c = pl.read_parquet(os.path.join(out, "curves.parquet"))
    k = pl.read_parquet(os.path.join(out, "codim2_points.parquet"))
    check(set(c["kind"].unique()) <= {"fold", "period-doubling", "grazing"}, "curves: unknown kind")
    check(set(k["kind"].unique()) <= {"cusp", "degenerate-period-doubling", "fold-grazing",
                                      "period-doubling-grazing", "double-grazing", "grazing-end", "end"},
          "codim2_points: unknown kind")
    joined = duckdb.sql(f"""select count(*) from '{out}/codim2_points.parquet' k
                            join '{out}/curves.parquet' c using (curve_id, point)""").fetchall()[0][0]
    check(joined == k.height, "codim2_points: a row names no point of curves.parquet")
    froms = duckdb.sql(f"""select count(*) from (select distinct from_branch, from_point from '{out}/curves.parquet') c
                           join '{out}/special_points.parquet' s
                           on s.branch_id = c.from_branch and s.point = c.from_point""").fetchall()[0][0]
    check(froms == c.select(["from_branch", "from_point"]).unique().height,
          "curves: from_branch, from_point name no special point")
    check(manifest["curves"]["counts"]["points"] == c.height, "manifest: curve point count differs")
    check(c.filter(pl.col("kind") != "period-doubling")["flip_coefficient"].null_count()
          == c.filter(pl.col("kind") != "period-doubling").height,
          "curves: a flip_coefficient off a period-doubling curve")
    print(f"{out}: curves in ({a}, {b}), {c['curve_id'].n_unique()} curves, {c.height} points, "
          f"{k.height} codimension-two points: OK")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    m = json.load(open(os.path.join(sys.argv[1], "manifest.json")))
    if m.get("kind") == "continuation":
        check_continuation(sys.argv[1], m)
    else:
        main(sys.argv[1])
