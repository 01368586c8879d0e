#!/usr/bin/env python3
"""Two report folders of one sweep are the same, timings aside.

    same_report.py WHOLE MERGED

The checks of tests/sweep_shards.rs, for a merge that ran elsewhere (a Slurm job): the same
file names; trials.csv and anytime.csv equal without their wall-time columns; summary.json
equal without timing keys; report.md equal without the last cell of timing rows; the .db
equal table by table without its time, date and total-time columns; the .log files equal
without their date, collection time and `time` fields; every other file byte for byte, but
the wall-time figures (anytime_time_*.svg, first_solution_time_*.svg). Exits 1 naming the first files that differ.
"""

import csv
import json
import os
import sqlite3
import sys


def csv_without(path, drop):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    keep = [i for i, c in enumerate(rows[0]) if c not in drop]
    return [[r[i] for i in keep] for r in rows]


def json_without_timings(path):
    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if k not in ("timings", "plan_seconds", "solve_seconds", "seconds")}
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v

    with open(path, encoding="utf-8") as f:
        return strip(json.load(f))


def markdown_without_timings(path):
    out = []
    with open(path, encoding="utf-8") as f:
        for line in f.read().splitlines():
            if line.endswith(" s |") or line.endswith(" ms |"):
                line = line[: max(line[:-2].rfind(" | "), 0)]
            out.append(line)
    return out


def log_without_timings(path):
    out, props, pending, time_at = [], [], 0, None
    with open(path, encoding="utf-8") as f:
        for line in f.read().splitlines():
            if line.startswith("Starting at") or line.endswith("seconds spent to collect the data"):
                continue
            if pending:
                props.append(line)
                pending -= 1
                if not pending:
                    time_at = props.index("time REAL") if "time REAL" in props else None
                out.append(line)
                continue
            if line.endswith(" properties for each run"):
                props, pending = [], int(line.split()[0])
                out.append(line)
                continue

            def drop(fields):
                return "|".join(x for i, x in enumerate(fields) if i != time_at)

            if line.endswith("; "):
                out.append(drop(line.split("; ")))
            elif line.endswith(",;"):
                out.append(";".join(drop(r.split(",")) for r in line.split(";") if r))
            else:
                out.append(line)
    return out


def db_without_timings(path):
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    out = {}
    for table in ("experiments", "plannerConfigs", "enums", "runs", "progress"):
        cur = conn.execute(f"SELECT * FROM {table}")
        names = [d[0] for d in cur.description]
        keep = [i for i, n in enumerate(names) if n not in ("totaltime", "date", "time")]
        out[table] = [[names[i] for i in keep]] + [[repr(r[i]) for i in keep] for r in cur]
    return out


def same(name, a, b):
    if name == "trials.csv":
        return csv_without(a, {"plan_seconds"}) == csv_without(b, {"plan_seconds"})
    if name == "anytime.csv":
        return csv_without(a, {"seconds"}) == csv_without(b, {"seconds"})
    if name == "summary.json":
        return json_without_timings(a) == json_without_timings(b)
    if name == "report.md":
        return markdown_without_timings(a) == markdown_without_timings(b)
    if name.endswith(".log"):
        return log_without_timings(a) == log_without_timings(b)
    if name.endswith(".db"):
        return db_without_timings(a) == db_without_timings(b)
    with open(a, "rb") as f, open(b, "rb") as g:
        return f.read() == g.read()


def main():
    whole, merged = sys.argv[1:3]
    names = sorted(os.listdir(whole))
    if names != sorted(os.listdir(merged)):
        print(f"file lists differ:\n  {whole}: {names}\n  {merged}: {sorted(os.listdir(merged))}")
        return 1
    differing, compared = [], 0
    for name in names:
        if name.startswith(("anytime_time_", "first_solution_time_")):
            continue
        compared += 1
        if not same(name, os.path.join(whole, name), os.path.join(merged, name)):
            differing.append(name)
    if differing:
        print(f"{len(differing)} file(s) differ: {', '.join(differing)}")
        return 1
    print(f"same report: {compared} files agree (timings aside), {len(names) - compared} wall-time figure(s) skipped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
