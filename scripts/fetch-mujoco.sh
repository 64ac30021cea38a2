#!/usr/bin/env bash
# Fetch MuJoCo 3.17.0's shared library from the PyPI wheel `mujoco==3.17.0` into .mujoco/ (git-ignored).
#
# Idempotent: does nothing when a library with the expected sha256 is already in place. Verifies the
# sha256 of the extracted .so and deletes it on mismatch. Picks the x86_64 or aarch64 wheel. Writes only
# inside the checkout. Needs python3 with pip (the wheel is a zip, extracted with Python's zipfile).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="$root/.mujoco"
lib="$dest/lib"
version=3.17.0
die() { echo "fetch-mujoco: $*" >&2; exit 1; }

case "$(uname -m)" in
  x86_64|amd64) plat=manylinux_2_28_x86_64
    sha=23496b023ee80fb61ab71167e94bc649f9941710fde96b18bb8204fb332523ad ;;
  aarch64|arm64) plat=manylinux_2_28_aarch64
    sha=e2edd0204fb9229f75f332a4fcd1a32345bb9f90651dc0fddfa20ec0670db789 ;;
  *) die "unsupported machine $(uname -m): MuJoCo wheels exist for x86_64 and aarch64 only" ;;
esac

so="$lib/libmujoco.so.$version"
sha_of() { python3 -c 'import hashlib,sys;print(hashlib.sha256(open(sys.argv[1],"rb").read()).hexdigest())' "$1"; }

command -v python3 >/dev/null 2>&1 || die "python3 is missing: install python3 with pip (e.g. apt-get install python3-pip)"
if [ -f "$so" ] && [ "$(sha_of "$so")" = "$sha" ] && [ -e "$lib/libmujoco.so" ]; then
  exit 0
fi
python3 -m pip --version >/dev/null 2>&1 || die "pip is missing for python3: install it (e.g. apt-get install python3-pip)"

echo "fetch-mujoco: downloading mujoco==$version ($plat) from PyPI" >&2
tmp="$dest/tmp"
rm -rf "$tmp" "$lib"
mkdir -p "$tmp" "$lib"
if ! python3 -m pip download --quiet --no-deps --only-binary=:all: --platform "$plat" \
    --python-version 3.11 --implementation cp --abi cp311 "mujoco==$version" -d "$tmp" >"$tmp/pip.log" 2>&1; then
  die "download of mujoco==$version failed (see $tmp/pip.log): is PyPI reachable?"
fi
whl=$(ls "$tmp"/mujoco-"$version"-*.whl 2>/dev/null | head -n 1)
[ -n "$whl" ] || die "pip reported success but no wheel is in $tmp"
python3 - "$whl" "$lib" "$dest/include" <<'PY'
import os, sys, zipfile
whl, lib, inc = sys.argv[1:]
with zipfile.ZipFile(whl) as z:
    for n in z.namelist():
        if n.startswith("mujoco/libmujoco.so") or n.startswith("mujoco/plugin/"):
            out = os.path.join(lib, n[len("mujoco/"):])
        elif n.startswith("mujoco/include/"):
            out = os.path.join(inc, n[len("mujoco/include/"):])
        else:
            continue
        if n.endswith("/"):
            continue
        os.makedirs(os.path.dirname(out), exist_ok=True)
        with open(out, "wb") as f:
            f.write(z.read(n))
PY
[ -f "$so" ] || die "the wheel holds no libmujoco.so.$version"
got=$(sha_of "$so")
if [ "$got" != "$sha" ]; then
  rm -f "$so"
  die "sha256 mismatch for libmujoco.so.$version (got $got, want $sha): deleted"
fi
ln -sf "libmujoco.so.$version" "$lib/libmujoco.so"
rm -rf "$tmp"
echo "fetch-mujoco: MuJoCo $version ready in $lib" >&2
