"""Train a Stable-Baselines3 policy on TerminalEntry-v0 (training/train.py).

Hyperparameters come from an RL Baselines3 Zoo file keyed by the environment id
(default configs/ALGO.yml); --timesteps and --n-envs override its n_timesteps
and n_envs. The run goes to runs/ALGO/TerminalEntry-v0_SEED/ (or --out DIR):
config.yml (resolved), args.json, model.zip + vecnormalize.json, best/ (best
on the validation suite), evaluations.csv/.npz, monitor.csv, checkpoints/,
tb/ (TensorBoard), status.json. Evaluations run deterministically on the
validation suite's entries (reset options; never a test suite or the envelope
grid). --distribution NAME (legacy, envelope) trains on that distribution and
evaluates on NAME/validation. --action discrete:K trains a PPO / A2C policy
on K damper levels (sb3:PATH.zip then runs it on any environment).

--resume RUN_DIR continues a run (killed or finished short) from its latest
checkpoint to its total timesteps (or a new --timesteps total), exactly as the
uninterrupted run would have gone on.

Exit status: 0 done; 2 bad input (unknown algorithm, a config key the algorithm
does not take, a resume folder that is not a run, an existing run without
--resume; one line, nothing runs); 1 a run that stopped; 130 interrupted (the
last checkpoint stays; resume it).
"""
from __future__ import annotations

from terminal_entry.envs.physics.params import ScenarioError

from . import check_output_dir, int_option, recorded_path

HELP = "train a Stable-Baselines3 policy (PPO, SAC, TD3, A2C); resumable; validation-suite evaluations"


def _int(option, minimum=1):
    return int_option(option, minimum, exponent=True)


def add_arguments(p) -> None:
    p.add_argument("--algo", metavar="ALGO", help="ppo, sac, td3 or a2c (required unless --resume)")
    p.add_argument("--config", metavar="FILE", help="zoo-format YAML (default: configs/ALGO.yml)")
    p.add_argument("--timesteps", metavar="N", help="total timesteps (default: the config's n_timesteps)")
    p.add_argument("--seed", default="0", metavar="S", help="random seed (default 0)")
    p.add_argument("--n-envs", metavar="K", help="parallel environment rows (default: the config's n_envs)")
    p.add_argument("--resume", metavar="RUN_DIR", help="continue this run from its latest checkpoint")
    p.add_argument("--out", metavar="DIR", help="run folder (default: runs/ALGO/TerminalEntry-v0_SEED/)")
    p.add_argument("--eval-freq", metavar="N", help="timesteps between validation evaluations "
                                                     "(default 50000; 0: none)")
    p.add_argument("--eval-episodes", metavar="N", help="validation entries per evaluation (default: all 100)")
    p.add_argument("--checkpoint-freq", metavar="N", help="timesteps between checkpoints (default 20000; 0: none)")
    p.add_argument("--init-action", metavar="SPEC", help="start the policy at a constant damper: best-passive "
                                                          "or passive:COEFFICIENT (default: the network's own init)")
    p.add_argument("--init-from", metavar="MODEL.zip",
                   help="start from this model's weights and observation statistics (e.g. terminal-entry "
                        "imitate's model.zip; ppo / a2c, the config's network shape)")
    p.add_argument("--reward-baseline", metavar="SPEC",
                   help="train on the reward minus a constant damper's on the same scenario (best-passive or "
                        "passive:COEFFICIENT; a control variate, training.baseline_reward; evaluations unchanged)")
    p.add_argument("--distribution", metavar="NAME",
                   help="scenario distribution of the training resets: legacy or envelope (default: the "
                        "environment's default); validation evaluations then use NAME/validation")
    p.add_argument("--action", metavar="MODE",
                   help="action space of the environment: continuous (default) or discrete:K (K damper levels, "
                        "log-spaced from d_min to d_max; discrete:2 bang-bang; ppo and a2c only)")
    p.add_argument("--torch-threads", default="1", metavar="T", help="torch and Numba threads of the process (default 1)")
    p.add_argument("--no-progress-bar", action="store_true", help="no progress bar")
    p.add_argument("--verbose", action="store_true", help="SB3's training log on stdout")


