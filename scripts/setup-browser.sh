#!/usr/bin/env bash
# Installs headless Chromium (Debian's `chromium` package) for the replay test, which loads a
# replay page in a real browser and checks the screenshot. Idempotent: does nothing when a
# chromium is on PATH or TFSWALK_CHROMIUM names one. Needs root (or sudo) and Debian's apt.
set -euo pipefail
fail() { echo "setup-browser: $*" >&2; exit 1; }
if [ -n "${TFSWALK_CHROMIUM:-}" ]; then
  [ -x "$TFSWALK_CHROMIUM" ] || fail "TFSWALK_CHROMIUM=$TFSWALK_CHROMIUM is not an executable"
  exit 0
fi
command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 && exit 0
command -v apt-get >/dev/null 2>&1 || fail "no chromium and no apt-get: install Chromium and set TFSWALK_CHROMIUM"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || fail "installing chromium needs root: run 'apt-get install chromium' as root"
  SUDO="sudo -n"
fi
echo "setup-browser: installing Debian's chromium (about 120 MB)" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get install -y --no-install-recommends chromium >/dev/null 2>&1 \
  || { $SUDO apt-get update -qq >/dev/null 2>&1 && $SUDO apt-get install -y --no-install-recommends chromium >/dev/null; } \
  || fail "apt-get could not install chromium"
command -v chromium >/dev/null 2>&1 || fail "chromium is missing after the install"
echo "setup-browser: ok ($(command -v chromium))" >&2
