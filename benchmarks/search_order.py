"""Does the plan-value network earn its place in the plan search? (issue 12)

    python benchmarks/search_order.py [--spec SPEC] [--random-seeds 3] [--workers 2] [--out DIR]

The plan search (``plans:FOLDER,search=K,...``) rolls out on ``mpc``'s
model only the K plans the network rates best, and under ``budget=S`` only
those its order reaches. The network is trained; everything else is
``mpc``. The question a reviewer asks: at the same search and the same
budget, would an order that knows nothing do as well? This runs ``--spec``
(default: the shipped bounded search) on the ``validation`` suite with its
network's order and with two orders that learn nothing, the network left
in place but its ratings replaced at every replan:

* ``mpc's list``: the candidates in the order ``mpc`` builds them (its
  constant levels, best-passive's, then the one- and two-switch bang-bang
  plans by switch time): the K searched plans are the first K of the list;
* ``random``: a fresh random order at every replan, seeded by the replan's
  state (the same order whichever worker runs the entry),
  ``--random-seeds`` seeds.

Beside them ``best-passive`` and, for the ceiling, ``mpc:mass=auto,loads=auto``
(all ~80 plans, no budget). Prints each one's paired difference to
best-passive [95 % CI], its p95 and largest peak contact force, and the
network's paired difference to each ablation. Validation only: the
held-out suites are refused. Writes ``search_order.json`` and the
per-entry returns (``returns.csv``) to ``--out``
(``benchmarks/results/search_order/SETTINGS`` by default).
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from load_knowledge import refuse_held_out, versus_reference  # noqa: E402  (the same folder)
from terminal_entry.envs.physics.run import atomic_write_text  # noqa: E402
from terminal_entry.training import evaluate as E  # noqa: E402
from terminal_entry.training.stats import paired_difference_ci  # noqa: E402

SPEC = "plans:models/plan_values/TerminalEntry-v0_1/best,search=16,coarse=2,etd=1,delay=2,budget=1200"
CEILING = "mpc:mass=auto,loads=auto"


class Ordered:
    """A picklable factory: ``spec``'s plan search with its network's
    ratings replaced by ``order`` (``list`` or ``random``, module doc)."""

    def __init__(self, spec: str, order: str, seed: int = 0):
        if order not in ("list", "random"):
            raise ValueError(f"order={order!r}: expected 'list' or 'random'")
        self.spec, self.order, self.seed = spec, order, seed
        self.label = f"{spec} [order: {'mpc list' if order == 'list' else f'random, seed {seed}'}]"

    def __call__(self, env):
        ctrl = E.load_agent(self.spec, env)
        if not hasattr(ctrl, "rate"):
            raise ValueError(f"{self.spec}: not a plan search (plans:FOLDER,search=K)")
        nb, order, seed = ctrl.policy.nb, self.order, self.seed

        def rate(q, i, mass, obs=None):
            ctrl.stats["rated"] += 1
            if order == "list":                    # argsort(-r) is then 0, 1, ..., nb - 1
                return -np.arange(nb, dtype=float)
            x = q.raw[i] if obs is None else obs     # the replan's state names its order
            key = int.from_bytes(hashlib.blake2b(np.ascontiguousarray(x, np.float64).tobytes(),
                                                 digest_size=8).digest(), "little")
            return np.random.default_rng([seed, key]).random(nb)

        ctrl.rate = rate
        return ctrl


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spec", default=SPEC, help="a plan-search spec (default: the shipped bounded search)")
    ap.add_argument("--suite", default="validation")
    ap.add_argument("--episodes", type=int, default=None)
    ap.add_argument("--random-seeds", type=int, default=3)
    ap.add_argument("--no-ceiling", action="store_true", help=f"skip {CEILING} (its ~80 plans take longest)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="default: benchmarks/results/search_order/SETTINGS "
                    "(the spec's settings after its folder)")
    a = ap.parse_args(argv)
    refuse_held_out(ap, a.suite, "an ablation")
    entries = E.suite_entries(a.suite, a.episodes)
    runs = {"best-passive": "best-passive", "network": a.spec, "mpc's list": Ordered(a.spec, "list")}
    runs.update({f"random {s}": Ordered(a.spec, "random", s) for s in range(a.random_seeds)})
    if not a.no_ceiling:
        runs[CEILING] = CEILING
    rows = {}
    with E.Evaluator(a.workers, progress=False) as ev:
        for label, spec in runs.items():
            r = ev.run(spec, entries)
            rows[label] = (E.column(r, "return"), E.column(r, "peak_contact_force"))
            print(f"{label}: {rows[label][0].mean():+.4f}", flush=True)
    ref = rows["best-passive"][0]
    out = {"spec": a.spec, "suite": a.suite, "entries": len(entries),
           "controllers": {k: versus_reference(*v, ref) for k, v in rows.items()}}
    net = rows["network"][0]
    out["network_vs"] = {k: list(paired_difference_ci(net, v[0])) for k, v in rows.items()
                         if k not in ("network", "best-passive")}
    rand = [k for k in rows if k.startswith("random")]
    if rand:
        out["network_vs_random_mean"] = list(paired_difference_ci(net, np.mean([rows[k][0] for k in rand], 0)))
    d = Path(a.out or f"benchmarks/results/search_order/{E.slug(a.spec.partition(',')[2] or 'default')}")
    d.mkdir(parents=True, exist_ok=True)
    atomic_write_text(d / "search_order.json", json.dumps(out, indent=1) + "\n")
    with open(d / "returns.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["index", *rows])
        for i in range(len(entries)):
            w.writerow([i, *(f"{rows[k][0][i]:.9g}" for k in rows)])
    print(f"\n{a.spec} on {a.suite} ({len(entries)} entries)")
    print(f"{'controller':<34} {'vs best-passive [95 % CI]':>32} {'worst':>8} {'p95 / max peak [kN]':>20}")
    for k, s in out["controllers"].items():
        m, lo, hi = s["vs_best_passive"]
        print(f"{k:<34} {m:+.4f} [{lo:+.4f}, {hi:+.4f}]{'':>7} {s['worst_vs_best_passive']:+8.4f} "
              f"{s['p95_peak_kN']:>9.1f} / {s['max_peak_kN']:.1f}")
    print("\nthe network's order, paired against:")
    for k, (m, lo, hi) in out["network_vs"].items():
        print(f"  {k:<32} {m:+.4f} [{lo:+.4f}, {hi:+.4f}]")
    if rand:
        m, lo, hi = out["network_vs_random_mean"]
        print(f"  {'the random orders (their mean)':<32} {m:+.4f} [{lo:+.4f}, {hi:+.4f}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
