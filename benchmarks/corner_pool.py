"""Write a train pool of large-swing entries at the envelope's faces (issue 12).

Why: on the 80 train-class corner entries (``benchmarks/results/bare_settings/
train_corners.yaml``, no held-out entry) the plan-value policy's shortfall
against the bounded plan search is almost all in large swings at the speed
and load faces: 0.083 per entry at 7 m/s with the full carrier, 0.048 at
7 m/s empty, 0.035 at 1 m/s full, 0.015 at 1 m/s empty (docs/training.md,
"A corner iteration"). A uniform pool puts few states there (the uniform
second counterfactual iteration made the corners worse, +0.0464 against
+0.0508). This pool puts them there: line speed at 7 m/s with probability
``--fast``, at 1 m/s with ``--slow``, else uniform; the carrier at full
payload with ``--full``, empty with ``--empty``, else uniform; the swing
amplitude uniform over the upper half of its range; phases and the other
dimensions drawn as the distribution draws them, phases on the train class
(so disjoint from every validation and test draw and from the grid).

    python benchmarks/corner_pool.py --out configs/plan_values_corner_pool.yaml
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml

from terminal_entry.envs.scenarios import U_AMPLITUDE, U_CARRIER, U_SPEED, distribution


def corner_pool(n: int, fast: float, slow: float, full: float, empty: float, seed: int,
                distribution_name: str = "envelope") -> list[dict]:
    """``n`` train-class entries of ``distribution_name`` (module doc)."""
    d = distribution(distribution_name)
    rng = np.random.Generator(np.random.PCG64(int(seed)))
    out = []
    for _ in range(int(n)):
        u = rng.random(d.ndims)
        s, m = rng.random(2)
        u[U_SPEED] = 1.0 if s < fast else 0.0 if s < fast + slow else u[U_SPEED]
        u[U_CARRIER] = 1.0 if m < full else 0.0 if m < full + empty else u[U_CARRIER]
        u[U_AMPLITUDE] = 0.5 + 0.5 * u[U_AMPLITUDE]
        out.append(d.at(u.tolist(), split="train"))
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=128)
    ap.add_argument("--fast", type=float, default=0.5)
    ap.add_argument("--slow", type=float, default=0.25)
    ap.add_argument("--full", type=float, default=0.4)
    ap.add_argument("--empty", type=float, default=0.3)
    ap.add_argument("--seed", type=int, default=20261224)
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args(argv)
    entries = corner_pool(a.n, a.fast, a.slow, a.full, a.empty, a.seed)
    head = (f"# {a.n} train-class entries at the envelope's faces with large swings: python benchmarks/corner_pool.py "
            f"--n {a.n} --fast {a.fast} --slow {a.slow} --full {a.full} --empty {a.empty} --seed {a.seed}\n")
    a.out.write_text(head + yaml.safe_dump(entries, sort_keys=False))
    print(f"wrote {a.out} ({len(entries)} entries)")


if __name__ == "__main__":
    main()
