#!/usr/bin/env bash
# Builds the Python package's wheel (maturin, PyO3) into target/wheels/ with MuJoCo 3.17's library
# bundled inside it (auditwheel repair through patchelf: tfswalk.libs/libmujoco-*.so), so it runs
# beside any `mujoco` Python package (the league's 3.5.0 included) and on machines without the
# checkout. With --install, also installs it into the venv (default .venv; TFSWALK_VENV names
# another) with the packages the Python tests and examples use. Needs scripts/fetch-mujoco.sh's
# library, python3 with venv, and PyPI for maturin and patchelf.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
VENV="${TFSWALK_VENV:-.venv}"
fail() { echo "build-wheel: $*" >&2; exit 1; }
scripts/fetch-mujoco.sh
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV" || fail "could not create the venv $VENV (apt install python3-venv)"
fi
py="$VENV/bin/python"
# The build tools and, with --install, what tests and examples import (pinned).
pkgs=(maturin==1.16.0 patchelf==0.19.3.0)
if [ "${1:-}" = "--install" ]; then
  pkgs+=(numpy pytest==9.2.0 cma==4.5.0 optuna==5.1.0 matplotlib==3.11.2 "dask[distributed]==2026.11.0")
fi
"$py" -m pip install --quiet --disable-pip-version-check "${pkgs[@]}" \
  || fail "pip could not install ${pkgs[*]} into $VENV (is PyPI reachable?)"
# patchelf and maturin as installed into the venv.
export PATH="$PWD/$VENV/bin:$PATH"
rm -f target/wheels/tfswalk-*.whl
# The library's folder is on the linker's search path for auditwheel to find and copy it.
LD_LIBRARY_PATH="$PWD/.mujoco/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
  maturin build --release --locked --manifest-path python/Cargo.toml --interpreter "$py" \
  --auditwheel repair --out target/wheels >&2 || fail "maturin build failed"
whl=$(ls target/wheels/tfswalk-*.whl | head -n 1)
"$py" - "$whl" <<'PY' || fail "the wheel $whl does not bundle libmujoco"
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
assert any("libmujoco" in n for n in names), names
PY
if [ "${1:-}" = "--install" ]; then
  "$py" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$whl" \
    || fail "pip could not install $whl"
fi
echo "$whl"
