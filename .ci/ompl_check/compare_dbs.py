#!/usr/bin/env python3
"""Compare two OMPL benchmark databases, and check their runs against a CSV.

    compare_dbs.py OURS.db REFERENCE.db [--csv RUNS.csv] [--map CSV_COLUMN=RUNS_COLUMN]...

OURS.db is written by the ompl_bench crate; REFERENCE.db is what OMPL's own reader
(ompl_benchmark_statistics) builds from the crate's logs. They must agree table by table
(sqlite_master, including the stored schema text, PRAGMA table_info of every table and view)
and row by row (tables in rowid order, views as they sort): same storage class per cell, text
and integers equal, reals equal within a relative tolerance (default 1e-12).

With --csv, every row of the CSV is matched to a run of each database: rows are grouped by
(experiment, planner) -- the CSV columns named by --experiment-column (after
--experiment-prefix) and --planner-column, the database's experiments.name and
plannerConfigs.name -- and paired in order within a group.
A CSV column is compared with the runs column of the same name, or the one --map names.
CSV spellings accepted: empty, nan, NaN, inf for NULL (the reader stores NULL for nan and
inf); true/false for 1/0.

Exits 0 when everything agrees, 1 with the first differences listed otherwise.
"""

import argparse
import csv
import math
import sqlite3
import sys
from collections import OrderedDict

MAX_REPORTED = 25


class Differences:
    def __init__(self):
        self.items = []

    def add(self, text):
        self.items.append(text)

    def __bool__(self):
        return bool(self.items)

    def report(self, title):
        print(f"{title}: {len(self.items)} difference(s)")
        for text in self.items[:MAX_REPORTED]:
            print("  " + text)
        if len(self.items) > MAX_REPORTED:
            print(f"  ... and {len(self.items) - MAX_REPORTED} more")


class Counts:
    def __init__(self):
        self.rows = 0
        self.cells = 0
        self.reals_exact = 0
        self.reals_close = 0


