#!/usr/bin/env bash
# Rebuilds crates/report/assets/three.bundle.js — three.js and its OrbitControls as one minified
# script that defines the global THREE — from the npm versions pinned in crates/report/js
# (package.json and package-lock.json: three 0.187.0, MIT; esbuild 0.28.2). The bundle is committed
# and embedded in the tfswalk binary, so making or opening a replay needs no npm and no network;
# run this only to change three.js's version or the parts the player uses (js/entry.js).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../crates/report/js"
command -v npm >/dev/null 2>&1 || { echo "build-replay-js: npm is missing (apt install npm)" >&2; exit 1; }
npm ci --no-audit --no-fund --silent
npx --no-install esbuild entry.js --bundle --minify --format=iife --legal-comments=inline \
  --target=es2020 --outfile=../assets/three.bundle.js
echo "build-replay-js: wrote crates/report/assets/three.bundle.js ($(wc -c < ../assets/three.bundle.js) bytes)" >&2
