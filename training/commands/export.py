"""Export trained models in another tool's layout.

--zoo DIR writes each MODEL folder (models/ALGO/TerminalEntry-v0_SEED; default:
every shipped model) as an RL Baselines3 Zoo run DIR/ALGO/TerminalEntry-v0_N/
(N = 1, 2, ... after the runs already there; the model TerminalEntry-v0.zip,
TerminalEntry-v0/config.yml, args.yml and vecnormalize.pkl), one line per
model "SOURCE -> RUN". Then, for example:

    python -m rl_zoo3.enjoy --algo ppo --env TerminalEntry-v0 -f DIR --exp-id 1 \\
        --gym-packages terminal_entry --no-render -n 1000
    python -m terminal_entry.training.zoo record_video --algo ppo \\
        --env TerminalEntry-v0 -f DIR --exp-id 1 -n 300 -o videos

(Zoo's record_video has no --gym-packages; terminal_entry.training.zoo
registers the environment and then runs the Zoo script named.)

Exit status: 0 done; 2 bad input (no --zoo, a MODEL that is not a model
folder; nothing is written).
"""
from __future__ import annotations

from terminal_entry.envs.physics.params import ScenarioError

from . import check_output_dir

HELP = "export trained models as RL Baselines3 Zoo runs (rl_zoo3.enjoy / record_video run them)"


def add_arguments(p) -> None:
    p.add_argument("models", nargs="*", metavar="MODEL",
                   help="model folders (default: every shipped model, models/ALGO/TerminalEntry-v0_SEED)")
    p.add_argument("--zoo", metavar="DIR", help="Zoo log folder to write the runs into (required)")


def run(args) -> int:
    from pathlib import Path
    from terminal_entry.agents import MODELS_DIR
    from ..train import is_run, model_runs
    from ..zoo import export_zoo

    if not args.zoo:
        raise ScenarioError("--zoo", "required: the Zoo log folder to write into")
    dest = check_output_dir(args.zoo, "--zoo")
    models = [Path(m) for m in args.models] or model_runs(MODELS_DIR)
    if not models:
        raise ScenarioError("MODEL", f"no shipped models in {MODELS_DIR}; name model folders")
    for m in models:   # all checked before anything is written
        if not is_run(m) or not (m / "model.zip").is_file():
            raise ScenarioError("MODEL", f"{str(m)!r} is not a model folder (model.zip with args.json "
                                         "and config.yml)")
    for m in models:
        print(f"{m} -> {export_zoo(m, dest)}")
    return 0
