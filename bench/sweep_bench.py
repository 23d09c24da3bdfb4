"""make bench, part 6: ``anadyn sweep`` throughput — 10⁶ states of PUMA 560 (τ only) on a local
Dask cluster of 2 worker processes, written as 10 Parquet partitions into a temporary folder.

The cluster is started once; the sweep runs ``REPEATS`` times on it.  Reported per run: the
workers' loading of the compiled library (``load_s``; the first run's includes each worker's
first import), the sweep itself (``wall_s``, submitting the partitions to the last file
written) and rows/s; then one partition of 10⁵ rows computed in this process (no cluster), the
figure a core reaches without scheduling and transfer.  ``--json FILE`` keeps the numbers.
"""
from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
import warnings
from pathlib import Path

SAMPLES = 1_000_000
WORKERS = 2
REPEATS = 3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", metavar="FILE", help="write the numbers as JSON")
    a = ap.parse_args()
    warnings.simplefilter("ignore")
    import anadyn
    from anadyn.numeric import sweep as sw
    from anadyn.store import model_key

    model = anadyn.load("puma560")
    anadyn.compile(model)                               # the workers only load it
    runs = []
    with tempfile.TemporaryDirectory() as tmp, sw.cluster(workers=WORKERS) as client:
        for i in range(REPEATS):
            r = sw.sweep(model, SAMPLES, os.path.join(tmp, "sweep"), client=client)
            runs.append({"load_s": r.load_s, "wall_s": r.wall_s, "rows_per_s": r.rows_per_s,
                         "partitions": r.partitions, "workers_used": len(r.workers_used)})
            print(f"run {i + 1}: {r.rows} rows, {r.partitions} partitions on "
                  f"{len(r.workers_used)} of {r.workers} workers: load {r.load_s:.2f} s, "
                  f"sweep {r.wall_s:.2f} s, {r.rows_per_s:.3g} rows/s")
    args = (model_key(model), sw.model_bytes(model), (), 0, 0, 100_000, sw.state_box(model),
            (), True)
    sw.state_partition(*args)
    t = time.perf_counter()
    sw.state_partition(*args)
    one = time.perf_counter() - t
    print(f"one partition of 10^5 rows in this process: {one:.3f} s ({1e5 / one:.3g} rows/s)")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    print(f"load average {load:.2f} on {os.cpu_count()} CPUs" if load is not None else "")
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        with open(a.json, "w") as f:
            json.dump({"robot": "puma560", "samples": SAMPLES, "workers": WORKERS, "runs": runs,
                       "one_partition_s": one, "load_average": load}, f, indent=1)


if __name__ == "__main__":
    main()
