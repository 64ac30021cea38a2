"""A tfswalk optimization whose generations are evaluated on a Dask cluster.

    python examples/python/dask_local.py [WORKERS] [EVALUATIONS] [OUT]

Starts a LocalCluster (WORKERS worker processes on this machine, bound to 127.0.0.1) and runs the
Robonova-I's AM walk with the paper's PSO through tfswalk.distributed.optimize; the run directory
is exactly the one `tfswalk optimize` writes. For several machines, connect a Client to your
scheduler instead (docs/cluster.md).
"""

import sys

from dask.distributed import Client, LocalCluster

import tfswalk.distributed

if __name__ == "__main__":
    workers = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    budget = int(sys.argv[2]) if len(sys.argv) > 2 else 300
    out = sys.argv[3] if len(sys.argv) > 3 else "runs/dask-robonova-am"
    with LocalCluster(
        n_workers=workers, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster, Client(cluster) as client:
        o = tfswalk.distributed.optimize(
            robot="robonova",
            model="am",
            evals=budget,
            out=out,
            report_trials=0,
            client=client,
            on_generation=lambda g, n, best: print(f"generation {g:3d}  {n:5d} evaluations  best {best:.3f}"),
        )
    print(f"best fitness {o['best_fitness']:.3f}; best walk in {o['best_gait_file']}")
