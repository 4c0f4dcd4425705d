"""A load check around another controller (``shield:SPEC``).

Why: a learned policy trained for the mean return can buy energy with load
in the entries its training saw least (the fast, full, large-swing corner
of the envelope), and it cannot know the carrier's mass. ``mpc`` avoids
that with its load check; this applies the same check to another
controller's decisions, so the controller keeps its own actions wherever
the check passes and falls back to ``best-passive``'s coefficient where
they would add load or lose return.

Every ``replan`` control steps inside ``mpc``'s planning window (from
``lead`` steps before the sheave reaches the mouth until it passes the
hinge), the observed state is copied into ``mpc``'s plant model (the
environment's own ``row_step``; line speed observed, carrier mass not) under
three loads: the empty and the full carrier of the load range and its
middle. Under each, two rollouts run from that snapshot to the episode's
end: the wrapped controller closed loop (its first action the one it takes
on the real observation, then on the model's predicted observations), and
``best-passive``'s constant. The controller's action is applied until the
next check if, under every load, its rollout returns at least the passive
one's *and* its peak contact force is no higher; else ``best-passive``'s
action is. Outside the window the controller's own action is applied (it
cannot change the return there; before the mouth it only moves the
actuator, whose state the next check observes).

``loads=auto`` narrows the loads once the sheave has touched the trumpet:
``mpc``'s online load estimate (the one of ``mpc:mass=auto``: of five loads
across the range, the one whose model has predicted the observed state one
control step ahead best, summed over the steps with contact) and its
neighbours one grid step (a quarter of the range) to either side. Before
contact, and by default (``loads=range``), the three loads above. Like
``mpc:loads=auto`` it narrows them only while the estimate is trusted
(``floor=S``, default ``mpc``'s 0.05: its model loads, which scale the
carrier's inertia with its mass, explain the observed motion); otherwise
the three loads stand.

What it costs: 6 rollouts of the rest of the episode per check (the wrapped
controller's ``predict`` once per model step for 3 rows), no candidate
search; ``stats`` counts checks, failed checks, model steps and their wall
time.

What it promises, and what not: the check compares in the model, so on the
true plant the controller is no worse than best-passive only as far as the
model predicts it (its load is wrong inside the range, its state is the
observed one). Needs ``observation='full'`` (``mpc``'s model state).

A controller with memory (the plan-value policy that reads ``mpc``'s load
estimate) is wrapped if it can be played on as a memoryless function of
the model's observations, its memory held as at the check
(``rollout_actor(state_row)``: its load estimate is not updated inside a
rollout, where the model's load is fixed anyway). Its memory rides in the
shield's state after the shield's own columns and sees every real step,
and it is told the command the plant got (``applied``), so its estimate
predicts from best-passive's action where the check overrode it. A
controller with memory and no ``rollout_actor`` (``mpc``) is refused.

Spec: ``shield:SPEC`` with SPEC a controller spec as above
(``shield:learned``, ``shield:sb3:models/es_edges/TerminalEntry-v0_1/model.zip``);
``shield[replan=2]:learned`` sets the check's interval (default ``mpc``'s 4),
``shield[loads=auto]:learned`` the loads, ``shield[coarse=2]:learned`` the
model's steps (``agents.mpc``, "The model's steps").
"""
from __future__ import annotations

import time

import numpy as np

from terminal_entry.envs import core as C
from terminal_entry.envs.physics import layout as Lo

from .base import Controller, damper_actions
from .mpc import DEFAULTS as MPC_DEFAULTS
from .mpc import LOADS, MPC, S_PLAN, S_PLAN0, S_POS, _row_return, parse_coarse, parse_floor, step_count

__all__ = ["Shield", "parse_shield"]

DEFAULTS = {"replan": 4, "lead": 10, "loads": "range", "floor": MPC_DEFAULTS["floor"],
            "coarse": MPC_DEFAULTS["coarse"]}
# state columns: mpc's layout up to its plan (its step count S_STEP, last position
# S_POS, the load estimate's errors, last action and observation: loads=auto
# calls mpc's estimate on it), mpc's plan-start column holding the step of the
# last check, then the check's verdict (1: the controller's action)
S_CHECK, S_OK = S_PLAN0, S_PLAN
S_IN = S_OK + 1                # then the wrapped controller's memory, if it has one


