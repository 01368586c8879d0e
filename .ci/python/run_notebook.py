"""Execute a notebook with nbclient (the kernel is this interpreter's ipykernel), failing on
the first cell that raises; refuse a notebook committed with outputs (git keeps it stripped).

    python run_notebook.py NOTEBOOK [EXECUTED_COPY]
"""

import sys
import time

import nbformat
from nbclient import NotebookClient

path = sys.argv[1]
nb = nbformat.read(path, as_version=4)
stale = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and (c.outputs or c.execution_count)]
if stale:
    sys.exit(f"{path}: cells {stale} carry outputs; strip them before committing")
started = time.time()
NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": "."}}).execute()
print(f"executed {path}: {len(nb.cells)} cells in {time.time() - started:.1f} s")
if len(sys.argv) > 2:
    nbformat.write(nb, sys.argv[2])
