"""Tune hyperparameters with Optuna (training/tune.py); the study in shared storage.

Runs trials until the study holds N finished (complete or pruned) trials, in K
worker processes of this machine; other `terminal-entry tune` processes, here
or on other machines, naming the same --storage and --study-name join the same
study. Storage: sqlite:///PATH (default sqlite:///runs/tune/study.db),
journal:PATH (Optuna journal file), or a database URL such as
postgresql://USER:PASS@HOST/DB for several machines. A trial trains
--timesteps steps and scores the validation suite's mean return (never the
test suite); runs go to runs/tune/STUDY/trial_N/.

Exit status: 0 done; 2 bad input (one line); 1 a run that stopped.
"""
from __future__ import annotations

from terminal_entry.envs.physics.params import ScenarioError

HELP = "tune hyperparameters with Optuna (shared SQLite / journal / PostgreSQL study, several workers)"


def add_arguments(p) -> None:
    p.add_argument("--algo", required=True, metavar="ALGO", help="ppo, sac, td3 or a2c")
    p.add_argument("--trials", default="20", metavar="N", help="finished trials the study should hold (default 20)")
    p.add_argument("--storage", default="sqlite:///runs/tune/study.db", metavar="URL",
                   help="sqlite:///PATH, journal:PATH or postgresql://... (default sqlite:///runs/tune/study.db)")
    p.add_argument("--study-name", metavar="NAME", help="study name (default ALGO-TerminalEntry-v0)")
    p.add_argument("--workers", default="1", metavar="K", help="worker processes here (default 1)")
    p.add_argument("--timesteps", default="100000", metavar="N", help="timesteps per trial (default 100000)")
    p.add_argument("--eval-freq", default="25000", metavar="N", help="timesteps between pruning evaluations")
    p.add_argument("--eval-episodes", default="50", metavar="N", help="validation entries per evaluation (default 50)")
    p.add_argument("--n-envs", metavar="K", help="environment rows (default: the config's)")
    p.add_argument("--config", metavar="FILE", help="base zoo config (default configs/ALGO.yml)")
    p.add_argument("--init-action", metavar="SPEC", help="every trial's policy starts at this constant damper "
                                                          "(best-passive or passive:COEFFICIENT; see train)")
    p.add_argument("--root", default="runs/tune", metavar="DIR", help="trial run folders (default runs/tune)")


def _worker(kw):
    import torch
    torch.set_num_threads(1)
    from ..tune import tune
    tune(**kw)


def run(args) -> int:
    from .train import _int
    from .. import train as T
    from ..tune import make_storage, run_workers, tune
    algo = args.algo.lower()
    T.algo_class(algo)
    kw = dict(algo=algo, trials=_int("--trials")(args.trials), storage=args.storage, study_name=args.study_name,
              timesteps=_int("--timesteps")(args.timesteps), eval_freq=_int("--eval-freq", 0)(args.eval_freq),
              eval_episodes=_int("--eval-episodes")(args.eval_episodes),
              n_envs=_int("--n-envs")(args.n_envs) if args.n_envs else None, config=args.config, root=args.root,
              init_action=args.init_action)
    workers = _int("--workers")(args.workers)
    T.resolve_config(algo, T.load_config(algo, args.config), kw["n_envs"], kw["timesteps"])
    try:
        import optuna  # noqa: F401
    except ImportError:
        raise ScenarioError("--algo", "optuna is not installed (pip install optuna)") from None
    T.damper_action(args.init_action)                  # a bad spec: exit 2 before anything runs
    make_storage(args.storage)
    if workers == 1:
        study = tune(**kw)
    else:
        run_workers(_worker, [kw] * workers, "tuning worker")
        study = tune(**{**kw, "trials": 0})
    from optuna.trial import TrialState
    done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    print(f"study {study.study_name!r}: {len(study.trials)} trials, {len(done)} complete"
          + (f"; best {study.best_value:.4f} with {study.best_params}" if done else ""))
    return 0
