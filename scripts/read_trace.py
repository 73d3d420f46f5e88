#!/usr/bin/env python3
"""Read a `gearbif trace` Parquet file with pyarrow, polars and DuckDB, check its schema and
metadata, and print the last strobe points.

    python scripts/read_trace.py results/trace/fig4a.parquet
"""
import json
import sys

import duckdb
import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq


def main(path: str) -> None:
    table = pq.read_table(path)
    expected = {"task_id": pa.uint64(), "n": pa.uint32(), "tau": pa.float64(), "x": pa.float64(), "v": pa.float64()}
    got = {f.name: f.type for f in table.schema}
    assert got == expected, f"schema {got} != {expected}"
    meta = pq.read_metadata(path)
    kv = {k.decode(): v.decode() for k, v in meta.metadata.items()}
    model = json.loads(kv["gearbif.model"])
    assert model["omega"] == 1.5, model
    assert meta.row_group(0).column(0).compression == "ZSTD"

    df = pl.read_parquet(path)
    assert df.height == table.num_rows and df.null_count().sum_horizontal()[0] == 0
    n_rows, x_min, x_max = duckdb.sql(f"select count(*), min(x), max(x) from '{path}'").fetchall()[0]
    assert n_rows == table.num_rows
    print(f"{path}: {n_rows} strobe rows, x in [{x_min:.4f}, {x_max:.4f}], model omega={model['omega']}")
    print(df.tail(6))


if __name__ == "__main__":
    main(sys.argv[1])
