"""Environment speed: TerminalEntry-v0 against Gymnasium's own environments,
measured in the same process (issue 3).

* single environment (``gymnasium.make``, its default wrappers, resets
  included) steps/s against ``Pendulum-v1`` (target >= 0.5x);
* the native vector environment at 1024 entries against Gymnasium's
  ``CartPoleVectorEnv`` at 1024 (target >= 0.03x), autoresets included;
* with ``--sb3``: the SB3 adapter of the native vector environment against
  ``SubprocVecEnv`` and ``DummyVecEnv`` over ``make_vec_env`` (env steps/s).

Each round measures the two side by side; the rates are the best of
``--repeats`` interleaved rounds (other load on the machine only ever slows a
round down) and the ratio is printed as the best and the range over the
rounds, by the wall clock and by the process's CPU time (robust to other
load; for the multi-threaded vector environment it counts all its threads,
so it shows the cost, not the parallel speed-up). Actions: the mid-range
command (0) or, with ``--random-actions``, uniform over the action range.

    python benchmarks/env_speed.py [--seconds 2] [--repeats 3] [--sb3]
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import gymnasium as gym  # noqa: E402

import terminal_entry  # noqa: E402,F401  (registers TerminalEntry-v0)


class Rate:
    """Steps per second by the wall clock and by this process's CPU time (the
    second is what other load on the machine cannot take away; for the
    multi-threaded vector environment it counts every thread)."""

    def __init__(self):
        self.w0, self.c0, self.n = time.perf_counter(), time.process_time(), 0

    def done(self, n, seconds):
        self.n = n
        return time.perf_counter() - self.w0 >= seconds

    def result(self, per=1):
        return (self.n * per / (time.perf_counter() - self.w0),
                self.n * per / max(time.process_time() - self.c0, 1e-9))


def rate_single(env, action, seconds):
    """Steps/s with resets; ``action``: one action, or rows cycled through."""
    env.reset(seed=0)
    n, r = 0, Rate()
    acts = action if action.ndim == 2 else action[None, :]
    while True:
        for k in range(100):
            _, _, term, trunc, _ = env.step(acts[(n + k) % len(acts)])
            if term or trunc:
                env.reset()
        n += 100
        if r.done(n, seconds):
            return r.result()


def rate_vector(venv, actions, seconds):
    venv.reset(seed=0)
    n, r = 0, Rate()
    while True:
        venv.step(actions)
        n += 1
        if r.done(n, seconds):
            return r.result()


def rate_sb3(venv, actions, seconds):
    venv.reset()
    n, r = 0, Rate()
    while True:
        venv.step(actions)
        n += 1
        if r.done(n, seconds):
            return r.result(venv.num_envs)


def best(fns, repeats):
    """Best (wall, cpu) rate of each function over interleaved rounds, and
    each round's (wall, cpu) ratio of the second function to the first."""
    out = [(0.0, 0.0)] * len(fns)
    ratios = []
    for _ in range(repeats):
        rnd = [f() for f in fns]
        for i, (w, c) in enumerate(rnd):
            out[i] = (max(out[i][0], w), max(out[i][1], c))
        ratios.append((rnd[-1][0] / rnd[0][0], rnd[-1][1] / rnd[0][1]))
    return out, ratios


