"""Wall time of one optimization in this process and on a Dask LocalCluster of 1 and 2 workers.

    .venv/bin/python scripts/bench-cluster.py [EVALUATIONS] [ROBOT] [MODEL]

Each run is the same run (seed 1, 3 runs per evaluation, no report), so each gives the same best
fitness, which the script checks. Prints one row per setting and the speed-up over 1 worker.
"""

import sys
import tempfile
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

import tfswalk
import tfswalk.distributed as td

if __name__ == "__main__":
    evals = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    robot = sys.argv[2] if len(sys.argv) > 2 else "robonova"
    model = sys.argv[3] if len(sys.argv) > 3 else "am"
    run = dict(robot=robot, model=model, evals=evals, runs=3, seed=1, report_trials=0)
    tmp = Path(tempfile.mkdtemp())
    rows = []
    t = time.perf_counter()
    best = tfswalk.optimize(**run, out=tmp / "local")["best_fitness"]
    rows.append(("in process (all cores)", time.perf_counter() - t, best))
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1",
                          dashboard_address=None) as c, Client(c) as client:
            client.wait_for_workers(workers)
            t = time.perf_counter()
            b = td.optimize(**run, out=tmp / f"dask{workers}", client=client)["best_fitness"]
            rows.append((f"Dask, {workers} local worker(s)", time.perf_counter() - t, b))
    one = rows[1][1]
    print(f"{robot} {model}, {evals} evaluations x 3 runs; machine: {len(__import__('os').sched_getaffinity(0))} cores")
    print(f"{'setting':28} {'seconds':>8} {'vs 1 worker':>12}  best fitness")
    for name, s, b in rows:
        print(f"{name:28} {s:8.1f} {one / s:11.2f}x  {b!r}")
    assert len({b for _, _, b in rows}) == 1, "the runs differ"
