"""Where a replan begun ahead loses: the delay with the load estimated and known (issue 12's diagnosis).

    python benchmarks/delay_and_load.py [--delays 0,2,3,4] [--workers 2] [--out DIR]

On validation, a replan begun 3 or 4 control steps ahead (``delay=D``)
cost ``mpc:mass=auto,loads=auto`` and the plan search 0.004 to 0.005,
whatever the budget; 1 or 2 steps cost nothing. A delayed replan differs
in two things: it starts from the model's prediction of the state D steps
on, and it plans under step k - D's load estimate. This runs, beside
``best-passive``, ``mpc:mass=auto,loads=auto,coarse=2,etd=1,delay=D`` and
the same ``mpc`` told each entry's true carrier mass (checked under it
alone, as ``benchmarks/load_knowledge.py``'s known-load variant: not a
causal controller) for each D, and prints each one's paired difference to
best-passive and to its own ``delay=0`` [95 % CI]. If the loss stays with
the load known, it is the prediction; if it goes, it is the estimate's.
Validation or a suite file only. Writes ``delay_and_load.json``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from load_knowledge import refuse_held_out, run_variant  # noqa: E402  (the same folder)
from terminal_entry.envs.physics.run import atomic_write_text  # noqa: E402
from terminal_entry.training import evaluate as E  # noqa: E402
from terminal_entry.training.stats import paired_difference_ci  # noqa: E402

ESTIMATED = "mpc:mass=auto,loads=auto,coarse=2,etd=1,delay={D}"
KNOWN = "mpc:coarse=2,etd=1,delay={D}"          # run_variant adds the entry's mass and its one-load check


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--suite", default="validation")
    ap.add_argument("--episodes", type=int, default=None)
    ap.add_argument("--delays", default="0,2,3,4", help="comma-separated D (0 first: the reference)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="benchmarks/results/delay_and_load")
    a = ap.parse_args(argv)
    refuse_held_out(ap, a.suite)
    delays = [int(x) for x in a.delays.split(",")]
    if not delays or delays[0] != 0 or min(delays) < 0:
        ap.error(f"--delays {a.delays}: expected D >= 0, starting with 0 (the reference)")
    entries = E.suite_entries(a.suite, a.episodes)
    out = {"suite": a.suite, "entries": len(entries), "load estimated": {}, "load known": {}}
    with ProcessPoolExecutor(a.workers) as pool:
        ref_rows = run_variant(pool, "best-passive", entries)
        ref = E.column(ref_rows, "return")
        masses = [r["carrier_mass"] for r in ref_rows]
        for label, spec, m in (("load estimated", ESTIMATED, None), ("load known", KNOWN, masses)):
            base = None
            for D in delays:
                ret = E.column(run_variant(pool, spec.format(D=D), entries, m), "return")
                base = ret if D == 0 else base
                out[label][str(D)] = {"spec": spec.format(D=D),
                                      "vs_best_passive": list(paired_difference_ci(ret, ref)),
                                      "vs_delay_0": list(paired_difference_ci(ret, base))}
                mean, lo, hi = out[label][str(D)]["vs_delay_0"]
                print(f"{label}, delay={D}: vs best-passive {out[label][str(D)]['vs_best_passive'][0]:+.4f}, "
                      f"vs delay=0 {mean:+.4f} [{lo:+.4f}, {hi:+.4f}]", flush=True)
    d = Path(a.out)
    d.mkdir(parents=True, exist_ok=True)
    atomic_write_text(d / "delay_and_load.json", json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
