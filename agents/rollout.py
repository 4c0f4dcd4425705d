"""Fast batched rollouts: a controller on N given scenarios at once.

:func:`rollout` runs each scenario once, to its first termination, in the
native vector environment (``envs.vector.TerminalEntryVectorEnv``, one row
per scenario, ``reset(options={"scenarios": entries})``) with one batched
``predict`` per control step, and returns the per-scenario returns (and, on
request, the realized action / damper histories, e.g. to warm-start an
oracle). Independent of ``training``.

How rows end. ``DISABLED`` autoreset refuses any step once a row has ended,
so rows of different durations (an entry lasts (length + approach + rail) /
speed: 0.8 to 2.4 s over the default speeds) run in ``NEXT_STEP`` mode: a
row that has terminated is reset by the next step (to the environment's base
scenario, its action ignored) and everything it does after its first
termination is ignored. To waste little stepping on such rows the scenarios
are sorted by duration and run in chunks of similar length (``chunk`` rows
each); the result is the same for any chunking and order (each row is an
independent entry; tested).

Open-loop schedules: a controller with a ``predict_rows(observation, rows,
step)`` method (e.g. :class:`Schedule`) gets, instead of ``predict``, the
indices of the scenarios in the batch (into ``scenarios``) and the step
index, so it can play a per-scenario action sequence.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from terminal_entry.envs.scenarios import build_scenario

__all__ = ["rollout", "mean_return", "RolloutResult", "Schedule", "scenario_duration"]


@dataclass
class RolloutResult:
    """Per-scenario outcome, in the order of the scenarios given."""

    returns: np.ndarray                  # (n,) float64: the episode returns (= objective)
    steps: np.ndarray                    # (n,) int: control steps taken
    status: list                         # "rail_end" / "mouth_outside"
    summaries: list                      # the env's episode summary per scenario
    actions: list | None = None          # (steps,) float32 per scenario (record=True)
    dampers: list | None = None          # (steps,) damper coefficient at each step's end
    commands: list | None = None         # (steps,) damper command of each step
    contact_force: list | None = None    # (steps,) contact force at each step's end
    rewards: list | None = None          # (steps,) per-step rewards

    @property
    def mean(self) -> float:
        return float(np.mean(self.returns))


class Schedule:
    """An open-loop action schedule per scenario (for :func:`rollout`):
    ``schedules[i]`` is the action sequence of scenario ``i``; past its end the
    last action is held."""

    name = "schedule"
    requires = "sensors"

    def __init__(self, schedules):
        self.schedules = [np.asarray(s, dtype=np.float32).reshape(-1) for s in schedules]

    def bind(self, env):
        return self

    def predict_rows(self, observation, rows, step):
        out = np.empty((len(rows), 1), dtype=np.float32)
        for j, r in enumerate(rows):
            s = self.schedules[r]
            out[j, 0] = s[min(step, len(s) - 1)] if len(s) else 0.0
        return out


def scenario_duration(entry, params=None) -> float:
    """Seconds from t = 0 until the sheave leaves the rail, for one override dict."""
    return float(build_scenario(entry, params).t_end)


def rollout(controller, scenarios, *, env_kwargs: dict | None = None, chunk: int = 16,
            record: bool = False, venv_cache: dict | None = None) -> RolloutResult:
    """Run ``controller`` once on each scenario (list of override dicts, as
    ``envs.scenarios.suite`` gives) and return a :class:`RolloutResult`.

    ``env_kwargs``: arguments of the environment (``params``, ``observation``,
    ``actuator_tau``, ``sensor_noise`` ...; ``distribution`` is forced to
    None: every row plays its own override dict over ``params``). The
    controller is bound to that environment (``controller.bind(venv)``).
    ``chunk``: rows per vector environment (sorted by duration; any value gives
    the same numbers). ``record``: keep the per-step histories. With sensor
    noise the draws depend on the chunking (each row's generator is seeded by
    its position); without noise the result is exact and order-independent.
    """
    from terminal_entry.envs.vector import TerminalEntryVectorEnv

    scenarios = [dict(s) for s in scenarios]
    n = len(scenarios)
    if n == 0:
        raise ValueError("rollout: no scenarios")
    kw = dict(env_kwargs or {})
    kw["distribution"] = None
    params = kw.get("params")
    dur = np.array([scenario_duration(s, params) for s in scenarios])
    order = np.argsort(-dur, kind="stable")
    chunk = max(1, int(chunk))
    returns = np.zeros(n)
    steps = np.zeros(n, dtype=np.int64)
    status = [None] * n
    summaries = [None] * n
    hist = {k: [None] * n for k in ("actions", "dampers", "commands", "contact_force", "rewards")} \
        if record else None
    cache = venv_cache if venv_cache is not None else {}
    bound = False
    for c0 in range(0, n, chunk):
        rows = order[c0:c0 + chunk]
        m = len(rows)
        key = (m, tuple(sorted((k, repr(v)) for k, v in kw.items())))
        venv = cache.get(key)
        if venv is None:
            venv = TerminalEntryVectorEnv(m, autoreset_mode="NextStep", **kw)
            cache[key] = venv
        if not bound:
            controller.bind(venv)
            bound = True
        obs, _ = venv.reset(seed=0, options={"scenarios": [scenarios[r] for r in rows]})
        rows_aware = hasattr(controller, "predict_rows")
        state = controller.initial_state(m) if hasattr(controller, "initial_state") else None
        episode_start = np.ones(m, dtype=bool)
        alive = np.ones(m, dtype=bool)
        acc = np.zeros(m)
        k = 0
        if record:
            buf = {key_: [] for key_ in hist}
        while alive.any():
            if rows_aware:
                act = controller.predict_rows(obs, rows, k)
            else:
                act, state = controller.predict(obs, state=state, episode_start=episode_start,
                                                deterministic=True)
            act = np.asarray(act, dtype=np.float32).reshape(m, 1)
            obs, rew, term, trunc, info = venv.step(act)
            acc += np.where(alive, rew, 0.0)
            if record:
                buf["actions"].append(act[:, 0].copy())
                buf["dampers"].append(info["damper"].copy())
                buf["commands"].append(info["damper_command"].copy())
                buf["contact_force"].append(info["contact_force"].copy())
                buf["rewards"].append(np.asarray(rew, dtype=np.float64).copy())
            k += 1
            ended = alive & (term | trunc)
            for j in np.flatnonzero(ended):
                r = rows[j]
                returns[r] = acc[j]
                steps[r] = k
                status[r] = str(info["status"][j])
                summaries[r] = venv.row_summary(int(j))
            alive &= ~ended
            episode_start = np.zeros(m, dtype=bool)
        if record:
            stacked = {key_: np.stack(v, axis=1) for key_, v in buf.items()}
            for j, r in enumerate(rows):
                for key_, arr in stacked.items():
                    hist[key_][r] = arr[j, :steps[r]].copy()
    out = RolloutResult(returns=returns, steps=steps, status=status, summaries=summaries)
    if record:
        for key_, v in hist.items():
            setattr(out, key_, v)
    return out


def mean_return(controller, scenarios, **kwargs) -> float:
    """Mean return of :func:`rollout`."""
    return rollout(controller, scenarios, **kwargs).mean
