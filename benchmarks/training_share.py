"""The environment's share of PPO's (and optionally SAC's) training wall time.

Trains with the project's config (configs/ALGO.yml, its n_envs) for --timesteps
steps through the same wrappers as ``terminal-entry train`` (SB3VecEnv ->
VecMonitor -> VecNormalize), timing:

* env: ``SB3VecEnv.step_wait`` (the compiled batch step plus SB3's info dicts);
* wrappers: VecMonitor + VecNormalize around it;
* update: ``model.train()`` (gradient steps);
* the rest: policy inference during rollouts, buffers, callbacks.

    python benchmarks/training_share.py --algo ppo --timesteps 50000
    python benchmarks/training_share.py --algo sac --timesteps 5000
    python benchmarks/training_share.py --algo ppo --timesteps 32768 --pendulum --repeats 3

``--pendulum`` trains the same algorithm with the same hyperparameters (the
project's config, same number of rows, VecNormalize) on Gymnasium's
``Pendulum-v1`` (rows in a DummyVecEnv) in the same process, alternating with
TerminalEntry-v0 over ``--repeats`` rounds, and prints each round's ratio of
training steps/s (TerminalEntry-v0 / Pendulum-v1) and their range.

Prints a table and, with --json FILE, writes the figures (atomically).
"""
from __future__ import annotations

import argparse
import json
import time



def measure(algo: str, timesteps: int, n_envs: int | None, torch_threads: int, seed: int = 0) -> dict:
    import numba
    import torch
    from terminal_entry.training import train as T
    torch.set_num_threads(torch_threads)
    numba.set_num_threads(min(torch_threads, numba.config.NUMBA_NUM_THREADS))   # as terminal-entry train
    cfg = T.resolve_config(algo, T.load_config(algo), n_envs, timesteps)
    import tempfile
    from pathlib import Path
    tmp = Path(tempfile.mkdtemp(prefix="training_share."))
    env = T.make_training_env(cfg, seed, tmp / "monitor.csv")
    base = T._sb3_vecenv_of(env)
    clock = {"env": 0.0, "outer": 0.0, "train": 0.0, "env_calls": 0}
    inner = base.step_wait

    def timed_inner():
        t = time.perf_counter()
        out = inner()
        clock["env"] += time.perf_counter() - t
        clock["env_calls"] += 1
        return out
    base.step_wait = timed_inner
    outer = env.step

    def timed_outer(actions):
        t = time.perf_counter()
        out = outer(actions)
        clock["outer"] += time.perf_counter() - t
        return out
    env.step = timed_outer
    cls = T.algo_class(algo)
    model = cls(cfg.get("policy", "MlpPolicy"), env, seed=seed, device="cpu", **T.algorithm_kwargs(algo, cfg))
    train = model.train

    def timed_train(*a, **k):
        t = time.perf_counter()
        out = train(*a, **k)
        clock["train"] += time.perf_counter() - t
        return out
    model.train = timed_train
    # warm-up outside the clock (numba kernels, torch)
    model.learn(total_timesteps=min(timesteps, int(cfg["n_envs"]) * 8), reset_num_timesteps=True)
    for k in clock:
        clock[k] = 0 if k == "env_calls" else 0.0
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps, reset_num_timesteps=True)
    wall = time.perf_counter() - t0
    steps = model.num_timesteps
    env.close()
    return {"algo": algo, "n_envs": int(cfg["n_envs"]), "timesteps": int(steps), "wall_s": wall,
            "steps_per_s": steps / wall, "env_s": clock["env"], "env_share": clock["env"] / wall,
            "wrappers_s": clock["outer"] - clock["env"], "wrappers_share": (clock["outer"] - clock["env"]) / wall,
            "update_s": clock["train"], "update_share": clock["train"] / wall,
            "rest_share": 1 - (clock["outer"] + clock["train"]) / wall,
            "env_steps_per_s_inside": clock["env_calls"] * int(cfg["n_envs"]) / max(clock["env"], 1e-12),
            "torch_threads": torch_threads}


def pendulum_rate(algo: str, timesteps: int, n_envs: int | None, torch_threads: int, seed: int = 0) -> float:
    """Training steps/s of the same algorithm and hyperparameters on Pendulum-v1."""
    import numba
    import torch
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize
    from terminal_entry.training import train as T
    torch.set_num_threads(torch_threads)
    numba.set_num_threads(min(torch_threads, numba.config.NUMBA_NUM_THREADS))
    cfg = T.resolve_config(algo, T.load_config(algo), n_envs, timesteps)
    env = VecNormalize(make_vec_env("Pendulum-v1", n_envs=int(cfg["n_envs"]), seed=seed))
    model = T.algo_class(algo)(cfg.get("policy", "MlpPolicy"), env, seed=seed, device="cpu",
                               **T.algorithm_kwargs(algo, cfg))
    model.learn(total_timesteps=min(timesteps, int(cfg["n_envs"]) * 8), reset_num_timesteps=True)
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps, reset_num_timesteps=True)
    rate = model.num_timesteps / (time.perf_counter() - t0)
    env.close()
    return rate


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--algo", default="ppo", choices=("ppo", "sac", "td3", "a2c"))
    p.add_argument("--timesteps", type=int, default=50_000)
    p.add_argument("--n-envs", type=int, default=None)
    p.add_argument("--torch-threads", type=int, default=1)
    p.add_argument("--json", metavar="FILE")
    p.add_argument("--pendulum", action="store_true", help="compare with the same training on Pendulum-v1")
    p.add_argument("--repeats", type=int, default=1, help="alternating rounds (with --pendulum)")
    a = p.parse_args(argv)
    if a.pendulum:
        ratios = []
        for k in range(a.repeats):
            te = measure(a.algo, a.timesteps, a.n_envs, a.torch_threads)["steps_per_s"]
            pe = pendulum_rate(a.algo, a.timesteps, a.n_envs, a.torch_threads)
            ratios.append(te / pe)
            print(f"round {k + 1}: TerminalEntry-v0 {te:.0f} steps/s, Pendulum-v1 {pe:.0f} steps/s, "
                  f"ratio {te / pe:.3f}", flush=True)
        print(f"{a.algo} training steps/s, TerminalEntry-v0 / Pendulum-v1: {min(ratios):.3f} to "
              f"{max(ratios):.3f} over {len(ratios)} rounds")
        return 0
    r = measure(a.algo, a.timesteps, a.n_envs, a.torch_threads)
    print(f"{r['algo']} x{r['n_envs']} rows, {r['timesteps']} steps in {r['wall_s']:.1f} s "
          f"= {r['steps_per_s']:.0f} steps/s (torch threads {r['torch_threads']})")
    print(f"  environment (SB3VecEnv.step_wait) {r['env_s']:7.2f} s  {100 * r['env_share']:5.1f} %  "
          f"({r['env_steps_per_s_inside']:.0f} env steps/s inside)")
    print(f"  VecMonitor + VecNormalize         {r['wrappers_s']:7.2f} s  {100 * r['wrappers_share']:5.1f} %")
    print(f"  policy update (model.train)       {r['update_s']:7.2f} s  {100 * r['update_share']:5.1f} %")
    print(f"  rest (inference, buffers, loop)             {100 * r['rest_share']:5.1f} %")
    if a.json:
        from terminal_entry.training.train import atomic_write_text
        atomic_write_text(a.json, json.dumps(r, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
