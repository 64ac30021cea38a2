"""Walks: the walking models (SM ⊂ AM ⊂ CM ⊂ XM), presets, gait files and joint targets.

>>> from tfswalk import gait
>>> g = gait.load("paper:robonova-am-pso")
>>> t, q = gait.sample(g, duration=2.0, rate=100.0)   # q: (201, 12), columns gait.joints()
"""

from __future__ import annotations

from typing import Any

from ._tfswalk import Gait, joints, model_params, models, presets

__all__ = ["Gait", "joints", "load", "model_params", "models", "presets", "sample", "from_vector"]


def load(preset_or_file: str) -> Gait:
    """A preset (``paper:…``, ``learned:…``) or a gait file (.json)."""
    return Gait.load(str(preset_or_file))


def from_vector(model: str, x: Any, knee: str | None = None) -> Gait:
    """The walk of ``model`` at search point ``x`` (``model_params(model)`` order)."""
    import numpy as np

    return Gait.from_vector(model, np.ascontiguousarray(x, dtype=float), knee)


def sample(gait: Gait | str, duration: float = 2.0, rate: float = 100.0):
    """The joint targets of ``gait`` (a Gait, preset or file) at ``rate`` Hz for ``duration`` s:
    ``(t, q)`` numpy arrays of shapes (n,) and (n, 12), columns in :func:`joints` order (rad)."""
    if not isinstance(gait, Gait):
        gait = load(gait)
    return gait.sample(duration, rate)