def ratio_text(r, ratios, target):
    w = [x[0] for x in ratios]
    c = [x[1] for x in ratios]
    return (f"         ratio (target >= {target:g}) best {r[0]:.3g} (rounds {min(w):.3g} to {max(w):.3g}) wall, "
            f"{r[1]:.3g} ({min(c):.3g} to {max(c):.3g}) CPU")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="seconds per measurement round")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved rounds; the best counts")
    ap.add_argument("--num-envs", type=int, default=1024, help="vector width of both vector envs")
    ap.add_argument("--sb3", action="store_true", help="also compare SB3 vectorizations")
    ap.add_argument("--sb3-envs", type=int, nargs="+", default=[8, 64], help="widths of the SB3 comparison")
    ap.add_argument("--random-actions", action="store_true", help="uniform random commands instead of 0")
    args = ap.parse_args(argv)

    import numba
    print(f"CPU cores: {os.cpu_count()}, numba threads: {numba.get_num_threads()}, "
          f"gymnasium {gym.__version__}")

    # ---- single environment vs Pendulum-v1
    pend = gym.make("Pendulum-v1")
    te = gym.make("TerminalEntry-v0")
    a_p = np.array([0.5], np.float32)
    a_t = np.array([0.0], np.float32)
    if args.random_actions:
        rng = np.random.default_rng(0)
        a_t = rng.uniform(-1, 1, size=(4096, 1)).astype(np.float32)
    rate_single(te, a_t, 0.3)     # warm-up (compiled kernels load from the cache)
    rate_single(pend, a_p, 0.3)
    (r_pend, r_te), ratios = best([lambda: rate_single(pend, a_p, args.seconds),
                                   lambda: rate_single(te, a_t, args.seconds)], args.repeats)
    print(f"{'':34s}{'wall clock':>16s}{'CPU time':>16s}")
    print(f"single   Pendulum-v1             {r_pend[0]:12.0f}/s  {r_pend[1]:12.0f}/s")
    print(f"single   TerminalEntry-v0        {r_te[0]:12.0f}/s  {r_te[1]:12.0f}/s")
    print(ratio_text((r_te[0] / r_pend[0], r_te[1] / r_pend[1]), ratios, 0.5))

    # ---- vector environment vs CartPoleVectorEnv
    from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv
    from terminal_entry.envs.vector import TerminalEntryVectorEnv
    n = args.num_envs
    cp = CartPoleVectorEnv(num_envs=n)
    tv = TerminalEntryVectorEnv(n)
    a_cp = np.ones(n, dtype=np.int64)
    a_tv = np.zeros((n, 1), np.float32)
    if args.random_actions:
        a_tv = np.random.default_rng(0).uniform(-1, 1, size=(n, 1)).astype(np.float32)
    rate_vector(tv, a_tv, 0.5)
    rate_vector(cp, a_cp, 0.3)
    (r_cp, r_tv), ratios = best([lambda: rate_vector(cp, a_cp, args.seconds),
                                 lambda: rate_vector(tv, a_tv, args.seconds)], args.repeats)
    print(f"vector   CartPoleVectorEnv x{n:<5d}{r_cp[0]:12.1f}/s  {r_cp[1]:12.1f}/s   "
          f"({r_cp[0] * n:.0f} env steps/s)")
    print(f"vector   TerminalEntry x{n:<9d}{r_tv[0]:12.1f}/s  {r_tv[1]:12.1f}/s   "
          f"({r_tv[0] * n:.0f} env steps/s)")
    print(ratio_text((r_tv[0] / r_cp[0], r_tv[1] / r_cp[1]), ratios, 0.03))
    # where the time goes: the physics alone (one compiled call, the active
    # rows, no Python; rows that end are not reset, so count active rows)
    from terminal_entry.envs import core as C
    tv.reset(seed=0)
    act = np.ones(n, dtype=np.bool_)
    entry_steps, dt = 0, 0.0
    while dt < args.seconds:
        if not (tv._CODE == 0).any():
            tv.reset()
        active = act & (tv._CODE == 0)
        t0 = time.perf_counter()
        C.batch_step(tv._ROWS, tv._ACT, active, tv._CODE)
        dt += time.perf_counter() - t0
        entry_steps += int(active.sum())
    print(f"         (the compiled step kernel alone: {entry_steps / dt:10.0f} entry-steps/s; "
          f"{dt / entry_steps * 1e6 * numba.get_num_threads():.1f} us per entry-step per core)")

    # ---- SB3: native adapter vs SubprocVecEnv / DummyVecEnv
    if args.sb3:
        from stable_baselines3.common.env_util import make_vec_env
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
        from terminal_entry.envs.vector import SB3VecEnv
        for m in args.sb3_envs:
            acts = np.zeros((m, 1), np.float32)
            native = SB3VecEnv(m)
            dummy = make_vec_env("TerminalEntry-v0", n_envs=m, vec_env_cls=DummyVecEnv)
            sub = make_vec_env("TerminalEntry-v0", n_envs=m, vec_env_cls=SubprocVecEnv)
            for v in (native, dummy, sub):
                rate_sb3(v, acts, 0.3)
            ((rn, _), (rd, _), (rs, _)), _ = best([lambda: rate_sb3(native, acts, args.seconds),
                                              lambda: rate_sb3(dummy, acts, args.seconds),
                                              lambda: rate_sb3(sub, acts, args.seconds)], args.repeats)
            print(f"sb3 n={m:<5d} SB3VecEnv (native) {rn:10.0f}  DummyVecEnv {rd:10.0f}  "
                  f"SubprocVecEnv {rs:10.0f} env steps/s (wall)   native/subproc {rn / rs:.2f}x")
            for v in (native, dummy, sub):
                v.close()


if __name__ == "__main__":
    main()
