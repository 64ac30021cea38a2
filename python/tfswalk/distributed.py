"""Optimization spread over a Dask cluster (``dask.distributed``).

Each generation's candidates are split into chunks, one task per chunk; a worker evaluates its
chunk with the Rust evaluator on all its cores (the GIL released). Candidate i of a generation
draws its noise from index ``first_index + i`` whichever worker runs it, so a run on a cluster
gives the same results, bit for bit, as the same run in one process; its directory, checkpoints
and resume are those of :func:`tfswalk.optimize`. A task whose worker dies is run again elsewhere
by Dask's scheduler, which changes nothing in the result.

Start a cluster on one machine (``LocalCluster``) or several (``dask scheduler`` on one, ``dask
worker tcp://HOST:8786 --nthreads 1`` on each of the others; on Slurm, ``dask_jobqueue.SLURMCluster``)
and pass a client::

    from dask.distributed import Client
    import tfswalk.distributed
    client = Client("tcp://HOST:8786")
    tfswalk.distributed.optimize(robot="nao", model="cm", algo="cmaes", evals=1500,
                                 out="runs/nao-cm", client=client)

Workers need the ``tfswalk`` package, and the files a run names (robot descriptions, protocol
and search-space files) at the same absolute paths (a shared filesystem); bundled robots need
nothing. Start workers with ``--nthreads 1``: each task already uses every core of its machine.

The command line uses the same machinery: ``tfswalk optimize ... --dask tcp://HOST:PORT`` runs
``python3 -m tfswalk.distributed --scheduler tcp://HOST:PORT`` (``TFSWALK_PYTHON`` names another
interpreter) and hands it each batch as a JSON line.
"""

from __future__ import annotations

import json
import os
import sys
from typing import Any, Callable, Mapping

import numpy as np

from . import _tfswalk
from . import run_config
from . import optimize as _optimize

__all__ = ["optimize", "batch_evaluator", "evaluate_chunk", "rcss_evaluate"]

# The evaluators a worker process has built, with their run's seed, by their config's JSON text.
_EVALUATORS: dict[str, Any] = {}


def evaluate_chunk(config_json: str, x: np.ndarray, first_index: int) -> np.ndarray:
    """A worker's task: the fitness of the rows of ``x`` under the run config ``config_json``
    (as :func:`tfswalk._tfswalk.worker_config` gives it), row i with noise index
    ``first_index + i``. The evaluator is built once per worker process and config."""
    cached = _EVALUATORS.get(config_json)
    if cached is None:
        cached = (_tfswalk.Evaluator.from_config(config_json, 0), json.loads(config_json)["seed"])
        _EVALUATORS[config_json] = cached
    ev, seed = cached
    return ev.evaluate_batch(np.ascontiguousarray(x, dtype=float), None, seed, first_index)


def _workers(client) -> int:
    return max(1, len(client.scheduler_info().get("workers", {})))


def batch_evaluator(
    client, config: Mapping[str, Any], chunks: int | None = None
) -> Callable[[np.ndarray, int], np.ndarray]:
    """``evaluate(x, first_index) -> fitness`` for :func:`tfswalk.optimize`: each batch split
    into ``chunks`` tasks (default: one per worker connected at the time) on ``client``."""
    task_config = _tfswalk.worker_config(json.dumps(dict(config)))

    def evaluate(x: np.ndarray, first_index: int) -> np.ndarray:
        n = len(x)
        k = max(1, min(n, chunks or _workers(client)))
        edges = np.linspace(0, n, k + 1).round().astype(int)
        futures = [
            client.submit(evaluate_chunk, task_config, x[a:b], int(first_index + a), pure=False)
            for a, b in zip(edges[:-1], edges[1:])
            if b > a
        ]
        return np.concatenate(client.gather(futures))

    return evaluate


def optimize(
    config: str | os.PathLike | Mapping[str, Any] | None = None,
    *,
    client,
    resume: bool = False,
    chunks: int | None = None,
    on_generation: Callable[[int, int, float], None] | None = None,
    **fields: Any,
) -> dict:
    """:func:`tfswalk.optimize` with each generation evaluated on the Dask cluster of
    ``client`` (a ``dask.distributed.Client``), ``chunks`` tasks per generation (default: one per
    worker). Same arguments, same run directory, same result bit for bit."""
    c = run_config(config, **fields)
    return _optimize(
        c,
        resume=resume,
        evaluate=batch_evaluator(client, c, chunks),
        on_generation=on_generation,
    )


