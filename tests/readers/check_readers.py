#!/usr/bin/env python3
"""Open seatopt's Parquet files with the readers seat engineers use, and compute on them.

For every `*.parquet` under the folders given (default: the committed `results/`), this
filters and sorts each file in

- pyarrow compute (`pc.equal` / `pc.is_in` on every string column, `Table.sort_by`, a dataset
  filter expression),
- pandas with the pyarrow dtype backend (boolean mask on a string column, `sort_values`),
- DuckDB (`WHERE ... ORDER BY` straight on the file),
- polars (`filter` + `sort`),

and checks that the Arrow schema pyarrow reads carries seatopt's metadata
(`seatopt.study_kind`, `seatopt.study_sha256`, ...) and plain `string` columns, not `string_view`.

Run by `.ci/run` after `pip install pyarrow pandas duckdb polars`; the Rust test suite stays
Python-free (`tests/readers.rs` opens the same files with polars). Exit status 1 names every file
and reader that failed.

    python3 tests/readers/check_readers.py [DIR ...]
"""

import pathlib
import sys
import traceback

import duckdb
import pandas as pd
import polars as pl
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.dataset as ds
import pyarrow.parquet as pq


def first_value(table, name):
    """The first non-null value of a column (None when every value is null)."""
    column = table[name].drop_null()
    return column[0].as_py() if len(column) else None


def check_pyarrow(path):
    table = pq.read_table(path)
    meta = table.schema.metadata or {}
    for key in (b"seatopt.study_kind", b"seatopt.study_sha256", b"seatopt.version"):
        if key not in meta:
            raise AssertionError(f"Arrow schema metadata lacks {key.decode()} (has {sorted(meta)})")
    strings = []
    for field in table.schema:
        if pa.types.is_string_view(field.type) or pa.types.is_binary_view(field.type):
            raise AssertionError(f"column {field.name} is {field.type}, not a plain string")
        if pa.types.is_string(field.type) or pa.types.is_large_string(field.type):
            strings.append(field.name)
    for name in strings:
        value = first_value(table, name)
        if value is None:
            continue
        kept = table.filter(pc.equal(table[name], value))
        if kept.num_rows == 0:
            raise AssertionError(f"filter {name} == {value!r} kept no row")
        if not pc.all(pc.is_in(kept[name], value_set=pa.array([value]))).as_py():
            raise AssertionError(f"is_in {name} disagrees with equal")
    keys = [(name, "ascending") for name in table.column_names]
    if keys:
        table.sort_by(keys)
    dataset = ds.dataset(path, format="parquet")
    for name in strings:
        value = first_value(table, name)
        if value is not None and dataset.to_table(filter=ds.field(name) == value).num_rows == 0:
            raise AssertionError(f"dataset filter {name} == {value!r} kept no row")
    return len(strings)


def check_pandas(path):
    frame = pd.read_parquet(path, dtype_backend="pyarrow")
    strings = [c for c in frame.columns if str(frame[c].dtype).startswith("string")]
    for name in strings:
        if frame[name].notna().any():
            value = frame[name].dropna().iloc[0]
            if len(frame[frame[name] == value]) == 0:
                raise AssertionError(f"mask {name} == {value!r} kept no row")
    if len(frame.columns):
        frame.sort_values(list(frame.columns))


def check_duckdb(path):
    con = duckdb.connect()
    rel = con.sql(f"SELECT * FROM read_parquet('{path}')")
    columns = rel.columns
    types = [str(t) for t in rel.types]
    strings = [c for c, t in zip(columns, types) if t == "VARCHAR"]
    order = ", ".join(f'"{c}"' for c in columns)
    where = ""
    if strings:
        rows = con.sql(f'SELECT "{strings[0]}" FROM read_parquet(\'{path}\') LIMIT 1').fetchall()
        if rows and rows[0][0] is not None:
            where = f'WHERE "{strings[0]}" = \'' + rows[0][0].replace("'", "''") + "'"
    rows = con.sql(f"SELECT * FROM read_parquet('{path}') {where} ORDER BY {order}").fetchall()
    if where and not rows:
        raise AssertionError(f"{where} kept no row")


def check_polars(path):
    frame = pl.read_parquet(path)
    strings = [c for c, t in frame.schema.items() if t == pl.String]
    for name in strings:
        values = frame[name].drop_nulls()
        if len(values) and frame.filter(pl.col(name) == values[0]).height == 0:
            raise AssertionError(f"filter {name} == {values[0]!r} kept no row")
    if frame.width:
        frame.sort(frame.columns)


def main(argv):
    roots = [pathlib.Path(a) for a in argv] or [pathlib.Path(__file__).resolve().parents[2] / "results"]
    files = sorted(p for root in roots for p in root.rglob("*.parquet"))
    if not files:
        print(f"no Parquet files under {', '.join(map(str, roots))}", file=sys.stderr)
        return 1
    failures = []
    for path in files:
        for reader, check in (
            ("pyarrow", check_pyarrow),
            ("pandas", check_pandas),
            ("duckdb", check_duckdb),
            ("polars", check_polars),
        ):
            try:
                check(path)
            except Exception as e:  # every reader's error is reported, not just the first
                failures.append((path, reader, e))
                traceback.print_exc(limit=1)
    passed = len(files) - len({p for p, _, _ in failures})
    print(
        f"{passed} of {len(files)} Parquet files pass filter + sort in pyarrow {pa.__version__}, "
        f"pandas {pd.__version__}, DuckDB {duckdb.__version__} and polars {pl.__version__}"
    )
    for path, reader, e in failures:
        print(f"FAIL {path} [{reader}]: {type(e).__name__}: {e}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
