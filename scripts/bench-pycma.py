"""The reference CMA-ES (pycma, `pip install cma==4.5.0`) on tfswalk's `optim bench` functions.

Same functions, dimension, start box and target as `tfswalk optim bench --algo cmaes`: x0 uniform
in [-5, 5]^D (Rastrigin [-5.12, 5.12]^D), sigma0 = 0.3 of the box width, bounds at the box,
evaluations until the best value is <= 1e-8. Prints the median over seeds 1..N and each seed's
count (the budget when never reached). Usage: python3 bench-pycma.py [SEEDS] [DIM]
"""
import sys
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import cma  # noqa: E402


def rotation(n):
    # Any fixed orthogonal matrix: CMA-ES is rotation invariant, so its choice does not matter.
    q, _ = np.linalg.qr(np.random.default_rng(n).standard_normal((n, n)))
    return q


def functions(n):
    scale = 10 ** (6 * np.arange(n) / max(n - 1, 1))
    r = rotation(n)
    return {
        "sphere": (lambda x: float(np.sum(x**2)), 5.0, False),
        "ellipsoid": (lambda x: float(np.sum(scale * x**2)), 5.0, False),
        "rosenbrock": (lambda x: float(np.sum(100 * (x[1:] - x[:-1] ** 2) ** 2 + (1 - x[:-1]) ** 2)), 5.0, False),
        "rotated-ellipsoid": (lambda x: float(np.sum(scale * (r @ x) ** 2)), 5.0, False),
        "rastrigin": (lambda x: float(10 * len(x) + np.sum(x**2 - 10 * np.cos(2 * np.pi * x))), 5.12, True),
    }


def evals_to_target(f, n, half, seed, budget, ipop):
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(-half, half, n)
    opts = {"bounds": [-half, half], "seed": seed, "verbose": -9, "ftarget": 1e-8,
            "maxfevals": budget, "tolflatfitness": 10}
    if ipop:
        res = cma.fmin(f, x0, 0.3 * 2 * half, opts, restarts=9, incpopsize=2)
        return res[3] if res[1] <= 1e-8 else budget
    es = cma.CMAEvolutionStrategy(x0, 0.3 * 2 * half, opts)
    es.optimize(f)
    return es.result.evaluations if es.result.fbest <= 1e-8 else budget


def main():
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    for name, (f, half, ipop) in functions(n).items():
        budget = 300_000 if ipop else 40_000
        counts = [evals_to_target(f, n, half, s, budget, ipop) for s in range(1, seeds + 1)]
        print(f"pycma {cma.__version__} {n}-D {name}{' (IPOP)' if ipop else ''}: median "
              f"{int(np.median(counts))} evaluations to 1e-8; per seed {counts}")


if __name__ == "__main__":
    main()
