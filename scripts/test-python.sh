#!/usr/bin/env bash
# The Python package's tests (python/tests, pytest): builds the wheel and installs it with the test
# packages into the venv (default .venv, the league server's, so that the wheel is tested beside
# the league's mujoco 3.5.0; TFSWALK_VENV names another), then runs pytest. The tests run the
# command line from target/release/tfswalk (TFSWALK_BIN names another). Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
VENV="${TFSWALK_VENV:-.venv}"
scripts/build-wheel.sh --install >/dev/null
[ -x "${TFSWALK_BIN:-target/release/tfswalk}" ] || cargo build --release --locked -p tfswalk
exec "$VENV/bin/python" -m pytest -q -p no:cacheprovider python/tests "$@"
