"""Optuna's ask/tell API driving tfswalk's batch evaluator on the Robonova-I's AM walk.

    python examples/python/optuna_robonova.py [EVALUATIONS] [BATCH]

Optuna (pip install optuna) asks BATCH trials at a time (its default TPE sampler, seeded); tfswalk
evaluates the batch on every core; each trial is told its fitness (maximized).
"""

import sys

import numpy as np
import optuna

import tfswalk

budget = int(sys.argv[1]) if len(sys.argv) > 1 else 600
batch = int(sys.argv[2]) if len(sys.argv) > 2 else 16

robot = tfswalk.Robot.load("robonova")
ev = tfswalk.Evaluator(robot, runs=3)
names = tfswalk.gait.model_params("am")
lo, hi = robot.bounds("am")
optuna.logging.set_verbosity(optuna.logging.WARNING)
study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=1))
spent = 0
while spent < budget:
    trials = [study.ask() for _ in range(min(batch, budget - spent))]
    x = np.array(
        [[t.suggest_float(n, l, h) for n, l, h in zip(names, lo, hi)] for t in trials]
    )
    for t, f in zip(trials, ev.evaluate_batch(x, "am", seed=1, first_index=spent)):
        study.tell(t, float(f))
    spent += len(trials)
    print(f"{spent:5d} evaluations  best fitness {study.best_value:.3f}")
print(f"best fitness {study.best_value:.3f}: {study.best_params}")
