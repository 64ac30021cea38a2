"""Type stubs of tfswalk._tfswalk, the compiled half of the package (PyO3)."""

from typing import Any, Callable, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str
COMMIT: str

Array = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike

class Robot:
    """A bundled robot (robonova, nao, t1, k1) or a robot description .toml, compiled by MuJoCo."""

    @staticmethod
    def load(name_or_toml: str) -> Robot:
        """Loads a bundled robot or a robot description; ValueError names what is wrong."""
    @property
    def name(self) -> str: ...
    @property
    def origin(self) -> str:
        """The bundled name or the description's path."""
    @property
    def dof(self) -> int: ...
    @property
    def mass(self) -> float:
        """Total mass (kg)."""
    @property
    def standing_height(self) -> float:
        """Torso height standing in the rest pose (m)."""
    @property
    def control_period(self) -> float:
        """Seconds between joint commands."""
    @property
    def joints(self) -> dict[str, str]:
        """Gait joint name → the model's joint name."""
    def bounds(self, model: str) -> Tuple[Array, Array]:
        """The robot's search space for `model` (sm, am, cm, xm) as (lower, upper)."""
    def optimizer_settings(self, algo: str) -> str:
        """JSON text of the settings `tfswalk optimize --algo ALGO` uses on this robot."""

class Gait:
    """A walk: a model, its parameters and how it is played (knee, heading hold, ramp)."""

    @staticmethod
    def load(preset_or_file: str) -> Gait: ...
    @staticmethod
    def from_json(text: str) -> Gait: ...
    @staticmethod
    def from_vector(model: str, x: Array, knee: Optional[str] = None) -> Gait: ...
    @property
    def model(self) -> str: ...
    @property
    def knee(self) -> str: ...
    @property
    def period(self) -> float:
        """The period T (s)."""
    @property
    def params(self) -> dict[str, float]: ...
    def to_vector(self, model: Optional[str] = None) -> Array: ...
    def targets(self, t: float) -> Array:
        """Joint targets (rad) at time t, in `joints()` order."""
    def sample(self, duration: float = 2.0, rate: float = 100.0) -> Tuple[Array, Array]:
        """(times (n,), targets (n, 12)) at `rate` Hz for `duration` s."""
    def to_json(self) -> str: ...
    def save(self, path: str) -> None: ...

class Evaluator:
    """Walks → eq. 9 fitness under a protocol, on every core, bit-identical to the CLI."""

    def __init__(
        self,
        robot: Robot | str,
        protocol: Optional[str] = None,
        *,
        runs: int = 3,
        threads: int = 0,
        randomize: bool = False,
        no_push: bool = False,
    ) -> None: ...
    @staticmethod
    def from_config(config_json: str, threads: int = 0) -> Evaluator:
        """The evaluator of a run config (JSON text of a run's config.json)."""
    def evaluate_batch(
        self,
        x: ArrayLike,
        model: Optional[str] = None,
        seed: int = 1,
        first_index: int = 0,
        *,
        knee: Optional[str] = None,
        statistics: bool = False,
    ) -> Any:
        """Fitness of each row of x (n, d); row i has noise index first_index + i. With
        statistics=True: (fitness, {x, y, time, fitness, punishment, fell}: (n, runs) arrays)."""
    def evaluate(self, gait: Gait | str, trials: int = 50, seed: int = 1) -> dict[str, Any]:
        """Table 11 statistics and per-trial arrays of `trials` trials (as `tfswalk evaluate`)."""
    @property
    def robot(self) -> Robot: ...
    @property
    def runs(self) -> int: ...
    @property
    def threads(self) -> int: ...
    @property
    def model(self) -> str: ...
    def bounds(self, model: Optional[str] = None) -> Tuple[Array, Array]: ...

class Optimizer:
    """PSO, GA or CMA-ES through ask/tell (higher fitness is better)."""

    def __init__(
        self,
        algo: str,
        lower: Array,
        upper: Array,
        seed: int = 1,
        settings: Optional[str] = None,
    ) -> None: ...
    @staticmethod
    def for_robot(
        robot: Robot | str,
        model: str,
        algo: str = "pso",
        seed: int = 1,
        settings: Optional[str] = None,
    ) -> Optimizer: ...
    def ask(self) -> Array:
        """The next candidates, shape (n, d)."""
    def tell(self, x: ArrayLike, fitness: Array) -> None: ...
    @property
    def best(self) -> Optional[Tuple[Array, float]]: ...
    @property
    def termination(self) -> Optional[str]: ...
    @property
    def algo(self) -> str: ...
    @property
    def bounds(self) -> Tuple[Array, Array]: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> Optimizer: ...

def models() -> list[str]: ...
def model_params(model: str) -> list[str]: ...
def presets() -> list[str]: ...
def joints() -> list[str]: ...
def bundled_robots() -> list[str]: ...
def optimize(
    config_json: str,
    resume: bool = False,
    evaluate: Optional[Callable[[Array, int], Sequence[float]]] = None,
    on_generation: Optional[Callable[[int, int, float], None]] = None,
) -> str: ...
def worker_config(config_json: str) -> str: ...
def replay(config_json: str, out: str, width: int = 640, height: int = 480) -> str: ...
def course(config_json: str) -> str: ...
