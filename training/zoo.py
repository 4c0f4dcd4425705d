"""RL Baselines3 Zoo's folder layout for the project's trained models.

Zoo keeps a run as ``LOGS/ALGO/ENV_N/`` (N = 1, 2, ...: the run number) with
the model ``ENV.zip`` and, in ``ENV/``, ``config.yml`` (the hyperparameters),
``args.yml`` (the command's arguments; ``env_kwargs`` is read back) and
``vecnormalize.pkl``. :func:`export_zoo` writes models/ALGO/TerminalEntry-v0_SEED
folders that way, so that ``python -m rl_zoo3.enjoy --gym-packages
terminal_entry`` runs them.

Zoo's ``record_video`` has no ``--gym-packages`` and looks the environment up
in Gymnasium's registry before making it, so it needs ``TerminalEntry-v0``
registered first: ``python -m terminal_entry.training.zoo record_video ARGS``
imports ``terminal_entry`` and then runs ``rl_zoo3.record_video ARGS`` (any
Zoo script works the same way: ``enjoy``, ``train``, ...).
"""
from __future__ import annotations

from pathlib import Path

import runpy
import sys

import numpy as np
import yaml

from terminal_entry.envs.physics.params import ScenarioError
from terminal_entry.envs.physics.run import atomic_write_bytes, atomic_write_text

from .train import ENV_ID, is_run, read_run


def next_run_id(algo_dir: Path) -> int:
    """Zoo's next run number in ``algo_dir`` (latest + 1; runs start at 1)."""
    ids = [int(p.name[len(ENV_ID) + 1:]) for p in algo_dir.glob(f"{ENV_ID}_*")
           if p.name[len(ENV_ID) + 1:].isdigit()]
    return max(ids, default=0) + 1


def export_zoo(model_dir, dest) -> Path:
    """Write the model folder ``model_dir`` (models/ALGO/TerminalEntry-v0_SEED)
    as the next Zoo run under ``dest``; returns the run folder."""
    model_dir, dest = Path(model_dir), Path(dest)
    if not is_run(model_dir) or not (model_dir / "model.zip").is_file():
        raise ScenarioError("MODEL", f"{str(model_dir)!r} is not a model folder "
                                     "(model.zip with args.json and config.yml)")
    args, cfg = read_run(model_dir)
    algo = args.get("archive", args["algo"])     # an es run's model is a PPO archive
    if args["algo"] == "es":
        # it acts on observations normalized by fixed statistics: Zoo loads them only under this key
        cfg = {**cfg, "normalize": True}
    run = dest / algo / f"{ENV_ID}_{next_run_id(dest / algo)}"
    atomic_write_bytes(run / f"{ENV_ID}.zip", (model_dir / "model.zip").read_bytes())
    stats = run / ENV_ID
    # Zoo reads config.yml with yaml's UnsafeLoader and args.yml for env_kwargs
    atomic_write_text(stats / "config.yml", yaml.safe_dump(dict(sorted(cfg.items()))))
    zoo_args = {"algo": algo, "env": ENV_ID, "env_kwargs": args.get("env_kwargs") or None,
                "gym_packages": ["terminal_entry"], "seed": args["seed"],
                "n_timesteps": args["total_timesteps"], "exported_from": str(model_dir),
                "terminal_entry_args": dict(args)}
    atomic_write_text(stats / "args.yml", yaml.safe_dump(zoo_args, sort_keys=False))
    norm = model_dir / "vecnormalize.json"
    if cfg.get("normalize"):
        if not norm.is_file():
            raise ScenarioError("MODEL", f"{str(model_dir)!r} was trained with normalize but has no "
                                         "vecnormalize.json")
        atomic_write_bytes(stats / "vecnormalize.pkl", zoo_statistics(norm, args.get("env_kwargs") or {}))
    return run


def zoo_statistics(path, env_kwargs: dict) -> bytes:
    """The project's vecnormalize.json as the pickled ``VecNormalize`` that
    Zoo's scripts load (they know no other format)."""
    import pickle
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize
    from terminal_entry.agents.model_files import read_statistics
    st = read_statistics(path)
    x = st.extra
    venv = make_vec_env(ENV_ID, n_envs=1, env_kwargs=env_kwargs)
    vn = VecNormalize(venv, norm_obs=st.norm_obs, norm_reward=bool(x.get("norm_reward", False)),
                      clip_obs=st.clip_obs, clip_reward=float(x.get("clip_reward", 10.0)),
                      gamma=float(x.get("gamma", 0.99)), epsilon=st.epsilon)
    vn.obs_rms.mean, vn.obs_rms.var = st.mean.copy(), st.var.copy()
    vn.obs_rms.count = float(x.get("obs_count", vn.obs_rms.count))
    r = x.get("ret_rms") or {}
    vn.ret_rms.mean = np.float64(r.get("mean", 0.0))
    vn.ret_rms.var = np.float64(r.get("var", 1.0))
    vn.ret_rms.count = float(r.get("count", vn.ret_rms.count))
    blob = pickle.dumps(vn)        # VecNormalize.__getstate__ leaves the environments out
    venv.close()
    return blob


def main(argv=None) -> int:
    """``python -m terminal_entry.training.zoo SCRIPT ARGS``: Zoo's SCRIPT with
    TerminalEntry-v0 registered."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0].startswith("-"):
        print("usage: python -m terminal_entry.training.zoo SCRIPT [ARGS] "
              "(SCRIPT: a module of rl_zoo3, e.g. record_video, enjoy, train)", file=sys.stderr)
        return 2
    import terminal_entry  # noqa: F401  (registers TerminalEntry-v0)
    script = argv[0].removeprefix("rl_zoo3.")
    sys.argv = [f"rl_zoo3.{script}", *argv[1:]]
    runpy.run_module(f"rl_zoo3.{script}", run_name="__main__", alter_sys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
