#!/usr/bin/env python3
"""Markdown tables of the criterion benchmarks (`just bench`), written into the docs.

usage: scripts/bench_table.py [--criterion DIR] [--log BENCH_LOG] [--update] [--only NAME]

Reads criterion's results (DIR/**/new/benchmark.json and estimates.json; DIR defaults to
$CARGO_TARGET_DIR/criterion, else target/criterion) and prints three tables: the planners'
benchmarks, the references' and the README's summary. Every row names its integrator and
the time of its run (when criterion wrote its estimate), so a row left over from an older
run shows as such. With --log (the output of `cargo bench`, as `just bench-table` saves it)
the tables also carry the bench's own best-of-N wall and on-CPU timings and the load
average around the run. With --update the tables replace the regions between
`<!-- bench-table:NAME -->` and `<!-- /bench-table:NAME -->` in docs/src/performance.md,
crates/planners/BENCHMARKS.md and crates/reference/BENCHMARKS.md (NAME: planners,
reference, readme); otherwise they go to stdout. With --only NAME just that table is
printed or rewritten. Rows of a planners or reference table that the criterion directory no
longer holds (a group not re-run since the directory was cleaned, or run elsewhere) are kept
from the table being replaced, with the run time they carry, so one group can be re-run and
merged (`cargo bench -p planners --bench planner -- GROUP`, then
`scripts/bench_table.py --update --only planners`); the machine line and the bench's own
timings then stay those of the run that wrote them, and the groups re-run are named.
"""

import argparse
import datetime
import json
import os
import pathlib
import platform
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
INTEGRATORS = ("exact", "rk4", "dopri5")

# What each reference group runs on (their ids name no integrator).
REFERENCE_DISCRETISATION = {
    "qp": "exact ZOH (the QP's dynamics)",
    "pontryagin": "continuous time",
    "horizon": "exact ZOH",
}

# The README's summary: (criterion id, what it is). The ids are group/function[/value].
README_ROWS = [
    ("paper_1000_iterations/exact/kd-tree", "the paper's 1000-iteration plan, k-d tree"),
    ("paper_1000_iterations/exact/linear", "the same, linear scan (the paper's search)"),
    ("paper_1000_iterations/rk4/kd-tree", "the same, k-d tree"),
    ("paper_1000_iterations/dopri5/kd-tree", "the same, k-d tree (rtol 1e-8, atol 1e-10)"),
    ("grow_to_1e5_nodes/exact/kd-tree", "growing the tree to 10^5 nodes, k-d tree"),
    ("grow_to_1e5_nodes/dopri5/kd-tree", "the same"),
    ("paper_1e6_iterations/exact/kd-tree", "the paper's planner, 10^6 iterations, k-d tree"),
    ("anytime_100000_iterations/sst/exact", "SST, 10^5 iterations (BENCHMARKS.md settings)"),
    ("anytime_100000_iterations/ao-rrt/exact", "AO-RRT, 10^5 iterations"),
    ("expression_vs_builtin_1000_iterations/pendulum/built-in/rk4", "pendulum, 1000 iterations, built-in"),
    ("expression_vs_builtin_1000_iterations/pendulum/expression/rk4", "the same as an expression system"),
    ("qp/N=1000 exact box", "Clarabel QP, N = 1000, exact terminal"),
    ("qp/N=1000 ball box", "Clarabel QP, N = 1000, goal ball"),
    ("pontryagin/closed form T=1.8 exact", "Pontryagin closed form, T = 1.8, exact hit"),
    ("pontryagin/closed form T=1.8 ball", "Pontryagin closed form, T = 1.8, goal ball"),
    ("horizon/best horizon N<=1000 ball", "best horizon over N <= 1000"),
    ("scp/oscillator N=18 ball naive", "SCP, oscillator N = 18, naive start"),
    ("scp/pendulum N=40 ball naive", "SCP, pendulum swing-up N = 40, naive start"),
]


