"""Carriers outside the load estimate's model class (issue 12's robustness check).

``mpc``'s online load estimate (``mass=auto``, and the check on it,
``loads=auto``) compares five model loads whose inertia scales with the
mass, as every suite's carriers' does. A real cabin need not: a full load
of passengers adds mass near the floor and little inertia about the grip.
This builds entries outside that class from ``validation`` (a diagnosis
must not look at the held-out suites): the first ``--per-class`` entries
with a carrier of 800 kg or more keep the empty cabin's inertia (their
inertia key left out: the base set's), the first ``--per-class`` lighter
ones get twice the scaled inertia. On them it runs, beside
``best-passive``, ``mpc``, ``mpc:mass=auto,loads=auto`` trusting every
estimate (``floor=1``), the same with its default trust test
(``floor=0.05``: the estimate is used only while its model loads explain
the motion) and ``shield[loads=auto]:learned`` (the same test), and prints
each one's paired difference to ``best-passive`` [95 % CI], its worst
entry and its 95th-percentile and largest peak contact force.

    python benchmarks/outside_model_class.py --workers 2 --out benchmarks/results/load_knowledge/outside_model_class

Writes ``entries.yaml`` (a suite file: ``terminal-entry evaluate SPEC
--suite OUT/entries.yaml`` runs any controller on it), each controller's
``episodes/<label>.csv`` and ``outside_model_class.json``.

``--probe`` prints instead what chose ``mpc``'s default ``floor``: the
estimate's :func:`~terminal_entry.agents.mpc.error_floor` at every control
step with contact under ``best-passive``'s actions, on ``train`` and
``validation`` as drawn and with the inertia moved out of the class (the
empty cabin's, 0.6 and 2 times the scaled one): each entry's largest after
its first contact step, and at it.

    python benchmarks/outside_model_class.py --probe
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import yaml  # noqa: E402

from load_knowledge import run_variant  # noqa: E402  (the same folder)
from terminal_entry.agents import make_agent  # noqa: E402
from terminal_entry.agents import mpc as M  # noqa: E402
from terminal_entry.agents.rollout import rollout  # noqa: E402
from terminal_entry.envs.scenarios import build_scenario, carrier_key, suite  # noqa: E402
from terminal_entry.envs.terminal_entry import TerminalEntryEnv  # noqa: E402
from terminal_entry.training import evaluate as E  # noqa: E402
from terminal_entry.training.stats import paired_difference_ci  # noqa: E402

import numpy as np  # noqa: E402

SPECS = ("best-passive", "mpc", "mpc:mass=auto,loads=auto,floor=1", "mpc:mass=auto,loads=auto",
         "shield[loads=auto]:learned")
HEAVY = 800.0                  # kg: at or above it the empty cabin's inertia is kept
MASS_KEY = carrier_key(build_scenario({}))                 # the suites' carrier keys (the reference set's)
INERTIA_KEY = MASS_KEY[:-len("mass")] + "inertia"


# an entry moved outside the scaled-inertia class (and the identity)
MOVES = {"as drawn": lambda e: e,
         "empty cabin's inertia": lambda e: {k: v for k, v in e.items() if k != INERTIA_KEY},
         "0.6 x inertia": lambda e: {**e, INERTIA_KEY: 0.6 * e[INERTIA_KEY]},
         "2 x inertia": lambda e: {**e, INERTIA_KEY: 2.0 * e[INERTIA_KEY]}}


def outside_entries(per_class: int = 20) -> list[dict]:
    """Validation entries moved outside the scaled-inertia class (module doc)."""
    heavy, light = [], []
    for e in suite("validation"):
        if e[MASS_KEY] >= HEAVY and len(heavy) < per_class:
            heavy.append(MOVES["empty cabin's inertia"](e))
        elif e[MASS_KEY] < HEAVY and len(light) < per_class:
            light.append({**e, INERTIA_KEY: round(2.0 * e[INERTIA_KEY], 2)})
    return heavy + light


def floors(entry, env) -> list[float]:
    """The estimate's error floor at each control step with contact of ``entry``
    under best-passive's actions (mpc:mass=auto, its planning window closed)."""
    ctrl = make_agent("mpc:mass=auto", env)
    ctrl.replans_at = lambda q, i: False          # never plans: plays best-passive's constant
    out, estimate = [], ctrl.estimate

    def record(q, i, state):
        m = estimate(q, i, state)
        if ctrl.estimated(state, i):
            out.append(M.error_floor(state[i, M.S_ERR:M.S_ERR + M.LOAD_POINTS]))
        return m
    ctrl.estimate = record
    rollout(ctrl, [entry])
    return out


def probe() -> None:
    env = TerminalEntryEnv(distribution=None)
    print("suite, carriers: entries with contact; error floor after the first contact step (each entry's largest): "
          "median, 95th percentile, max; at the first contact step: max")
    for name in ("train", "validation"):
        for label, move in MOVES.items():
            later, first = [], []
            for e in suite(name):
                f = floors(move(e), env)
                if f:
                    later.append(max(f[1:], default=f[0]))
                    first.append(f[0])
            later = np.array(later)
            print(f"  {name:>10}, {label:>21}: {len(later):3d}; {np.median(later):.3f} {np.percentile(later, 95):.3f} "
                  f"{later.max():.3f}; {max(first):.3f}", flush=True)


def report(rows: dict) -> dict:
    ref = E.column(rows["best-passive"], "return")
    out = {}
    for label, r in rows.items():
        ret, peak = E.column(r, "return"), E.column(r, "peak_contact_force")
        out[label] = {"mean_return": float(ret.mean()), "vs_best_passive": list(paired_difference_ci(ret, ref)),
                      "worst_vs_best_passive": float((ret - ref).min()),
                      "entries_below_0.001": int(np.sum(ret - ref < -1e-3)),
                      "p95_peak_kN": float(np.percentile(peak, 95) / 1e3), "max_peak_kN": float(peak.max() / 1e3)}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--per-class", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out")
    ap.add_argument("--probe", action="store_true", help="print the error floors that chose mpc's floor (module doc)")
    a = ap.parse_args(argv)
    if a.probe:
        probe()
        return 0
    if not a.out:
        ap.error("--out is required (or --probe)")
    out = Path(a.out)
    (out / "episodes").mkdir(parents=True, exist_ok=True)
    entries = outside_entries(a.per_class)
    (out / "entries.yaml").write_text(yaml.safe_dump(entries, sort_keys=False))
    rows = {}
    with ProcessPoolExecutor(a.workers) as pool:
        for spec in SPECS:
            rows[spec] = run_variant(pool, spec, entries)
            (out / "episodes" / f"{E.slug(spec)}.csv").write_text(E.episodes_csv(rows[spec]))
    rep = {"entries": len(entries), "per_class": a.per_class, **report(rows)}
    (out / "outside_model_class.json").write_text(json.dumps(rep, indent=2) + "\n")
    print(f"{len(entries)} validation entries outside the model class; difference to best-passive [95 % CI], "
          "worst entry, entries losing > 0.001, p95 / max peak")
    for spec in SPECS:
        v = rep[spec]
        m, lo, hi = v["vs_best_passive"]
        print(f"  {spec:>34}: {m:+.4f} [{lo:+.4f}, {hi:+.4f}]  worst {v['worst_vs_best_passive']:+.4f}  "
              f"{v['entries_below_0.001']:2d}  {v['p95_peak_kN']:.1f} / {v['max_peak_kN']:.1f} kN")
    return 0


if __name__ == "__main__":
    sys.exit(main())
