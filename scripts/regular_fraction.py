#!/usr/bin/env python3
"""Load a gearbif result and print the regular fraction per σ_k, with polars and with DuckDB.

    python scripts/regular_fraction.py results/quickstart

The README shows this; CI runs it on the quickstart's output.
"""
import os
import sys

import duckdb
import polars as pl


def main(out: str) -> None:
    tasks_path = os.path.join(out, "tasks.parquet")
    axis = "model.stiffness.sigma_k"

    # polars: mean and standard error of the regular fraction per σ_k and initial condition
    tasks = pl.read_parquet(tasks_path)
    if axis not in tasks.columns:
        sys.exit(f"{tasks_path}: no {axis} column; this script reads a sweep over σ_k")
    summary = (
        tasks.group_by([axis, "x0", "v0"])
        .agg(
            pl.col("regular_fraction").mean().alias("regular_fraction"),
            (pl.col("regular_fraction").std() / pl.len().sqrt()).alias("stderr"),
            pl.col("jumps").mean().alias("jumps"),
            pl.col("label").mode().first().alias("label"),
            pl.len().alias("runs"),
        )
        .sort([axis, "v0"], descending=[False, True])
    )
    with pl.Config(tbl_rows=100, tbl_cols=10, tbl_width_chars=120):
        print(summary)

    # DuckDB: the same regular fraction, straight from the Parquet file
    rows = duckdb.sql(
        f"""select "{axis}" as sigma_k, avg(regular_fraction) as regular, avg(jumps) as jumps
            from '{tasks_path}' group by 1 order by 1"""
    ).fetchall()
    print("sigma_k  regular_fraction  jumps  (both initial conditions, DuckDB)")
    for sigma_k, regular, jumps in rows:
        print(f"{sigma_k:7.3f}  {regular:16.3f}  {jumps:5.2f}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/quickstart")