def run(args) -> int:
    from pathlib import Path
    from .. import train as T

    timesteps = _int("--timesteps")(args.timesteps) if args.timesteps is not None else None
    threads = _int("--torch-threads")(args.torch_threads)
    if args.resume:
        run_dir = Path(args.resume)
        targs, _ = T.read_run(run_dir)               # not a run -> exit 2
        if args.algo is not None and args.algo.lower() != targs["algo"]:
            raise ScenarioError("--algo", f"the run in {str(run_dir)!r} is {targs['algo']}, not {args.algo}")
        for opt in ("config", "n_envs", "out", "eval_freq", "eval_episodes", "checkpoint_freq", "init_action",
                    "init_from", "reward_baseline", "distribution", "action"):
            if getattr(args, opt) is not None:
                raise ScenarioError("--" + opt.replace("_", "-"), "cannot change with --resume "
                                    "(the run's own settings are used)")
        resume = True
    else:
        if not args.algo:
            raise ScenarioError("--algo", "required (ppo, sac, td3 or a2c), or --resume RUN_DIR")
        algo = args.algo.lower()
        T.algo_class(algo)
        seed = _int("--seed", 0)(args.seed)
        n_envs = _int("--n-envs")(args.n_envs) if args.n_envs is not None else None
        eval_freq = _int("--eval-freq", 0)(args.eval_freq) if args.eval_freq is not None else T.DEFAULT_EVAL_FREQ
        eval_episodes = _int("--eval-episodes")(args.eval_episodes) if args.eval_episodes is not None else None
        ckpt_freq = (_int("--checkpoint-freq", 0)(args.checkpoint_freq) if args.checkpoint_freq is not None
                     else T.DEFAULT_CHECKPOINT_FREQ)
        cfg = T.resolve_config(algo, T.load_config(algo, args.config), n_envs, timesteps)
        env_kwargs = {}
        if args.distribution is not None:
            from terminal_entry.envs.scenarios import DISTRIBUTIONS
            if args.distribution not in DISTRIBUTIONS:
                raise ScenarioError("--distribution", f"unknown distribution {args.distribution!r}; expected "
                                                      f"one of {', '.join(DISTRIBUTIONS)}")
            env_kwargs["distribution"] = args.distribution
        if args.action is not None and args.action != "continuous":
            from terminal_entry.envs.core import action_levels
            try:
                action_levels(args.action)
            except ValueError as e:
                raise ScenarioError("--action", str(e).removeprefix("action: ")) from None
            if algo not in ("ppo", "a2c"):
                raise ScenarioError("--action", f"{algo} acts on a continuous Box only; use ppo or a2c for "
                                                f"{args.action}")
            if args.init_action:
                raise ScenarioError("--init-action", "starts a continuous policy at a coefficient; not for "
                                                     f"--action {args.action}")
            env_kwargs["action"] = args.action
        if eval_episodes is not None:
            from ..evaluate import suite_entries
            suite_entries(T.eval_suite_of(env_kwargs), eval_episodes)   # more than the suite holds -> exit 2
        run_dir = check_output_dir(args.out if args.out else T.default_run_dir(algo, seed), "--out")
        if T.is_run(run_dir):
            raise ScenarioError("--out", f"{str(run_dir)!r} already holds a run; continue it with "
                                         "--resume, or choose another --out / --seed")
        init = T.damper_action(args.init_action)
        init_from = None
        if args.init_from is not None:
            if algo not in ("ppo", "a2c"):
                raise ScenarioError("--init-from", f"starts an on-policy actor-critic; not for {algo}")
            if init:
                raise ScenarioError("--init-from", "give --init-action or --init-from, not both")
            T.init_model_files(args.init_from, T.normalize_kwargs(cfg.get("normalize")) is not None,
                               T._eval_policy_kwargs(cfg.get("policy_kwargs", {})), env_kwargs.get("action", "continuous"))
            init_from = str(Path(args.init_from).resolve())
        baseline = T.damper_action(args.reward_baseline, option="--reward-baseline")
        T.prepare_run(algo, cfg, run_dir, seed, eval_freq, eval_episodes, ckpt_freq, env_kwargs=env_kwargs,
                      extra={"config_file": recorded_path(args.config or T.default_config_path(algo)),
                             **({"init_action": init} if init else {}),
                             **({"init_from": init_from} if init_from else {}),
                             **({"reward_baseline": baseline} if baseline else {})})
        resume = False
        timesteps = None
    st = T.train_run(run_dir, resume=resume, total_timesteps=timesteps, progress_bar=not args.no_progress_bar,
                     torch_threads=threads, verbose=1 if args.verbose else 0)
    best = st["best_validation_mean_return"]
    print(f"{st['algo']}: {st['num_timesteps']} timesteps"
          + (f" (resumed from {st['resumed_from']})" if st["resumed_from"] else "")
          + (f", {st['steps_per_s_this_session']:.0f} steps/s" if st["steps_per_s_this_session"] else "")
          + (f", best validation mean return {best:.4f}" if best is not None else "")
          + f"; wrote {run_dir}")
    return 0