# The planners' criterion groups (crates/planners/benches/planner.rs); every other group is
# the reference crate's.
PLANNER_GROUPS = ("paper_", "grow_", "anytime_", "expression_", "obstacles_", "kinodynamic_")

# The kinodynamic group's seed-1 runs: "NAME: N iterations, M nodes, best J ...".
KINO_LINE = re.compile(r"^(?:\S+\.toml )?\S+: \d+ iterations, \d+ nodes, best J ")

ROW = re.compile(r"^\| `([^`]+)` \|")


def parse_rows(text):
    """id -> row line of the benchmark rows in `text`."""
    out = {}
    for line in text.splitlines():
        m = ROW.match(line)
        if m:
            out[m.group(1)] = line
    return out


def old_region(path, name):
    """The text of `path`'s bench-table:NAME region (empty if none)."""
    if not path.exists():
        return ""
    region = re.search(
        re.escape(f"<!-- bench-table:{name} -->") + r"(.*?)" + re.escape(f"<!-- /bench-table:{name} -->"),
        path.read_text(),
        re.S,
    )
    return region.group(1) if region else ""


def criterion_dir(arg):
    if arg:
        return pathlib.Path(arg)
    target = os.environ.get("CARGO_TARGET_DIR")
    return pathlib.Path(target) / "criterion" if target else ROOT / "target" / "criterion"


def load(dir_):
    """id -> benchmark (ids, median and its 95% interval in ns, elements, run time)."""
    out = {}
    for bench in sorted(dir_.glob("**/new/benchmark.json")):
        estimates = bench.with_name("estimates.json")
        if not estimates.exists():
            continue
        meta = json.loads(bench.read_text())
        est = json.loads(estimates.read_text())
        median = est["median"]
        throughput = meta.get("throughput") or {}
        parts = [meta["group_id"], meta.get("function_id"), meta.get("value_str")]
        id_ = "/".join(p for p in parts if p)
        out[id_] = {
            "group": meta["group_id"],
            "function": meta.get("function_id") or "",
            "value": meta.get("value_str") or "",
            "median_ns": median["point_estimate"],
            "low_ns": median["confidence_interval"]["lower_bound"],
            "high_ns": median["confidence_interval"]["upper_bound"],
            "elements": throughput.get("Elements"),
            "run": datetime.datetime.fromtimestamp(
                estimates.stat().st_mtime, datetime.timezone.utc
            ).strftime("%Y-%m-%d %H:%M"),
        }
    return out


def integrator(b):
    """The integrator a row names; planner ids name it in the function or the value."""
    for word in (b["function"], b["value"]):
        for name in INTEGRATORS:
            if word == name or word.startswith(name + " "):
                return name
    if b["group"] == "scp":
        return "rk4 (2 sub-steps)" if "pendulum" in b["function"] else "exact ZOH"
    return REFERENCE_DISCRETISATION.get(b["group"])


def fmt_time(ns):
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            v = ns / scale
            return f"{v:.3g} {unit}" if v < 100 else f"{v:.0f} {unit}"
    return f"{ns:.3g} ns"


def fmt_rate(b):
    if not b["elements"]:
        return ""
    return f"{b['elements'] / (b['median_ns'] * 1e-9):.2e}"


