#!/usr/bin/env bash
# Issue 12's one run on the held-out suites, for the final models: the policy
# is chosen on validation first (benchmarks/select_policy.py, which writes
# models/learned.json), then every controller meets `test` and the envelope
# grid once, then the issue's criteria are read off the episodes.
#
#   benchmarks/final_policies.sh            # 32 to 66 min on the 2-core machine (mpc is most of it), measured
#                                           # before shield:learned could wrap the plan-value policy: it adds
#                                           # about two hours (estimated from its first block of test entries)
#   SKIP="shield:learned" benchmarks/final_policies.sh    # leave those controllers (comma-separated labels)
#                                           # out of both benchmarks, each listed as left out
#
# Outputs: benchmarks/results/{policy_selection,benchmark,groups}.*,
# benchmarks/results/envelope/ (the grid's benchmark), benchmarks/results/verdict/.
# The oracle's schedules for both suites are planned first if not cached
# (benchmarks/oracle_suite.py), so the benchmarks replay them.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=python; [[ -x .venv/bin/python ]] && PY=.venv/bin/python
WORKERS="${WORKERS:-2}"
"$PY" benchmarks/select_policy.py --workers "$WORKERS" --write-learned
for s in test envelope; do
    # exit status 1 is the oracle report's own criterion (benchmarks/oracle_suite.py), not a failure
    rc=0; "$PY" benchmarks/oracle_suite.py --suite "$s" --workers "$WORKERS" --out benchmarks/results/oracle > /dev/null || rc=$?
    [[ $rc -le 1 ]] || exit $rc
done
SKIP_ARGS=()
IFS=',' read -ra SKIPPED <<< "${SKIP:-}"
for label in "${SKIPPED[@]}"; do [[ -n "$label" ]] && SKIP_ARGS+=(--skip "$label"); done
EPISODES=250 benchmarks/run_benchmark.sh "${SKIP_ARGS[@]}"
SUITE=envelope EPISODES=102 OUT=benchmarks/results/envelope benchmarks/run_benchmark.sh "${SKIP_ARGS[@]}"
"$PY" benchmarks/envelope_verdict.py --suite test=benchmarks/results \
    --suite envelope=benchmarks/results/envelope --out benchmarks/results/verdict