def _league_trials(program: str, robot: str, gait_json: str, args: list[str]) -> dict:
    """A worker's task of :func:`rcss_evaluate`: one walk's trials in the worker's own league
    server (``tfswalk rcss evaluate`` starts one on free loopback ports and stops it)."""
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "gait.json")
        with open(path, "w") as f:
            f.write(gait_json)
        p = subprocess.run(
            [program, "rcss", "evaluate", "--robot", robot, "--gait", path, *args, "--json"],
            capture_output=True,
            text=True,
        )
    if p.returncode != 0:
        raise RuntimeError(f"tfswalk rcss evaluate: {p.stderr.strip().splitlines()[-1:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def rcss_evaluate(
    gaits,
    *,
    client,
    robot: str = "t1",
    trials: int = 20,
    seed: int = 1,
    loop: str | None = None,
    program: str | None = None,
) -> list[dict]:
    """Each walk of ``gaits`` (presets, gait files or :class:`tfswalk.Gait`) evaluated inside
    the RoboCup 3D league's server, one task per walk: each worker runs ``tfswalk rcss evaluate``,
    which starts its own ``rcssservermj``, so a population's walks are played in parallel across
    the workers. ``trials``, ``seed`` and ``loop`` ("sequential" or "parallel") are the command's
    flags; ``program`` is the ``tfswalk`` binary on the workers (default: ``TFSWALK_BIN``, else
    ``tfswalk`` on the PATH). Returns each walk's JSON summary, in order."""
    import shutil

    from . import Gait

    program = program or os.environ.get("TFSWALK_BIN") or shutil.which("tfswalk")
    if not program:
        raise ValueError("program: no tfswalk binary (set TFSWALK_BIN or put tfswalk on the PATH)")
    if isinstance(gaits, (str, Gait)):
        gaits = [gaits]
    texts = [(g if isinstance(g, Gait) else Gait.load(os.fspath(g))).to_json() for g in gaits]
    args = ["--trials", str(trials), "--seed", str(seed)]
    if loop is not None:
        args += ["--loop", loop]
    futures = [client.submit(_league_trials, program, robot, t, args, pure=False) for t in texts]
    return client.gather(futures)


def _serve(address: str, chunks: int | None, timeout: float) -> int:
    """The bridge of ``tfswalk optimize --dask``: JSON lines on stdin/stdout (the Rust side's
    ``study::remote``): a ready line, then one answer per task."""
    out = sys.stdout
    sys.stdout = sys.stderr  # only protocol lines on the real stdout

    def say(obj: dict) -> None:
        out.write(json.dumps(obj) + "\n")
        out.flush()

    try:
        import dask
        from dask.distributed import Client

        dask.config.set({"distributed.comm.timeouts.connect": f"{timeout}s"})
        client = Client(address, timeout=timeout)
    except Exception as e:  # noqa: BLE001 - reported to the command line
        say({"error": f"cannot connect to a Dask scheduler at {address}: {e}"})
        return 1
    say({"ready": {"scheduler": address, "workers": _workers(client)}})
    evaluators: dict[str, Callable] = {}
    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            task = json.loads(line)
            key = json.dumps(task["config"], sort_keys=True)
            ev = evaluators.get(key)
            if ev is None:
                ev = evaluators[key] = batch_evaluator(client, task["config"], chunks)
            f = ev(np.array(task["batch"], dtype=float), int(task["first"]))
            say({"fitness": [float(v) for v in f]})
        except Exception as e:  # noqa: BLE001 - reported to the command line
            say({"error": f"{type(e).__name__}: {e}"})
    client.close()
    return 0


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(
        prog="python -m tfswalk.distributed",
        description="Evaluate tfswalk batches read as JSON lines on a Dask cluster "
        "(what `tfswalk optimize --dask ADDRESS` runs).",
    )
    p.add_argument("--scheduler", required=True, help="the scheduler's address, tcp://HOST:PORT")
    p.add_argument("--chunks", type=int, default=None, help="tasks per batch (default: one per worker)")
    p.add_argument("--timeout", type=float, default=10.0, help="seconds to wait for the scheduler")
    a = p.parse_args(argv)
    return _serve(a.scheduler, a.chunks, a.timeout)


if __name__ == "__main__":
    sys.exit(main())
