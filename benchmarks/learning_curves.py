"""Learning curves of the committed models: validation mean return against
timesteps, one panel per model folder (models/ppo, models/sac, ...), best-passive's
validation return dashed.

    python benchmarks/learning_curves.py [MODELS_DIR]     # -> MODELS_DIR/learning_curves.png
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from terminal_entry.training.design_report import save_figure
from terminal_entry.training.evaluate import Evaluator, suite_entries
from terminal_entry.training.plots import learning_curve_figure


def main(models="models") -> int:
    root = Path(models)
    groups = {}
    for folder in sorted(p for p in root.iterdir() if p.is_dir()):
        runs = {p.parent.name.replace("TerminalEntry-v0_", "seed "): p
                for p in sorted(folder.glob("*/evaluations.csv"))}
        if runs:          # one panel per model family: models/ppo, models/sac, ...
            args = json.loads((next(iter(runs.values())).parent / "args.json").read_text())
            extras = [k.replace("_", "-") for k in ("init_action", "reward_baseline") if k in args]
            title = f"{folder.name}: {args['algo'].upper()}, {Path(args.get('config_file', '?')).name}"
            groups[title + ("\n--" + ", --".join(extras) + " best-passive" if extras else "")] = runs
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
