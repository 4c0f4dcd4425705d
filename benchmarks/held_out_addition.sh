#!/usr/bin/env bash
# One controller added to the committed final run (benchmarks/final_policies.sh),
# without running the others again: SPEC (chosen on validation) is evaluated
# once on `test` (250 entries) and on the `envelope` grid (102), on the same
# entries and seeds as the benchmark (seed 0), and judged by issue 12's
# criteria against the committed episodes of best-passive, scheduled-passive,
# the classical laws and the oracle (envelope_verdict.py checks that every
# controller's episodes are on the same entries). The other controllers are
# deterministic: three final runs reproduced them exactly.
#
#   bash benchmarks/held_out_addition.sh "plans:runs/plan_values/RUN/best"     # a plan-value policy chosen on validation
#
# Writes benchmarks/results/added/{test,envelope}/episodes/<label>.csv (and
# summaries/<label>.json, evaluate's summary) and
# benchmarks/results/added/verdict/<label>/verdict.{md,json} (COMPARE=SPEC,...
# sets the controllers it is compared with). About 2 min with 2 workers
# for a bare plan-value policy on this 2-core machine, 53 min for
# mpc:mass=auto,loads=auto (the grid's 1 m/s entries are its longest).
set -euo pipefail
cd "$(dirname "$0")/.."
SPEC="${1:?usage: held_out_addition.sh SPEC}"
if [[ -x .venv/bin/terminal-entry ]]; then TE=.venv/bin/terminal-entry; else TE=terminal-entry; fi
PY=python; [[ -x .venv/bin/python ]] && PY=.venv/bin/python
WORKERS="${WORKERS:-2}"
OUT=benchmarks/results/added
SLUG=$("$PY" -c 'import sys; from terminal_entry.training.evaluate import slug; print(slug(sys.argv[1]))' "$SPEC")
for s in test envelope; do
    run="runs/held_out_addition/${SLUG}_$s"
    "$TE" evaluate "$SPEC" --suite "$s" --workers "$WORKERS" --seed 0 --out "$run"
    mkdir -p "$OUT/$s/episodes" "$OUT/$s/summaries"
    cp "$run/episodes.csv" "$OUT/$s/episodes/$SLUG.csv"
    cp "$run/summary.json" "$OUT/$s/summaries/$SLUG.json"      # mean return's interval, peaks, energy, swing
done
# the committed final run's controllers, less SPEC itself (an earlier addition's label is compared only when
# named: the added/ records of specs around `learned` are of the policy `learned` named then, added/README.md)
COMPARE="${COMPARE:-learned,mpc,scheduled-passive}"
COMPARE=$(echo "$COMPARE" | tr ',' '\n' | grep -vxF -- "$SPEC" | paste -sd, -)
# COMPARE's labels are split at commas: a spec whose settings hold commas goes in PAIRED.
# PAIRED="OTHER[;OTHER2...]": also the paired difference of SPEC to each (specs whose settings may hold commas)
PAIRS=()
IFS=';' read -ra _p <<< "${PAIRED:-}"
for x in "${_p[@]}"; do if [[ -n "$x" ]]; then PAIRS+=(--paired "$x"); fi; done
"$PY" benchmarks/envelope_verdict.py --policy "$SPEC" --compare "$COMPARE" "${PAIRS[@]}" \
    --suite "test=$OUT/test:benchmarks/results" \
    --suite "envelope=$OUT/envelope:benchmarks/results/envelope" --out "$OUT/verdict/$SLUG"
