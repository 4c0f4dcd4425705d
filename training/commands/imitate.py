"""Imitate the mpc expert with DAgger (training/imitate.py).

Settings come from a YAML file keyed by the environment id (default
configs/imitate.yml); --iterations, --episodes and --validation-episodes
override its keys. Iteration 0 rolls out the expert on DIST/train entries;
each later iteration rolls out the policy fitted so far (a beta-mixture with
the expert), every visited state labelled with the expert's action there (a
fresh replan, MPC.label); the policy (an SB3 PPO MlpPolicy, continuous or
discrete:K head) is refitted on all the data and scored on the first N
entries of DIST/validation beside best-passive and the expert. The run goes
to runs/imitate/TerminalEntry-v0_SEED/ (or --out DIR): config.yml,
args.json, iter_K/, model.zip + vecnormalize.json (the last iteration),
best/ (the best on validation; sb3:RUN/best/model.zip), iterations.csv /
.json, validation/, dataset.npz, status.json. --workers K spreads the label
generation and the evaluations over K processes; the numbers do not depend
on K. --resume RUN_DIR --iterations N goes on from the run's last finished
iteration to N (its own settings; the same numbers as a run planned that long).

Exit status: 0 done; 2 bad input (an unknown or bad config key, named in one
line; an existing run folder); 1 a run that stopped; 130 interrupted.
"""
from __future__ import annotations

from terminal_entry.envs.physics.params import ScenarioError

from . import (add_iteration_arguments, add_resume_argument, fresh_run_dir, int_option, iteration_overrides,
               recorded_path, resume_settings)

HELP = "imitate the mpc expert (DAgger): a policy fitted to its relabelled actions, scored on validation"


def add_arguments(p) -> None:
    add_iteration_arguments(p, "configs/imitate.yml", "runs/imitate", "worker processes for labels and evaluations")
    add_resume_argument(p)
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def run(args) -> int:
    from pathlib import Path
    from .. import imitate as I
    workers = int_option("--workers", 1)(args.workers)
    if args.resume:
        run_dir = Path(args.resume)
        cfg, targs = I.read_run(run_dir)
        done = len(__import__("json").loads((run_dir / "iterations.json").read_text()))
        cfg = resume_settings(args, cfg, targs["seed"], done)
        st = I.imitate(cfg, run_dir, seed=int(targs["seed"]), workers=workers, progress=not args.quiet, resume=True)
        return _report(st, run_dir)
    seed = int_option("--seed", 0)(args.seed)
    cfg = I.resolve_config(I.load_config(args.config), iteration_overrides(args))
    if cfg["validation_episodes"]:
        from ..evaluate import suite_entries
        try:
            suite_entries(cfg["validation_suite"], cfg["validation_episodes"])
        except ScenarioError as e:
            raise ScenarioError("config.validation_episodes", e.reason) from None
    run_dir = fresh_run_dir(args.out, I.default_run_dir(seed))
    st = I.imitate(cfg, run_dir, seed=seed, workers=workers, progress=not args.quiet,
                   config_file=recorded_path(args.config or I.DEFAULT_CONFIG))
    return _report(st, run_dir)


def _report(st, run_dir) -> int:
    best = st["best_validation_mean_return"]
    print(f"imitate: {st['iterations_done']} iterations, best iteration {st['best_iteration']}"
          + (f" (validation mean return {best:.4f})" if best is not None else "")
          + f", policy {1e6 * st['policy_step_s']:.0f} us per step, {st['wall_time_s']:.0f} s; wrote {run_dir}")
    return 0