def parse_shield(spec: str) -> tuple[dict, str]:
    """(settings, inner spec) of ``shield:SPEC`` / ``shield[replan=2,lead=10]:SPEC``
    (ValueError naming the key)."""
    head, sep, inner = spec.partition(":")
    head = head.strip()
    st = dict(DEFAULTS)
    if "[" in head:
        name, _, rest = head.partition("[")
        if not rest.endswith("]"):
            raise ValueError(f"agent 'shield': expected shield[key=value,...]:SPEC, got {spec!r}")
        for part in (p.strip() for p in rest[:-1].split(",") if p.strip()):
            k, eq, v = (x.strip() for x in part.partition("="))
            if not eq or k not in DEFAULTS:
                raise ValueError(f"agent 'shield': expected key=value settings (keys: {', '.join(DEFAULTS)}), "
                                 f"got {part!r}")
            if k == "loads":
                if v not in LOADS:
                    raise ValueError(f"agent 'shield': loads={v!r} is not valid (range or auto)")
                st[k] = v
                continue
            if k == "floor":
                st[k] = parse_floor("shield", v)
                continue
            if k == "coarse":
                st[k] = parse_coarse("shield", v)
                continue
            try:
                n = int(v)
            except ValueError:
                n = -1
            if n < {"replan": 1, "lead": 0}[k]:
                raise ValueError(f"agent 'shield': {k}={v!r} is not valid (replan >= 1, lead >= 0 control steps)")
            st[k] = n
    if not sep or not inner.strip():
        raise ValueError("agent 'shield': give the controller to check, shield:SPEC (e.g. shield:learned)")
    if inner.strip().partition(":")[0].strip().lower().startswith("shield"):
        raise ValueError("agent 'shield': a shield around a shield checks nothing more")
    return st, inner.strip()


