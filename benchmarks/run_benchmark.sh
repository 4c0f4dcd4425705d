#!/usr/bin/env bash
# The full benchmark (issue 4): every controller on the test suite; outputs
# committed under benchmarks/results/ (benchmark.md, benchmark.csv,
# benchmark.json, episodes/*.csv and the plots).
#
#   benchmarks/run_benchmark.sh                # the committed run
#   EPISODES=250 WORKERS=4 benchmarks/run_benchmark.sh
#   benchmarks/run_benchmark.sh --quick        # the CI version (8 entries, cheap oracle)
#
# Episodes: the whole test suite (250 entries), 2 workers. The one heavy
# controller is the oracle: a per-scenario optimization (budget 150 000 env
# steps, 0.3 to 5 s of CPU per entry) whose schedules are cached under
# models/oracle_cache/ (agents/oracle.py; benchmarks/oracle_suite.py --suite
# test fills it). With the cache the oracle replays at ~3 s per 100 episodes
# and every other controller costs ~1 s per 100 episodes, so the whole run
# takes a few minutes. Without it, planning 250 entries would take ~20 min
# on 2 shared cores (measured: 32 entries in 149 s with 2 workers at load
# ~4), so the script then falls back to the first 100 entries (~8 min) and
# says so; EPISODES=N forces a count.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ -x .venv/bin/terminal-entry ]]; then TE=.venv/bin/terminal-entry; else TE=terminal-entry; fi
PY=python; [[ -x .venv/bin/python ]] && PY=.venv/bin/python
WORKERS="${WORKERS:-2}"
SUITE="${SUITE:-test}"
OUT="${OUT:-benchmarks/results}"
if [[ "${1:-}" == "--quick" ]]; then
    OUT="${OUT_QUICK:-runs/benchmark_quick}"
    exec "$TE" benchmark --quick --suite "$SUITE" --workers "$WORKERS" --out "$OUT"
fi
if [[ -z "${EPISODES:-}" ]]; then
    # the oracle's cached schedules for the suite (the same key as agents.make_agent("oracle"))
    MISSING=$("$PY" - "${SUITE:-test}" <<'PYEOF'
import sys
import terminal_entry.training.evaluate as E
from terminal_entry.agents.oracle import DEFAULT_CACHE_DIR, OracleSettings, cache_key
env = E.make_env()
entries = E.suite_entries(sys.argv[1])
print(sum(not (DEFAULT_CACHE_DIR / f"{cache_key(env.core, e, OracleSettings())}.json").is_file()
          for e in entries))
PYEOF
) || MISSING=999
    if [[ "$MISSING" -gt 30 ]]; then
        EPISODES=100
        echo "run_benchmark: $MISSING oracle schedules of the suite are not cached (models/oracle_cache/);" \
             "running the first $EPISODES entries to stay within ~10 min (EPISODES=N to force)" >&2
    fi
fi
EPISODE_ARGS=()
[[ -n "${EPISODES:-}" ]] && EPISODE_ARGS=(--episodes "$EPISODES")     # default: the whole suite
exec "$TE" benchmark --suite "$SUITE" "${EPISODE_ARGS[@]}" --workers "$WORKERS" --seed 0 --out "$OUT" "$@"
