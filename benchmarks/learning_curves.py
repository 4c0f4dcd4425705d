"""Learning curves of the committed models: validation mean return against
timesteps, one panel per model folder (models/ppo, models/sac, ...), best-passive's
validation return dashed; one figure per validation suite.

    python benchmarks/learning_curves.py [MODELS_DIR]     # -> MODELS_DIR/learning_curves.png (+ _legacy.png)
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from terminal_entry.envs.scenarios import DEFAULT_DISTRIBUTION_NAME
from terminal_entry.training.design_report import save_figure
from terminal_entry.training.evaluate import Evaluator, suite_entries
from terminal_entry.training.plots import learning_curve_figure


def main(models="models") -> int:
    """One figure per validation suite the runs were evaluated on (the runs
    before issue 12 on ``legacy/validation``: ``learning_curves_legacy.png``),
    each with best-passive's return on that suite."""
    root = Path(models)
    by_suite: dict[str, dict] = {}
    for folder in sorted(p for p in root.iterdir() if p.is_dir()):
        runs = {p.parent.name.replace("TerminalEntry-v0_", "seed "): p
                for p in sorted(folder.glob("*/evaluations.csv"))}
        if runs:          # one panel per model family: models/ppo, models/sac, ...
            args = json.loads((next(iter(runs.values())).parent / "args.json").read_text())
            extras = [k.replace("_", "-") for k in ("init_action", "reward_baseline") if k in args]
            title = f"{folder.name}: {args['algo'].upper()}, {Path(args.get('config_file', '?')).name}"
            suite = args.get("eval_suite", "validation")
            if suite == f"{DEFAULT_DISTRIBUTION_NAME}/validation":    # the same entries as "validation"
                suite = "validation"
            groups = by_suite.setdefault(suite, {})
            note = "\n--" + ", --".join(extras) + " best-passive" if extras else ""
            if args["algo"] == "es":      # its timesteps are every candidate's entry steps
                note = "\nx: every candidate's entry steps"
            groups[title + note] = runs
    if not by_suite:
        print(f"no evaluations.csv under {root}/ALGO/*/", file=sys.stderr)
        return 1
    for suite, groups in sorted(by_suite.items()):
        rows = Evaluator(1, progress=False).run("best-passive", suite_entries(suite))
        ref = sum(r["return"] for r in rows) / len(rows)
        name = "learning_curves" + ("" if suite == "validation" else "_" + suite.split("/")[0]) + ".png"
        save_figure(learning_curve_figure(groups, {f"best-passive on {suite} ({ref:.4f})": ref}), root / name)
        print(f"wrote {root / name} ({', '.join(f'{k}: {len(v)} runs' for k, v in groups.items())}); "
              f"best-passive on {suite} {ref:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
