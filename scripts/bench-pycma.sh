#!/usr/bin/env bash
# The reference CMA-ES beside tfswalk's on the `optim bench` functions (docs/performance.md):
# installs pycma 4.5.0 and numpy into the git-ignored venv .venv-bench, then prints both medians.
# Usage: scripts/bench-pycma.sh [SEEDS] [DIM]. Not part of the test suite.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seeds="${1:-5}"; dim="${2:-10}"
[ -x .venv-bench/bin/python ] || python3 -m venv .venv-bench
.venv-bench/bin/python -m pip install --quiet "cma==4.5.0" numpy
.venv-bench/bin/python scripts/bench-pycma.py "$seeds" "$dim"
for f in sphere ellipsoid rosenbrock rotated-ellipsoid; do
  cargo run --quiet --release --locked -p tfswalk -- optim bench --function "$f" --dim "$dim" --algo cmaes --seeds "$seeds" --evals 40000
done
cargo run --quiet --release --locked -p tfswalk -- optim bench --function rastrigin --dim "$dim" --algo cmaes --seeds "$seeds" --evals 300000 --ipop
