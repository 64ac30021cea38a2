#!/usr/bin/env bash
# The rounds that made the closed-loop learned walks, one command per robot:
#
#   scripts/closed-loop.sh ROBOT [OUT]      ROBOT: robonova, nao, t1 or k1; OUT: runs/closed-loop-ROBOT
#
# Each round is a `tfswalk optimize` that starts from the walk the round before wrote (its
# selected_gait.json when the round has a selection stage, else best_gait.json) into OUT/roundN;
# a round whose folder already holds a finished walk is skipped, so an interrupted recipe goes on
# where it stopped (an interrupted round resumes from its checkpoint). The commands are the ones
# documented in docs/feedback.md (Robonova-I, T1, K1) and docs/learning.md (Nao); the last round's
# walk is the one shipped as learned:ROBOT. The rounds race their selection as it was then
# (`--select-method racing-se`; the default racing since 2026-12-17 also weighs falls). Budget on this project's 2-core machine: Robonova-I
# about 15 min, T1 about 15 min, K1 about 25 min, Nao about 35 min.
set -euo pipefail
cd "$(dirname "$0")/.."

robot="${1:-}"
case "$robot" in
  robonova | nao | t1 | k1) ;;
  *)
    echo "usage: scripts/closed-loop.sh robonova|nao|t1|k1 [OUT]" >&2
    exit 2
    ;;
esac
out="${2:-runs/closed-loop-$robot}"
tfswalk="${TFSWALK:-target/release/tfswalk}"
if [[ ! -x "$tfswalk" ]]; then
  cargo build --release --locked -p tfswalk
fi

round=0
prev=""
# round ARGS…: one optimize round into $out/roundN, its --init the previous
# round's walk (or the recipe's start walk).
round() {
  round=$((round + 1))
  local dir="$out/round$round"
  local init=()
  if [[ -n "$prev" ]]; then
    init=(--init "$prev")
  fi
  local walk="$dir/best_gait.json"
  if [[ " $* " == *" --select "* ]]; then
    walk="$dir/selected_gait.json"
  fi
  if [[ -f "$walk" ]]; then
    echo "round $round: done ($walk)"
  else
    local resume=()
    if [[ -f "$dir/checkpoint.json" ]]; then
      resume=(--resume)
    fi
    echo "round $round: $tfswalk optimize ${init[*]} $* --out $dir"
    "$tfswalk" optimize "${init[@]}" "$@" "${resume[@]}" --out "$dir"
  fi
  prev="$walk"
}

case "$robot" in
  robonova)
    prev=learned:robonova-open
    round --robot robonova --model xm --knee smooth --algo cmaes --sigma0 0.05 \
      --balance '{"ankle_pitch":[0.1,0.02],"ankle_roll":[0.1,0.02]}' --tune-balance \
      --step-timing '{"gain":0.2}' --tune-timing --heading-gain 0.5 --evals 1200 --runs 3 \
      --seed 11 --select 8 --select-method racing-se --select-trials 40
    ;;
  t1)
    prev=learned:t1-open
    round --robot t1 --model xm --knee smooth --algo cmaes --sigma0 0.04 \
      --balance '{"ankle_pitch":[0.2,0.05],"ankle_roll":[0.2,0.05]}' --tune-balance --no-push \
      --evals 400 --runs 2 --report-trials 10
    round --robot t1 --model xm --knee smooth --algo cmaes --sigma0 0.03 --tune-balance --no-push \
      --evals 900 --runs 3 --seed 2 --report-trials 20
    round --robot robots/t1/t1-parallel.toml --model xm --knee smooth --algo cmaes --sigma0 0.02 \
      --tune-balance --heading-gain 0.2 --no-push --evals 900 --runs 3 --seed 3 --select 8 \
      --select-method racing-se --select-trials 20
    round --robot t1 --model xm --knee smooth --algo cmaes --sigma0 0.015 --tune-balance \
      --heading-gain 0.2 --no-push --protocol protocols/league-mild.toml --randomize --evals 600 \
      --runs 6 --seed 11 --select 8 --select-method racing-se --select-trials 40
    ;;
  k1)
    prev=learned:k1-open
    round --robot k1 --model xm --knee smooth --algo cmaes --sigma0 0.04 \
      --balance '{"ankle_pitch":[0.2,0.05],"ankle_roll":[0.1,0.05]}' --tune-balance --no-push \
      --evals 400 --runs 2 --report-trials 10
    round --robot k1 --model xm --knee smooth --algo cmaes --sigma0 0.03 --tune-balance --no-push \
      --evals 900 --runs 3 --seed 2 --report-trials 20
    round --robot robots/k1/k1-parallel.toml --model xm --knee smooth --algo cmaes --sigma0 0.02 \
      --tune-balance --heading-gain 0.2 --no-push --evals 900 --runs 3 --seed 3 --select 8 \
      --select-method racing-se --report-trials 20
    round --robot k1 --model xm --knee smooth --algo cmaes --sigma0 0.02 --tune-balance \
      --heading-gain 0.2 --no-push --protocol protocols/both-loops.toml --randomize --evals 900 \
      --runs 4 --seed 4 --select 8 --select-method racing-se --report-trials 20
    round --robot k1 --model xm --knee smooth --algo cmaes --sigma0 0.015 --tune-balance \
      --heading-gain 0.2 --no-push --protocol protocols/both-loops.toml --randomize --evals 600 \
      --runs 6 --seed 5 --select 8 --select-method racing-se --select-trials 40
    ;;
  nao)
    prev=experiments/nao/learned-2026-12-14.json
    round --robot nao --space experiments/nao/wide-xm-space.toml --model xm --algo cmaes \
      --evals 480 --runs 3 --seed 201 --knee smooth --heading-gain 0.2 --sigma0 0.03 --select 6 \
      --select-method racing-se --select-trials 50
    round --robot nao --space experiments/nao/wide-xm-space.toml --model xm --algo cmaes \
      --evals 480 --runs 3 --seed 202 --knee smooth --heading-gain 0.2 --sigma0 0.03 --select 6 \
      --select-method racing-se --select-trials 50
    ;;
esac

echo "the walk: $prev"
echo "evaluate it: $tfswalk evaluate --robot $robot --gait $prev --trials 50"
