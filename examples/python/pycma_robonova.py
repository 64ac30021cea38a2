"""pycma's ask/tell driving tfswalk's batch evaluator on the Robonova-I's AM walk.

    python examples/python/pycma_robonova.py [EVALUATIONS] [OUT.json]

pycma (pip install cma) proposes each generation, tfswalk evaluates it on every core (eq. 9 over
3 noisy runs, the paper's protocol), pycma learns from it. pycma minimizes, so it is told the
negated fitness. The best walk is written as a gait file (play it with `tfswalk evaluate --gait`).
"""

import sys

import cma
import numpy as np

import tfswalk

budget = int(sys.argv[1]) if len(sys.argv) > 1 else 1500
out = sys.argv[2] if len(sys.argv) > 2 else "pycma-robonova-am.json"

robot = tfswalk.Robot.load("robonova")
ev = tfswalk.Evaluator(robot, runs=3)
lo, hi = robot.bounds("am")
# pycma works best on a unit box: search u in [0, 1]^d, x = lo + u (hi - lo).
es = cma.CMAEvolutionStrategy(
    np.full(len(lo), 0.5), 0.3, {"bounds": [0, 1], "seed": 1, "verbose": -9}
)
spent = 0
while spent < budget and not es.stop():
    u = np.array(es.ask())
    x = lo + u * (hi - lo)
    f = ev.evaluate_batch(x, "am", seed=1, first_index=spent)
    es.tell(list(u), list(-f))
    spent += len(u)
    print(f"{spent:5d} evaluations  best fitness {-es.result.fbest:.3f}")
best = lo + np.asarray(es.result.xbest) * (hi - lo)
tfswalk.gait.from_vector("am", best).save(out)
print(f"best fitness {-es.result.fbest:.3f} after {spent} evaluations; walk in {out}")
