"""Train the damper policy by evolution strategies (training/es.py).

Settings come from a YAML file keyed by the environment id (default
configs/es.yml); --generations and --init-from override its keys. Every generation runs
2 x population perturbed copies of the policy on the same minibatch of
DIST/train entries and steps the policy along the ranked returns (OpenAI-ES
with Adam); every eval_every generations the policy is scored on all of
DIST/validation, and best/ keeps the best mean return among the
evaluations whose p95 peak contact force is no higher than best-passive's.
The run goes to runs/es/TerminalEntry-v0_SEED/ (or --out DIR): config.yml,
args.json, evaluations.csv, theta.npz, model.zip + vecnormalize.json (the
last policy), best/ (sb3:RUN/best/model.zip), status.json, checkpoint.npz.
--resume RUN_DIR [--generations N] goes on from the run's checkpoint (its
last evaluation) under its own settings: a killed run to its planned total,
a finished one to N; the same generations as a run planned that long.

Exit status: 0 done; 2 bad input (an unknown or bad config key, named in one
line; an existing run folder); 1 a run that stopped; 130 interrupted.
"""
from __future__ import annotations

from terminal_entry.envs.physics.params import ScenarioError

from . import add_resume_argument, check_output_dir, int_option, recorded_path, resume_settings

HELP = "train the damper policy by evolution strategies on whole-entry returns, selected on validation"


def add_arguments(p) -> None:
    p.add_argument("--config", metavar="FILE", help="YAML keyed by TerminalEntry-v0 (default: configs/es.yml)")
    p.add_argument("--seed", default="0", metavar="S", help="random seed (default 0)")
    p.add_argument("--out", metavar="DIR", help="run folder (default: runs/es/TerminalEntry-v0_SEED/)")
    p.add_argument("--generations", metavar="N", help="generations (overrides the config's)")
    p.add_argument("--init-from", metavar="MODEL.zip",
                   help="go on from this model's actor and statistics (overrides the config's init_from)")
    add_resume_argument(p, "generations")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def run(args) -> int:
    from pathlib import Path
    from .. import es as E
    if args.resume:
        run_dir = Path(args.resume)
        cfg, targs, ck = E.read_run(run_dir)
        cfg = resume_settings(args, cfg, targs["seed"], ck["generation"], total="generations",
                              fixed=("config", "out", "init_from"))
        st = E.es(cfg, run_dir, seed=int(targs["seed"]), progress=not args.quiet, resume=True)
        return _report(st, run_dir)
    seed = int_option("--seed", 0)(args.seed)
    over = {"generations": int_option("--generations", 1)(args.generations) if args.generations else None,
            "init_from": args.init_from}
    cfg = E.resolve_config(E.load_config(args.config), over)
    run_dir = check_output_dir(args.out if args.out else E.default_run_dir(seed), "--out")
    if (run_dir / "status.json").is_file():
        raise ScenarioError("--out", f"{str(run_dir)!r} already holds a run; choose another --out / --seed")
    st = E.es(cfg, run_dir, seed=seed, progress=not args.quiet, config_file=recorded_path(args.config or "configs/es.yml"))
    return _report(st, run_dir)


def _report(st, run_dir) -> int:
    print(f"es: {st['generations_done']} generations, best generation {st['best_generation']} (validation mean "
          f"return {st['best_validation_mean_return']:.4f}, best-passive {st['reference']['mean_return']:.4f}), "
          f"{st['wall_time_s']:.0f} s; wrote {run_dir}")
    return 0
