#!/usr/bin/env bash
# Runs every fuzz target of fuzz/ (cargo-fuzz, libFuzzer) for SECONDS each (default 60), starting
# from the seed corpus in fuzz/corpus/<target> (read only; new inputs go to a temporary folder).
# A crash stops the run with the target's name and the input that crashed it, saved under
# fuzz/artifacts/<target>/. Installs cargo-fuzz (pinned) when it is missing; the stable toolchain
# runs it with RUSTC_BOOTSTRAP=1 (libFuzzer's instrumentation needs flags that stable hides).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
SECONDS_EACH="${1:-60}"
scripts/fetch-mujoco.sh
if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "fuzz: installing cargo-fuzz 0.13.2" >&2
  cargo install cargo-fuzz --version 0.13.2 --locked --quiet
fi
export RUSTC_BOOTSTRAP=1
cd fuzz
cargo fuzz build -O
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for target in $(cargo fuzz list); do
  mkdir -p "$work/$target"
  echo "fuzz: $target for ${SECONDS_EACH} s" >&2
  cargo fuzz run -O "$target" "$work/$target" "corpus/$target" -- \
    -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 2>&1 \
    | grep -E "stat::number_of_executed_units|stat::new_units_added|ERROR|panicked|SUMMARY|Test unit written" >&2 \
    || { echo "fuzz: $target FAILED (input under fuzz/artifacts/$target)" >&2; exit 1; }
done
echo "fuzz: every target ran ${SECONDS_EACH} s without a crash" >&2