def same_cell(a, b, rtol, counts):
    """Same storage class; reals within rtol (relative)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        if a == b:
            counts.reals_exact += 1
            return True
        if math.isclose(a, b, rel_tol=rtol, abs_tol=0.0):
            counts.reals_close += 1
            return True
        return False
    return a == b


def objects(conn):
    return conn.execute(
        "SELECT type, name, tbl_name, sql FROM sqlite_master ORDER BY type, name"
    ).fetchall()


def rows_of(conn, kind, name):
    order = " ORDER BY rowid" if kind == "table" else ""
    try:
        return conn.execute(f'SELECT * FROM "{name}"{order}').fetchall(), None
    except sqlite3.Error as e:
        return None, str(e)


def compare_databases(ours, ref, rtol, diffs, counts):
    ours_objects, ref_objects = objects(ours), objects(ref)
    if ours_objects != ref_objects:
        ours_by_name = {o[1]: o for o in ours_objects}
        ref_by_name = {o[1]: o for o in ref_objects}
        for name in sorted(set(ours_by_name) | set(ref_by_name)):
            a, b = ours_by_name.get(name), ref_by_name.get(name)
            if a != b:
                diffs.add(f"sqlite_master `{name}`:\n    ours: {a!r}\n    ref:  {b!r}")
    for kind, name, _, _ in ref_objects:
        if kind not in ("table", "view"):
            continue
        info_ours = ours.execute(f'PRAGMA table_info("{name}")').fetchall()
        info_ref = ref.execute(f'PRAGMA table_info("{name}")').fetchall()
        if info_ours != info_ref:
            diffs.add(f"columns of `{name}`:\n    ours: {info_ours}\n    ref:  {info_ref}")
            continue
        columns = [c[1] for c in info_ref]
        rows_ours, error_ours = rows_of(ours, kind, name)
        rows_ref, error_ref = rows_of(ref, kind, name)
        if error_ours or error_ref:
            if error_ours != error_ref:
                diffs.add(f"`{name}`: query fails differently: ours {error_ours!r}, ref {error_ref!r}")
            continue
        if len(rows_ours) != len(rows_ref):
            diffs.add(f"`{name}`: {len(rows_ours)} rows in ours, {len(rows_ref)} in ref")
            continue
        for i, (a, b) in enumerate(zip(rows_ours, rows_ref)):
            counts.rows += 1
            for column, x, y in zip(columns, a, b):
                counts.cells += 1
                if not same_cell(x, y, rtol, counts):
                    diffs.add(f"`{name}` row {i + 1} `{column}`: ours {x!r}, ref {y!r}")


def runs_by_group(conn):
    cursor = conn.execute(
        "SELECT experiments.name, plannerConfigs.name, runs.* FROM runs "
        "JOIN experiments ON experiments.id = runs.experimentid "
        "JOIN plannerConfigs ON plannerConfigs.id = runs.plannerid ORDER BY runs.id"
    )
    columns = [d[0] for d in cursor.description][2:]
    groups = OrderedDict()
    for row in cursor:
        groups.setdefault((row[0], row[1]), []).append(dict(zip(columns, row[2:])))
    return columns, groups


NULL_SPELLINGS = {"", "nan", "NaN", "inf", "+inf", "Infinity", "+Infinity"}


def same_as_csv(text, value, rtol):
    if value is None:
        return text in NULL_SPELLINGS
    if isinstance(value, str):
        return text == value
    if isinstance(value, int):
        if text in ("true", "false"):
            return value == (text == "true")
        try:
            return int(text) == value
        except ValueError:
            try:
                return float(text) == value
            except ValueError:
                return False
    try:
        x = float(text)
    except ValueError:
        return False
    return x == value or math.isclose(x, value, rel_tol=rtol, abs_tol=0.0)


def check_csv(path, conn, label, args, diffs):
    columns, groups = runs_by_group(conn)
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        csv_groups = OrderedDict()
        for row in reader:
            key = (args.experiment_prefix + row[args.experiment_column], row[args.planner_column])
            csv_groups.setdefault(key, []).append(row)
    mapping = OrderedDict(
        (c, c) for c in header if c in columns and c not in (args.experiment_column, args.planner_column)
    )
    for item in args.map:
        csv_column, _, db_column = item.partition("=")
        if csv_column not in header or db_column not in columns:
            diffs.add(f"{label}: --map {item}: no CSV column `{csv_column}` or runs column `{db_column}`")
            continue
        mapping[csv_column] = db_column
    if set(csv_groups) != set(groups):
        diffs.add(
            f"{label}: (experiment, planner) groups differ: only in CSV {sorted(set(csv_groups) - set(groups))}, "
            f"only in db {sorted(set(groups) - set(csv_groups))}"
        )
    matched = 0
    for key, csv_rows in csv_groups.items():
        db_rows = groups.get(key, [])
        if len(csv_rows) != len(db_rows):
            diffs.add(f"{label}: {key}: {len(csv_rows)} CSV rows, {len(db_rows)} runs")
            continue
        for i, (c, d) in enumerate(zip(csv_rows, db_rows)):
            matched += 1
            for csv_column, db_column in mapping.items():
                if not same_as_csv(c[csv_column], d[db_column], args.rtol):
                    diffs.add(
                        f"{label}: {key} run {i + 1} `{csv_column}`: CSV {c[csv_column]!r}, db {d[db_column]!r}"
                    )
    return matched, list(mapping.items())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("ours", help="database written by ompl_bench")
    parser.add_argument("reference", help="database OMPL's reader built from the logs")
    parser.add_argument("--csv", help="CSV with one row per run")
    parser.add_argument("--map", action="append", default=[], metavar="CSV_COLUMN=RUNS_COLUMN")
    parser.add_argument("--experiment-column", default="experiment")
    parser.add_argument("--planner-column", default="planner")
    parser.add_argument(
        "--experiment-prefix",
        default="",
        help="prepended to the CSV's experiment column to give experiments.name (e.g. `oscillator.`)",
    )
    parser.add_argument("--rtol", type=float, default=1e-12)
    args = parser.parse_args()

    ours = sqlite3.connect(f"file:{args.ours}?mode=ro", uri=True)
    ref = sqlite3.connect(f"file:{args.reference}?mode=ro", uri=True)
    failed = False

    diffs, counts = Differences(), Counts()
    compare_databases(ours, ref, args.rtol, diffs, counts)
    if diffs:
        diffs.report("databases")
        failed = True
    else:
        tables = [o[1] for o in objects(ref) if o[0] in ("table", "view")]
        print(
            f"databases agree: {len(tables)} tables and views ({', '.join(tables)}), "
            f"{counts.rows} rows, {counts.cells} cells; reals: {counts.reals_exact} identical, "
            f"{counts.reals_close} within rtol {args.rtol:g}"
        )

    if args.csv:
        for label, conn in (("ours", ours), ("reference", ref)):
            diffs = Differences()
            matched, mapping = check_csv(args.csv, conn, label, args, diffs)
            if diffs:
                diffs.report(f"CSV against {label}")
                failed = True
            else:
                print(
                    f"CSV agrees with {label}: {matched} runs, {len(mapping)} columns "
                    f"({', '.join(c if c == d else f'{c}={d}' for c, d in mapping)})"
                )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
