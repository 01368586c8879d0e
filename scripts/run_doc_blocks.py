#!/usr/bin/env python3
"""Run the book's runnable shell blocks against a release binary; fail when one fails.

usage: scripts/run_doc_blocks.py --bin PATH [--timeout SECONDS] [--list] [FILE_OR_DIR ...]

A block is runnable when its fence's info string is `sh runnable` (or `bash runnable`):

    ```sh runnable
    rrt-control reference oscillator --horizon 1.8
    ```

Each block runs on its own with `bash -euo pipefail`, in a fresh scratch directory where
`problems/`, `examples/` and `crates/` are symlinks into the repository, `rrt-control` on PATH
is the binary given by --bin, and `$REPO` is the repository root. So a block may write
`reports/...` without touching the committed reports. Blocks are found in the Markdown files
given (default: docs/src, not following the reports symlink, and README.md). Every block
runs even after a failure; the exit status is 1 when any failed, and each failure is printed
with its file, line, output and exit status.
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})(.*)$")


def runnable_blocks(path):
    """(line number of the fence, code) for every runnable block of a Markdown file."""
    blocks, lines = [], path.read_text(encoding="utf-8").split("\n")
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, info = m.group(2), m.group(3).strip().split()
        start, body = i + 1, []
        i += 1
        while i < len(lines) and not lines[i].strip().startswith(fence):
            body.append(lines[i])
            i += 1
        i += 1  # the closing fence
        if len(info) >= 2 and info[0] in ("sh", "bash") and "runnable" in info[1:]:
            blocks.append((start, "\n".join(body) + "\n"))
    return blocks


def markdown_files(args):
    targets = [Path(a) for a in args] or [ROOT / "docs" / "src", ROOT / "README.md"]
    for t in targets:
        if t.is_dir():
            for dirpath, dirnames, filenames in os.walk(t):  # symlinked dirs are not followed
                dirnames.sort()
                for f in sorted(filenames):
                    if f.endswith(".md"):
                        yield Path(dirpath) / f
        elif t.is_file():
            yield t
        else:
            sys.exit(f"run_doc_blocks: no such file or directory: {t}")


def scratch(binary):
    d = Path(tempfile.mkdtemp(prefix="rrt-control-doc-block."))
    for name in ("problems", "examples", "crates"):
        (d / name).symlink_to(ROOT / name)
    (d / ".bin").mkdir()
    (d / ".bin" / "rrt-control").symlink_to(binary)
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", help="the rrt-control binary (release build)")
    ap.add_argument("--timeout", type=float, default=300, help="seconds per block (default 300)")
    ap.add_argument("--list", action="store_true", help="list the blocks, run nothing")
    ap.add_argument("paths", nargs="*", help="Markdown files or folders")
    args = ap.parse_args()

    blocks = [(f, line, code) for f in markdown_files(args.paths) for line, code in runnable_blocks(f)]
    if args.list:
        for f, line, code in blocks:
            print(f"{f.relative_to(ROOT) if f.is_relative_to(ROOT) else f}:{line}: {code.strip().splitlines()[0] if code.strip() else ''}")
        print(f"{len(blocks)} runnable blocks")
        return 0
    if not args.bin:
        ap.error("--bin is required unless --list")
    binary = Path(args.bin).resolve()
    if not os.access(binary, os.X_OK):
        sys.exit(f"run_doc_blocks: --bin {args.bin}: not an executable file")
    if not blocks:
        sys.exit("run_doc_blocks: no runnable blocks found (a ```sh runnable fence)")

    failures, t0 = [], time.monotonic()
    for f, line, code in blocks:
        where = f"{f.relative_to(ROOT) if f.is_relative_to(ROOT) else f}:{line}"
        d = scratch(binary)
        env = dict(os.environ, PATH=f"{d / '.bin'}{os.pathsep}{os.environ.get('PATH', '')}", REPO=str(ROOT))
        start = time.monotonic()
        try:
            r = subprocess.run(["bash", "-euo", "pipefail", "-c", code], cwd=d, env=env,
                               capture_output=True, text=True, timeout=args.timeout)
            status = r.returncode
            out, err = r.stdout, r.stderr
        except subprocess.TimeoutExpired as e:
            status = f"timeout after {args.timeout:.0f} s"
            out = (e.stdout or b"").decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
            err = (e.stderr or b"").decode(errors="replace") if isinstance(e.stderr, bytes) else (e.stderr or "")
        secs = time.monotonic() - start
        subprocess.run(["rm", "-rf", str(d)], check=False)
        ok = status == 0
        print(f"{'ok  ' if ok else 'FAIL'} {where} ({secs:.1f} s)", flush=True)
        if not ok:
            failures.append(where)
            print(f"---- {where}: exit status {status}\n---- the block:\n{code}---- stdout:\n{out}---- stderr:\n{err}----", flush=True)
    print(f"{len(blocks) - len(failures)} of {len(blocks)} runnable blocks passed ({time.monotonic() - t0:.1f} s)")
    if failures:
        print("failed: " + ", ".join(failures))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
