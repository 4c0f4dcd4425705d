"""Issue 12's first item: at least two algorithms x 3 seeds trained on the
envelope distribution, each run with its validation learning curve, drawn by
benchmarks/learning_curves.py."""
from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

from conftest import benchmark_module

MODELS = Path(__file__).resolve().parents[1] / "models"
ENVELOPE_RUNS = (("ppo_env", "ppo"), ("sac_env", "sac"), ("es_env", "es"))


def test_the_envelope_runs_are_three_algorithms_by_three_seeds_with_their_curves(tmp_path):
    for family, algo in ENVELOPE_RUNS:
        runs = sorted((MODELS / family).glob("TerminalEntry-v0_*"))
        assert [r.name for r in runs] == [f"TerminalEntry-v0_{s}" for s in range(3)], family
        for run in runs:
            args = json.loads((run / "args.json").read_text())
            assert args["algo"] == algo and args["eval_suite"] in ("validation", "envelope/validation"), run
            with open(run / "evaluations.csv", newline="") as f:
                steps = [int(r["timesteps"]) for r in csv.DictReader(f)]
            assert len(steps) >= 2 and steps == sorted(set(steps)), run        # a curve, in budget order
            dest = tmp_path / family / run.name
            dest.mkdir(parents=True)
            for name in ("args.json", "evaluations.csv"):
                shutil.copyfile(run / name, dest / name)
    assert benchmark_module("learning_curves").main(str(tmp_path)) == 0
    assert (tmp_path / "learning_curves.png").stat().st_size > 10_000
    assert not (tmp_path / "learning_curves_legacy.png").exists()            # every run on the envelope's validation
