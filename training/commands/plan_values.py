"""Learn mpc's plan values from privileged rollouts (training/plan_values.py).

Settings come from a YAML file keyed by the environment id (default
configs/plan_values.yml); --iterations, --episodes and --validation-episodes
override its keys. At every label_every-th step of mpc's planning window the
environment's own row (the true entry, its load included) is copied and
every candidate plan of mpc is rolled out from it: the label is each plan's
gain over holding best-passive and its rise of the peak contact force.
Iteration 0 rolls out the privileged expert (the best-rated plan at each
labelled state); each later iteration rolls out the policy fitted so far.
The policy (an MLP observation -> every plan's gain and peak rise; plans:FOLDER)
plays the first command of the best plan predicted to keep the peak. It is
scored on the first N entries of DIST/validation beside best-passive. The
run goes to runs/plan_values/TerminalEntry-v0_SEED/ (or --out DIR):
config.yml, args.json, iter_K/, best/ (plans:RUN/best), iterations.csv /
.json, dataset.npz, status.json. --workers K spreads the labels over K
processes; the numbers do not depend on K. --resume RUN_DIR [--iterations N]
goes on from what a killed or finished run left (its data set and last
fitted iteration; a fit the kill cut short is done again from the saved
labels), under the run's own settings: the numbers of a run planned that long.

--calibrate-members FOLDER: no training; an ensemble folder written before
the members' own output biases were kept gets them estimated (each
member's mean deviation from the ensemble over the window states of the
policy's roll-out on the config's train_suite) and written into it, so
that plans:FOLDER,kappa=K can rate plans by the members' disagreement. The
policy at kappa=0 is unchanged.

Exit status: 0 done; 2 bad input (an unknown or bad config key, named in one
line; an existing run folder); 1 a run that stopped; 130 interrupted.
"""
from __future__ import annotations

from terminal_entry.envs.physics.params import ScenarioError

from . import (add_iteration_arguments, add_resume_argument, fresh_run_dir, int_option, iteration_overrides,
               recorded_path, resume_settings)

HELP = "learn every mpc plan's value from privileged rollouts (cost-sensitive DAgger), scored on validation"


def add_arguments(p) -> None:
    add_iteration_arguments(p, "configs/plan_values.yml", "runs/plan_values", "worker processes for the labels")
    add_resume_argument(p)
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.add_argument("--calibrate-members", metavar="FOLDER",
                   help="estimate an ensemble folder's member biases on the train suite and write them "
                        "into it (for plans:FOLDER,kappa=K); no training")


def run(args) -> int:
    from pathlib import Path
    from .. import plan_values as P
    workers = int_option("--workers", 1)(args.workers)
    if args.resume:
        if args.calibrate_members:
            raise ScenarioError("--calibrate-members", "not with --resume")
        run_dir = Path(args.resume)
        cfg, targs, labelled, fitted = P.read_run(run_dir)
        cfg = resume_settings(args, cfg, targs["seed"], fitted, labelled)
        st = P.plan_values(cfg, run_dir, seed=int(targs["seed"]), workers=workers, progress=not args.quiet,
                           resume=True)
        return _report(st, run_dir)
    seed = int_option("--seed", 0)(args.seed)
    cfg = P.resolve_config(P.load_config(args.config), iteration_overrides(args))
    if args.calibrate_members:
        return calibrate(P, args.calibrate_members, cfg)
    run_dir = fresh_run_dir(args.out, P.default_run_dir(seed))
    st = P.plan_values(cfg, run_dir, seed=seed, workers=workers, progress=not args.quiet,
                       config_file=recorded_path(args.config or "configs/plan_values.yml"))
    return _report(st, run_dir)


def _report(st, run_dir) -> int:
    b = st["best"]
    val = (f" (validation mean return {b['val_mean_return']:.4f}, best-passive {st['reference']['mean_return']:.4f})"
           if "val_mean_return" in b else "")
    print(f"plan-values: {st['iterations_done']} iterations, best iteration {st['best_iteration']}{val}, "
          f"{st['wall_time_s']:.0f} s; wrote {run_dir}")
    return 0


def calibrate(P, folder, cfg) -> int:
    from ..imitate import entries_of
    entries = entries_of(cfg["train_suite"], "train_suite")
    try:
        got = P.calibrate_members(folder, entries, cfg["train_suite"])
    except (OSError, ValueError) as e:
        raise ScenarioError("--calibrate-members", str(e)) from None
    print(f"plan-values: {folder}: member biases estimated on {got['states']} window states of "
          f"{got['entries']} {cfg['train_suite']} entries (rms {got['member_bias_rms']:.4g} against the "
          f"members' spread {got['deviation_rms']:.4g}); kappa=K can now be set")
    return 0