def machine(log_text):
    cpu = "unknown CPU"
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        rustc = subprocess.run(
            ["rustc", "--version"], capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        rustc = "rustc (unknown version)"
    text = f"{os.cpu_count()} cores (`nproc`), {cpu}, {platform.system()}, {rustc}, `bench` profile"
    command = re.search(r"^# command: (.*)$", log_text, re.M)
    if command:
        text += f"; run as `{command.group(1).strip()}`"
    loads = re.findall(r"^# load (before|after): (\S+ \S+ \S+)", log_text, re.M)
    if loads:
        text += "; load average " + ", ".join(f"{w} {l}" for w, l in loads)
    return text


def row_table(rows, bench, with_id, kept=None):
    kept = kept or {}
    head = "| benchmark | integrator | median | 95% CI of the median | it/s | run (UTC) |"
    if not with_id:
        head = "| what | integrator | median | it/s | run (UTC) |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for id_, label in rows:
        b = bench.get(id_)
        if b is None and id_ in kept:
            lines.append(kept[id_])
            continue
        if b is None:
            lines.append(f"| {label or id_} | | not run | | |" if not with_id else f"| `{id_}` | | not run | | | |")
            continue
        integ = integrator(b) or "?"
        if with_id:
            lines.append(
                f"| `{id_}` | {integ} | **{fmt_time(b['median_ns'])}** | "
                f"{fmt_time(b['low_ns'])} – {fmt_time(b['high_ns'])} | {fmt_rate(b)} | {b['run']} |"
            )
        else:
            lines.append(
                f"| {label} | {integ} | {fmt_time(b['median_ns'])} | {fmt_rate(b)} | {b['run']} |"
            )
    return lines


def hand_timed(log_text):
    """The bench's own best-of-N lines (wall and on-CPU), as printed."""
    keep = ("paper 1000 iterations,", "grow to ", "paper 1000000 iterations")
    return [
        l.strip()
        for l in log_text.splitlines()
        if l.strip().startswith(keep) or KINO_LINE.match(l.strip())
    ]


def expression_ratios(bench):
    """`system: ratio` of the expression_vs_builtin group's expression and built-in rows."""
    out = []
    group = "expression_vs_builtin_1000_iterations"
    for system in ("oscillator", "pendulum"):
        e = bench.get(f"{group}/{system}/expression/rk4")
        b = bench.get(f"{group}/{system}/built-in/rk4")
        if e and b:
            out.append(f"{system} {e['median_ns'] / b['median_ns']:.2f}")
    return out


def section(name, bench, log_text, previous=""):
    command = (
        "just bench-table   # scripts/bench.sh: cargo bench -p planners -p reference "
        "--bench planner --bench reference, then scripts/bench_table.py --update"
    )
    kept = {}
    if name != "readme" and previous:
        mine = lambda i: i.split("/", 1)[0].startswith(PLANNER_GROUPS) == (name == "planners")
        kept = {i: line for i, line in parse_rows(previous).items() if i not in bench and mine(i)}
    old_machine = re.search(r"^Machine: .*$", previous, re.M) if previous else None
    if kept and old_machine:
        groups = sorted({b["group"] for b in bench.values() if b["group"].startswith(PLANNER_GROUPS) == (name == "planners")})
        lines = ["```sh", command, "```", "", old_machine.group(0), "",
                 "Re-run since and merged into this table (rows keep their own run time): "
                 + ", ".join(f"`{g}`" for g in groups) + f", on {machine(log_text)}.", ""]
    else:
        lines = ["```sh", command, "```", "", f"Machine: {machine(log_text)}.", ""]
    if name == "readme":
        lines += row_table(README_ROWS, bench, with_id=False)
    else:
        fresh = [i for i, b in bench.items() if b["group"].startswith(PLANNER_GROUPS) == (name == "planners")]
        # The replaced table's order for its rows, the fresh ones after; grouped by group.
        order = [i for i in parse_rows(previous) if i in kept or i in fresh]
        order += [i for i in fresh if i not in order]
        ids = [(i, "") for i in sorted(order, key=lambda i: i.split("/", 1)[0])]
        lines += row_table(ids, bench, with_id=True, kept=kept)
    if name in ("planners", "readme"):
        ratios = expression_ratios(bench)
        old_ratios = re.search(r"^Expression system / built-in, .*$", previous, re.M) if previous else None
        if ratios:
            lines += ["", "Expression system / built-in, per 1000-iteration plan (criterion medians; "
                      "issue 12's target: at most 3): " + ", ".join(ratios) + "."]
        elif kept and old_ratios:
            lines += ["", old_ratios.group(0)]
    if name == "planners":
        timed = hand_timed(log_text)
        old_timed = re.search(r"\nThe bench's own best-of-N timings.*?```text\n.*?```", previous, re.S)
        if kept and old_machine and old_timed:
            # Merging: the replaced table's timings stay, and of the re-run only the lines of
            # the groups it re-ran (the kinodynamic group's; the others print theirs whatever
            # the filter, beside criterion rows that were not re-run).
            lines += ["", old_timed.group(0).strip("\n").replace("from the same run", "from the run of the machine line above")]
            mine = [l for l in timed if KINO_LINE.match(l)]
            if mine:
                lines += ["", "From the re-run named above:", "", "```text"] + mine + ["```"]
        elif timed:
            lines += ["", "The bench's own best-of-N timings (wall and on-CPU) from the same run:", "", "```text"]
            lines += timed + ["```"]
    return "\n".join(lines)


ANYTIME_LINE = re.compile(
    r"^(\S+), (\d+) iterations: (\d+) nodes, best J (\S+) \((\d+) steps\), (\d+) pruned$", re.M
)


def ten(n):
    """10^k for a power of ten, else the number."""
    k = len(str(n)) - 1
    return f"10^{k}" if n == 10**k else str(n)


def anytime_nodes(log_text):
    """The anytime planners' trees and best paths (seed 1) as the bench printed them."""
    rows = {}
    for name, iterations, nodes, cost, steps, pruned in ANYTIME_LINE.findall(log_text):
        rows.setdefault(name, {})[int(iterations)] = (int(nodes), cost, int(steps), int(pruned))
    if not rows:
        return None
    counts = sorted({i for r in rows.values() for i in r})
    head = "| planner | " + " | ".join(f"{ten(i)} it: nodes, J (steps), pruned" for i in counts) + " |"
    lines = [head, "|---|" + "---:|" * len(counts)]
    for name, r in rows.items():
        cells = []
        for i in counts:
            if i in r:
                nodes, cost, steps, pruned = r[i]
                cells.append(f"{nodes}, {cost} ({steps}), {pruned}")
            else:
                cells.append("")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


TARGETS = {
    "readme": ROOT / "docs/src/performance.md",
    "planners": ROOT / "crates/planners/BENCHMARKS.md",
    "reference": ROOT / "crates/reference/BENCHMARKS.md",
}


def update(path, name, body, begin=None, end=None):
    text = path.read_text()
    begin = begin or f"<!-- bench-table:{name} -->"
    end = end or f"<!-- /bench-table:{name} -->"
    pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.S)
    if not pattern.search(text):
        sys.exit(f"{path}: no `{begin}` ... `{end}` region to update")
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(pattern.sub(lambda _: f"{begin}\n{body}\n{end}", text))
    tmp.replace(path)
    print(f"updated {path.relative_to(ROOT)} ({name})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--criterion", help="criterion's output directory")
    ap.add_argument("--log", help="the output of `cargo bench` (for on-CPU figures and load)")
    ap.add_argument("--update", action="store_true", help="rewrite the marked doc regions")
    ap.add_argument("--only", choices=sorted(TARGETS), help="just this table")
    args = ap.parse_args()
    dir_ = criterion_dir(args.criterion)
    bench = load(dir_)
    if not bench:
        sys.exit(f"{dir_}: no criterion results (run `cargo bench -p planners -p reference`)")
    log_text = pathlib.Path(args.log).read_text(errors="replace") if args.log else ""
    for name, path in TARGETS.items():
        if args.only and name != args.only:
            continue
        body = section(name, bench, log_text, old_region(path, name))
        if args.update:
            update(path, name, body)
        else:
            print(f"## {name} ({path.relative_to(ROOT)})\n\n{body}\n")
    nodes = anytime_nodes(log_text) if args.only in (None, "planners") else None
    if nodes and args.update:
        update(TARGETS["planners"], "anytime nodes", nodes, "<!-- anytime-nodes -->", "<!-- /anytime-nodes -->")
    elif nodes:
        print(f"## anytime nodes\n\n{nodes}\n")


if __name__ == "__main__":
    main()
