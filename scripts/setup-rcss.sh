#!/usr/bin/env bash
# Installs the RoboCup 3D league's server, rcsssmj==0.2.1 (command rcssservermj, MIT; it ships the
# Booster T1 and K1 models that tfswalk loads), into this checkout's own venv `.venv`. Idempotent:
# does nothing when the pinned version is already there. Needs python3 with the venv module and
# access to PyPI. Honours TFSWALK_VENV (another venv folder).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
VENV="${TFSWALK_VENV:-.venv}"
PIN="0.2.1"
fail() { echo "setup-rcss: $*" >&2; exit 1; }
if [ -x "$VENV/bin/python" ] && "$VENV/bin/python" - "$PIN" <<'PY' 2>/dev/null
import sys, importlib.metadata as m
sys.exit(0 if m.version("rcsssmj") == sys.argv[1] else 1)
PY
then
  exit 0
fi
command -v python3 >/dev/null 2>&1 || fail "python3 is missing (apt install python3 python3-venv)"
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV" || fail "could not create the venv $VENV (apt install python3-venv)"
fi
echo "setup-rcss: installing rcsssmj==$PIN into $VENV" >&2
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check "rcsssmj==$PIN" \
  || fail "pip could not install rcsssmj==$PIN into $VENV (is PyPI reachable?)"
[ -x "$VENV/bin/rcssservermj" ] || fail "rcssservermj is missing from $VENV/bin after the install"
echo "setup-rcss: ok ($VENV/bin/rcssservermj)" >&2