class Shield(Controller):
    """``inner``'s actions where the load check passes, else best-passive's (module doc)."""

    requires = "full"
    state_size = S_OK + 1

    def __init__(self, inner: Controller, d_passive: float | None = None, settings: dict | None = None):
        super().__init__()
        self._act = None
        self.inner_state = int(getattr(inner, "state_size", 0) or 0)
        if (self.inner_state and not hasattr(inner, "rollout_actor")) or hasattr(inner, "predict_rows"):
            raise ValueError(f"agent 'shield': {inner.name} keeps a memory that its model rollouts cannot "
                             "hold (a memoryless controller, or one with rollout_actor)")
        self.state_size = S_IN + self.inner_state
        self.inner = inner
        self.settings = {**DEFAULTS, **(settings or {})}
        self.d_passive = d_passive
        self.name = f"shield:{inner.name}"
        self.stats = {"checks": 0, "checks_failed": 0, "model_steps": 0, "check_seconds": 0.0,
                      "control_steps": 0}

    def bind(self, env):
        super().bind(env)
        self.inner.bind(env)
        fast = getattr(self.inner, "numpy_actor", None)
        self._act = fast() if fast is not None else None
        # mpc's plant model, planning window and load range; its planner is not used
        self.model = MPC({"replan": self.settings["replan"], "lead": self.settings["lead"], "check": 0,
                          "floor": self.settings["floor"], "coarse": self.settings["coarse"]},
                         d_passive=self.d_passive).bind(env)
        self.d_passive = self.model.d_passive
        lo, hi = self.model.carrier_range
        self.loads = (lo, self.model.model_mass, hi)
        self.a_passive = float(damper_actions(self.d_passive, self.plant.d_min, self.plant.d_max))
        return self

    @property
    def band(self) -> float:
        """loads=auto: the estimate's neighbours lie this far [kg] to either side (mpc's grid step)."""
        return self.model.band

    def params(self):
        return {"inner": self.inner.name, "replan": self.settings["replan"], "lead": self.settings["lead"],
                "d_passive": float(self.d_passive), "loads": "/".join(f"{m:g}" for m in self.loads)
                + (" (before contact; then the estimate +- " f"{self.band:g})" if self.settings["loads"] == "auto"
                   else ""), "floor": self.settings["floor"]}

    def initial_state(self, n: int):
        st = np.zeros((n, self.state_size))
        st[:, S_POS] = -np.inf
        st[:, S_CHECK] = -1.0                      # no check yet
        st[:, S_OK] = 1.0
        if self.inner_state:
            st[:, S_IN:] = self.inner.initial_state(n)
        return st

    # -- the check ------------------------------------------------------------
    def _inner_actions(self, obs: np.ndarray) -> np.ndarray:
        if self._act is not None:
            return self._act(obs)
        a, _ = self.inner.predict(np.asarray(obs, dtype=np.float32), deterministic=True)
        return np.asarray(a, dtype=np.float64).reshape(-1)

    def check_loads(self, q, i: int, state) -> tuple:
        """The loads a check of row ``i`` rolls out under: :attr:`loads`, or with
        ``loads=auto`` once the sheave has touched the trumpet, mpc's online
        estimate and its neighbours one grid step away, within the range."""
        if self.settings["loads"] != "auto":
            return self.loads
        _, near = self.model.estimate_loads(q, i, state)
        return self.loads if near is None else near

    def passes(self, q, i: int, step: int, first_action: float, loads=None, actor=None) -> bool:
        """Whether the controller's rollouts from row ``i``'s observed state at
        control step ``step`` return at least best-passive's and peak no higher,
        under every load of ``loads`` (default :attr:`loads`; module doc).
        ``actor``: the controller's play on the model's observations (default
        its memoryless predict)."""
        t0 = time.perf_counter()
        rows, H = [], 1
        for m in (self.loads if loads is None else loads):
            row, n = self.model.model_row(q, i, step, m)
            rows += [row, row.copy()]
            H = max(H, n - step)
        R = np.stack(rows)                          # (2 x loads, ROW_SIZE): controller, passive per load
        mine = np.arange(0, len(R), 2)
        act = np.full(len(R), self.a_passive)
        act[mine] = first_action
        active = np.ones(len(R), dtype=np.bool_)
        code = np.zeros(len(R), dtype=np.int64)
        obs_dim = self.plant.obs_dim
        play = actor or self._inner_actions
        steps = 0
        for _ in range(H):
            C.batch_step_serial(R, act, active, code)
            steps += int(active.sum())
            active &= code == C.CODE_RUNNING
            if not active.any():
                break
            live = mine[active[mine]]
            if len(live):
                act[live] = play(R[live, C.O_OBS:C.O_OBS + obs_dim])
        ret = np.array([_row_return(r) for r in R])
        ret[(code == C.CODE_NONFINITE) | (code == C.CODE_MOUTH)] = -np.inf
        peak = R[:, C.O_STATS + Lo.R_PEAK]
        ok = bool(np.all(ret[mine] >= ret[mine + 1]) and np.all(peak[mine] <= peak[mine + 1]))
        self.stats["checks"] += 1
        self.stats["checks_failed"] += int(not ok)
        self.stats["model_steps"] += steps
        self.stats["check_seconds"] += time.perf_counter() - t0
        return ok

    # -- acting -------------------------------------------------------------------
    def predict_actions(self, q, state):
        if self.inner_state:                        # its memory sees every real step
            a, state[:, S_IN:] = self.inner.predict(q.raw, state=state[:, S_IN:])
            a = np.asarray(a, dtype=np.float64).reshape(-1)
        else:
            a = self._inner_actions(q.raw)
        auto = self.settings["loads"] == "auto"
        for i in range(q.n):
            k = step_count(self, state, i, q.position[i])
            loads = self.check_loads(q, i, state) if auto else None    # the estimate sees every step
            if self.model.replans_at(q, i):
                k0 = int(state[i, S_CHECK])
                if k0 < 0 or k - k0 >= self.settings["replan"]:
                    actor = self.inner.rollout_actor(state[i, S_IN:]) if self.inner_state else None
                    state[i, S_OK] = float(self.passes(q, i, k, float(a[i]), loads, actor))
                    state[i, S_CHECK] = k
                if not state[i, S_OK]:
                    a[i] = self.a_passive
            MPC.remember(q, i, state, k, a[i])      # loads=auto: what the next step's estimate predicts from
        if self.inner_state:
            state[:, S_IN:] = self.inner.applied(state[:, S_IN:], a)
        self.stats["control_steps"] += q.n
        return a, state
