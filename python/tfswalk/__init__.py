"""tfswalk: fast, stable, model-free humanoid walks from Python.

Each joint of a humanoid follows a truncated Fourier series with a handful of constants (the
walking models SM, AM, CM and XM of Máximo, Colombini & Ribeiro, 2017); black-box optimizers (the
paper's PSO and GA, and CMA-ES) tune them in MuJoCo simulation. This package is the Rust workspace's
library behind Python classes and functions:

* :class:`Robot` — a bundled robot (``robonova``, ``nao``, ``t1``, ``k1``) or your own description.
* :mod:`tfswalk.gait` — the walking models, presets, gait files and the targets a walk commands.
* :class:`Evaluator` — ``evaluate_batch(X, model, seed, first_index)``: a numpy batch of search
  points to fitness values on every core, the GIL released, bit-identical to ``tfswalk optimize``.
* :class:`Optimizer` — PSO, GA and CMA-ES through ask/tell.
* :func:`optimize` — a whole run as ``tfswalk optimize`` makes it: its directory, checkpoints,
  resume and report.
* :func:`replay` — a walk filmed as a 3D HTML page or a video.
* :func:`course` — a course (commands, waypoints, random commands) played by a commanded walk.
* :mod:`tfswalk.distributed` — a run whose batches are evaluated on a Dask cluster.

Errors are ``ValueError`` with the command line's message (naming the field, value and range).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from . import _tfswalk
from ._tfswalk import Evaluator, Gait, Optimizer, Robot, __version__, bundled_robots
from . import gait

__all__ = [
    "Evaluator",
    "Gait",
    "Optimizer",
    "Robot",
    "bundled_robots",
    "gait",
    "optimize",
    "run_config",
    "replay",
    "course",
    "__version__",
]


def _load_config(config: str | os.PathLike | Mapping[str, Any] | None) -> dict:
    if config is None:
        return {}
    if isinstance(config, Mapping):
        return dict(config)
    path = Path(config)
    text = path.read_text()
    if path.suffix == ".json":
        return json.loads(text)
    import tomllib

    return tomllib.loads(text)


def run_config(
    config: str | os.PathLike | Mapping[str, Any] | None = None,
    *,
    model: str | None = None,
    algo: str | None = None,
    knee: str | None = None,
    **fields: Any,
) -> dict:
    """The run config (a dict, as a run's ``config.json`` holds it) that :func:`optimize` runs.

    ``config`` is a dict or a config file (TOML or JSON, a run directory's ``config.json`` among
    them); ``fields`` override its top-level fields (``robot``, ``evals``, ``runs``, ``seed``,
    ``out``, ``protocol``, ``report_trials``, ``threads``, ...). ``model``, ``algo`` and ``knee``
    are shortcuts for ``walk.model``, ``optimizer.algo`` and ``walk.knee``. When the optimizer's
    settings are not given, they are the ones ``tfswalk optimize --algo`` uses on the robot (the
    paper's Table 8 PSO on the Nao), so the same flags give the same run as the command line.
    """
    c = _load_config(config)
    c.update({k: (os.fspath(v) if isinstance(v, os.PathLike) else v) for k, v in fields.items()})
    if model is not None or knee is not None:
        walk = dict(c.get("walk") or {"model": "am"})
        if model is not None:
            walk["model"] = model
        if knee is not None:
            walk["knee"] = knee
        c["walk"] = walk
    opt = dict(c.get("optimizer") or {})
    if algo is not None:
        if opt.get("algo", algo) != algo:
            opt = {}
        opt["algo"] = algo
    if set(opt) <= {"algo"}:
        robot = Robot.load(c.get("robot", "robonova"))
        opt = json.loads(robot.optimizer_settings(opt.get("algo", "pso")))
    c["optimizer"] = opt
    return c


def optimize(
    config: str | os.PathLike | Mapping[str, Any] | None = None,
    *,
    resume: bool = False,
    evaluate: Callable[[Any, int], Sequence[float]] | None = None,
    on_generation: Callable[[int, int, float], None] | None = None,
    **fields: Any,
) -> dict:
    """Runs an optimization as ``tfswalk optimize`` does and returns its outcome.

    The run's config is :func:`run_config` of ``config`` and ``fields`` (for example
    ``optimize(robot="nao", model="cm", algo="cmaes", evals=600, out="runs/nao-cm")``). It writes
    the run directory (``config.json``, ``checkpoint.json`` after every generation,
    ``history.csv``, ``best_gait.json``, ``summary.json`` and, with ``report_trials`` > 0, the
    report); ``resume=True`` continues an interrupted run bit for bit. Ctrl-C stops it after the
    generation in flight (checkpoint kept) and raises ``KeyboardInterrupt``.

    ``evaluate(x, first_index) -> fitness`` evaluates each batch (an (n, d) array whose row i has
    noise index ``first_index + i``) instead of this process; it must return what this process
    would (:mod:`tfswalk.distributed` builds one for a Dask cluster). ``on_generation(generation,
    evaluations, best_fitness)`` is called after each generation.

    Returns a dict: ``dir``, ``best_fitness``, ``evaluations``, ``generations``,
    ``best_gait_file``, ``seconds``, ``reason``, ``interrupted``, ``selected_gait_file`` and, with
    a report, ``report``.
    """
    c = run_config(config, **fields)
    return json.loads(_tfswalk.optimize(json.dumps(c), resume, evaluate, on_generation))


def replay(
    gaits: str | Sequence[str],
    out: str | os.PathLike,
    *,
    robot: str = "robonova",
    width: int = 640,
    height: int = 480,
    **fields: Any,
) -> dict:
    """Films walks in one trial each and writes ``out``: a self-contained 3D HTML page, or a
    ``.gif``/``.mp4`` video (``width`` × ``height`` per walk), as ``tfswalk replay`` does.

    ``gaits`` are presets or gait files (one lane each); ``fields`` are the replay's settings:
    ``seed``, ``trial``, ``seconds``, ``fps``, ``protocol``, ``scale``, ``period``, ``ramp_steps``,
    ``knee``, ``allow_out_of_bounds``, ``lane_spacing``. Returns a summary dict (the file, each
    lane's outcome, warnings).
    """
    if isinstance(gaits, (str, os.PathLike)):
        gaits = [gaits]
    c = {"robot": robot, "gaits": [os.fspath(g) for g in gaits], **fields}
    return json.loads(_tfswalk.replay(json.dumps(c), os.fspath(out), width, height))


def course(
    course: str | os.PathLike,
    *,
    robot: str = "robonova",
    walk: str = "omni:nao",
    trials: int = 1,
    seed: int = 1,
    **fields: Any,
) -> dict:
    """Plays a course file with a commanded (omni) walk, as ``tfswalk course`` does: ``walk`` is
    a preset (``omni:nao``) or an omni walk file (``tfswalk omni learn``); ``fields`` are
    ``threads`` and ``protocol`` (``{"file": ..., "randomize": ..., "no_push": ...}``).

    Returns a dict: ``robot``, ``summary`` (trials, completed, falls, time_mean, path_rms_mean,
    heading_rms_mean, per-step achieved velocity and tracking error) and ``trials`` (each with
    its steps and its path, (x, y, heading) in the start frame, one per control period).
    """
    c = {"robot": robot, "walk": walk, "course": os.fspath(course), "trials": trials,
         "seed": seed, **fields}
    return json.loads(_tfswalk.course(json.dumps(c)))
