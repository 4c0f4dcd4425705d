"""Learning curves of the committed models: validation mean return against
timesteps, one panel per algorithm, best-passive's validation return dashed.

    python benchmarks/learning_curves.py [MODELS_DIR]     # -> MODELS_DIR/learning_curves.png
"""
from __future__ import annotations

import sys
from pathlib import Path

from training.design_report import save_figure
from training.evaluate import Evaluator, suite_entries
from training.plots import learning_curve_figure


def main(models="models") -> int:
    root = Path(models)
    groups = {}
    for algo in ("ppo", "sac", "td3", "a2c"):
        runs = {p.parent.name.replace("TerminalEntry-v0_", "seed "): p
                for p in sorted((root / algo).glob("*/evaluations.csv"))}
        if runs:
            groups[algo.upper()] = runs
    if not groups:
        print(f"no evaluations.csv under {root}/ALGO/*/", file=sys.stderr)
        return 1
    rows = Evaluator(1, progress=False).run("best-passive", suite_entries("validation"))
    ref = sum(r["return"] for r in rows) / len(rows)
    save_figure(learning_curve_figure(groups, {f"best-passive ({ref:.4f})": ref}), root / "learning_curves.png")
    print(f"wrote {root / 'learning_curves.png'} ({', '.join(f'{k}: {len(v)} runs' for k, v in groups.items())}); "
          f"best-passive on validation {ref:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
