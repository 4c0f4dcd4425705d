"""The oracle: per-scenario optimal damping schedules (an estimate of the upper bound).

For one scenario (a suite entry: a dict of dotted overrides) the oracle knows
everything in advance and searches the open-loop schedule ``a_0 .. a_{n-1}``
(one action in [-1, 1] per control step, ~80-300 steps per entry) that
maximizes the episode return, which is deterministic given the schedule::

    R(a) = w_E * (E_0 - E_end) / E_ref - w_F * F_peak / F_ref

How the schedule is evaluated
-----------------------------
Candidate schedules run as rows of the environment's own arrays and compiled
per-entry step (:func:`envs.core.row_step`, which calls the simulator's
``advance``): the physics is not copied here. A row is the *complete* state of
an entry, so the base trajectory's row is snapshotted before every control
step and a candidate that differs from the base only from step k on starts
from snapshot k (bit-identical to a rollout from t = 0, and k steps cheaper).
One batch of rows is one compiled call (``numba.prange`` over rows).

Besides the return, each rollout records the largest contact force inside
every control step, ``m_k`` (over its physics substeps): the peak is
``max_k m_k`` exactly. (The driver reads it by zeroing the row's running
peak before each step and restoring the maximum afterwards; the running peak
feeds nothing in the dynamics, only the observation and the reward
bookkeeping, and the return is computed from the restored row.)

Where the schedule matters
--------------------------
Before the sheave first touches the trumpet the trumpet is at rest, so the
command acts only through the actuator lag (the coefficient at first contact);
once the sheave has passed the hinge (position s > 1, on the fixed rail)
the trumpet no longer touches it and the command has no effect at all on the
return (it counts the vehicle's and the tyre's energy, not the trumpet's).
The decision variables are therefore the steps of the *window*
``[c0 - LEAD, k_hinge]`` (``c0`` the step of first trumpet contact, the same
for every schedule; steps outside the window keep the warm start's values);
scenarios without trumpet contact have nothing to optimize.

Optimizer: sequential linear programming with a trust region
------------------------------------------------------------
The return is non-smooth (a running peak: at the optimum several force
maxima, e.g. the trumpet impact and the rail impact, are typically
equalized, a minimax corner where gradient methods stall). The oracle keeps
the max explicit, in epigraph form. At the current schedule x one batch of
``m + 1`` rows (forward differences, one row per window variable, each
started from its snapshot) gives the gradient of the energy term ``g`` and
the Jacobian ``J_k`` of every per-step force maximum ``f_k = w_F m_k / F_ref``.
The step ``d`` solves the linear program (SciPy ``linprog``, HiGHS)::

    max  g.d - z   s.t.  f_k + J_k.d <= z  (every k with f_k > 0),  z >= 0,
         |d_j| <= Delta,  -1 <= x_j + d_j <= 1

and is accepted when the true return improves; the trust radius ``Delta``
follows the ratio of actual to predicted improvement (x2 / x0.5 / x0.25).
Stops when the budget of environment steps is spent or Delta < ``min_radius``.
Only improvements are accepted and the best warm start is the start point, so
the result is at least as good as every warm start by construction. The
alternative ``method="lbfgs"`` runs SciPy's L-BFGS-B (bounds, the same
one-batch forward-difference gradients) on a smooth surrogate (the peak
replaced by a log-sum-exp of the ``f_k``), then the SLP polishes it on the
true return; ``benchmarks/oracle_suite.py --method`` compares them.
Measured on test-suite entries 0-19 at 150k steps each: SLP median gain
6.86 %, L-BFGS-B + polish 6.68 %, SLP equal or better on 14 of the 16
scenarios with trumpet contact and at about 60 % of the cost; restarting SLP
from the second-best warm start, or from other constants, lands within
+-0.1 % (local optima are close). Most of the gain comes in the first 25k
to 50k steps, hence the default budget of 60k steps per scenario.

Where the oracle gains nothing
------------------------------
On the ``test`` suite (``benchmarks/results/oracle/``) the gain exceeds
0.5 % on 54 % of the scenarios (median 2.95 %, upper quartile 10.3 %). The
rest: 21 % have no trumpet contact (the damper cannot act), and most others
are best at the hardest damper (``d_max``) throughout, a corner of the box
where every perturbation lowers the return (checked by SLP from other
constants and by random schedules over the window: none beats it).

Warm starts
-----------
Constant schedules (9 log-spaced coefficients over the damper range and the
scenario's passive coefficient) and, when ``agents.make_agent`` can build
them, the realized schedules of the baseline controllers (``WARM_SPECS``):
their episode is run on the scenario and the actions they took (clipped to
[-1, 1], i.e. the damper commands through the inverse action map) are
replayed (``scheduled-passive`` and ``mpc`` among them: so the oracle is at
least every baseline of the benchmarks on every scenario, by construction;
trained policies are no warm start, so against them it is only as good as
its search, which on the committed suites is within 1e-5; a benchmark that runs other variants, e.g. ``mpc:load=1``,
adds them to ``warm_specs``). Then a global search over bang-bang schedules
(:func:`global_search`: switching times between ``d_min`` and ``d_max``,
up to ``global_switches`` of them in the window, differential evolution
within ``global_steps`` environment steps): the local SLP below cannot
leave the basin of its start, and the optimal schedules are mostly
bang-bang. The best of all starts the local search; when that is one of the
starts version 2 added (``V2_STARTS``), the best of the others does too, and
the better result is kept: so the bound is at least the version-1 oracle's.

Using it (the evaluator)
------------------------
:class:`OracleController` needs the scenario before the episode::

    oracle = OracleController(env)               # same env settings as the evaluation env
    oracle.plan(entry)                           # optimize (or load from cache) BEFORE reset
    obs, info = env.reset(options=entry)         # env made with distribution=None (or
    state = None                                 # the entry overriding every drawn key)
    while True:
        action, state = oracle.predict(obs, state, episode_start=...)
        obs, r, term, trunc, info = env.step(action)
        ...

``plan`` takes one entry (single environment) or a list of entries (one per
row of a vector environment, row i replays schedule i). The step index is
the recurrent ``state`` (reset by ``state=None`` or ``episode_start``). At
the first step of an episode the observation is checked against the planned
scenario's initial observation, so a forgotten ``plan`` is an error, not a
silently wrong schedule. Schedules are cached on disk under
``models/oracle_cache/`` keyed by a hash of the scenario, the environment
settings and the optimizer settings; a cached schedule is replayed once on
load and replanned if its return no longer matches (physics changed).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from numba import njit, prange
from scipy.optimize import differential_evolution, linprog, minimize

from terminal_entry.envs import core as C
from terminal_entry.envs.physics import layout as Lo

ORACLE_VERSION = 3    # 2: the global bang-bang search and the scheduled-passive / mpc warm starts;
                      # 3: mpc (the warm start) with its load check
DEFAULT_CACHE_DIR = Path(__file__).resolve().parents[1] / "models" / "oracle_cache"
LEAD = 5               # window steps before the first trumpet contact (actuator lag 15 ms)
N_CONSTANT = 9         # log-spaced constant warm starts over the damper range
WARM_SPECS = ("best-passive", "asymmetric-passive", "balance", "force-limit", "skyhook", "scheduled-passive",
              "mpc")
V2_STARTS = ("bang-bang", "scheduled-passive") + tuple(s for s in WARM_SPECS if s.startswith("mpc"))
# ^ the warm starts versions 2 and 3 added (the local search also runs from the best of the others)


# --------------------------------------------------------------------------
# compiled rollout driver (calls the environment's own row_step; the row
# offsets are frozen into its cache: envs/core.py, "One row per entry")

@njit(cache=True)
def _return_of(row):
    aux = row[C.O_AUX:C.O_Y]
    ctl = row[C.O_CTL:C.O_STATS]
    stats = row[C.O_STATS:C.O_WORK]
    return (aux[C.A_WE] * (ctl[C.K_E0] - ctl[C.K_E]) / aux[C.A_EREF]
            - aux[C.A_WP] * stats[Lo.R_PEAK] / aux[C.A_FREF])


@njit(cache=True)
def _run_row(row, A, k0, snap, fmax):
    """Step one row from step k0 (its state) with the actions A[k0:] to the end.
    ``snap`` (n+1, ROW_SIZE) receives the row before each step (if it has
    rows); ``fmax[k]`` the largest contact force inside step k. Returns
    (code, steps taken)."""
    stats = row[C.O_STATS:C.O_WORK]
    ctl = row[C.O_CTL:C.O_STATS]
    n = A.shape[0]
    k = k0
    code = C.CODE_RUNNING
    while k < n:
        if snap.shape[0] > 0:
            snap[k, :] = row
        pk = stats[Lo.R_PEAK]
        tk = stats[Lo.R_T_PEAK]
        stats[Lo.R_PEAK] = 0.0
        code = C.row_step(row, A[k])
        m = stats[Lo.R_PEAK]
        fmax[k] = m
        if m <= pk:
            stats[Lo.R_PEAK] = pk
            stats[Lo.R_T_PEAK] = tk
        ctl[C.K_PEAK] = stats[Lo.R_PEAK]
        k += 1
        if code != C.CODE_RUNNING:
            break
    if snap.shape[0] > 0:
        snap[k, :] = row
    return code, k - k0


@njit(cache=True)
def _run_batch_row(b, SNAP, START, A, BASE_F, RET, F, CODE, NSTEP, empty):
    """Row b: start from SNAP[START[b]] with schedule A[b]; the forces of the
    steps before START[b] are the base's (BASE_F)."""
    row = SNAP[START[b]].copy()
    k0 = START[b]
    for k in range(k0):
        F[b, k] = BASE_F[k]
    code, ns = _run_row(row, A[b], k0, empty, F[b])
    CODE[b] = code
    NSTEP[b] = ns
    RET[b] = _return_of(row)


@njit(cache=True, parallel=True)
def _run_batch(SNAP, START, A, BASE_F, RET, F, CODE, NSTEP):
    """_run_batch_row over every row, in parallel."""
    empty = np.zeros((0, SNAP.shape[1]))
    for b in prange(A.shape[0]):
        _run_batch_row(b, SNAP, START, A, BASE_F, RET, F, CODE, NSTEP, empty)


@njit(cache=True)
def _run_batch_serial(SNAP, START, A, BASE_F, RET, F, CODE, NSTEP):
    """_run_batch_row over every row, on this thread (cheaper for few rows)."""
    empty = np.zeros((0, SNAP.shape[1]))
    for b in range(A.shape[0]):
        _run_batch_row(b, SNAP, START, A, BASE_F, RET, F, CODE, NSTEP, empty)


# --------------------------------------------------------------------------
# one scenario as an optimization problem

@dataclass
class Evaluation:
    ret: float              # the episode return (-inf if the rollout failed)
    energy: float           # energy term w_E * (E0 - E_end) / E_ref
    f: np.ndarray           # w_F * (largest contact force in step k) / F_ref
    code: int


def _f32(a):
    """Clip to [-1, 1] and round to float32 (what a float32 action carries)."""
    return np.clip(np.asarray(a, dtype=np.float64), -1.0, 1.0).astype(np.float32).astype(np.float64)


class ScheduleProblem:
    """Rollouts of schedules on one scenario, from the environment's row arrays.

    ``core``: an :class:`envs.core.EnvCore` (the environment's settings);
    ``entry``: dotted overrides (as ``reset(options=entry)``).
    """

    def __init__(self, core: C.EnvCore, entry: Mapping[str, Any]):
        self.core = core
        self.entry = dict(entry)
        self.scenario = core.scenario({}, self.entry)
        p, y0, aux = core.entry(self.scenario)
        row = np.zeros(C.ROW_SIZE)
        v = C.row_views(row)
        v["p"][:], v["y"][:], v["aux"][:] = p, y0, aux
        C.row_reset(row)
        self.row0 = row
        self.p = p
        self.aux = aux
        self.dmin, self.dmax = float(p[Lo.P_DMIN]), float(p[Lo.P_DMAX])
        dt = core.control_dt
        tend = float(p[Lo.P_TEND])
        self.n = int(math.ceil(tend / dt - 1e-9))          # control steps of the episode
        self.w_f = float(aux[C.A_WP] / aux[C.A_FREF])
        self.rollouts = 0
        self.env_steps = 0
        self._parallel = False
        # base trajectory (snapshots) for forward differences
        self.snap = np.zeros((self.n + 1, C.ROW_SIZE))
        self.base_a = None
        self.base_eval = None
        self._window()

    # -- geometry of the episode -----------------------------------------
    def _window(self):
        """First step with trumpet contact (schedule-independent: the trumpet is
        at rest until then) and the step in which the sheave passes the hinge."""
        a = np.full(self.n, self.action(float(self.p[Lo.P_D])))
        row = self.row0.copy()
        stats = row[C.O_STATS:C.O_WORK]
        c0 = -1
        k_hinge = self.n - 1
        p = self.p
        for k in range(self.n):
            code = C.row_step(row, a[k])
            t = row[C.O_CTL + C.K_T]
            if c0 < 0 and stats[Lo.R_CONTACT_TIME] > 0.0:
                c0 = k
            x = p[Lo.P_X0] + p[Lo.P_SPEED] * t
            if x >= 0.0 and k_hinge == self.n - 1:       # x = 0: the hinge (s = 1)
                k_hinge = k
            if code != C.CODE_RUNNING:
                break
        self.rollouts += 1
        self.env_steps += k + 1
        self.first_contact = c0
        self.hinge_step = k_hinge
        if c0 < 0:
            self.window = np.zeros(0, dtype=np.int64)
        else:
            self.window = np.arange(max(0, c0 - LEAD), k_hinge + 1, dtype=np.int64)

    def action(self, d: float) -> float:
        return float(np.clip(C.damper_to_action(float(d), self.dmin, self.dmax), -1.0, 1.0))

    # -- schedules <-> window variables --------------------------------------
    def expand(self, x: np.ndarray, a_full: np.ndarray) -> np.ndarray:
        """Full schedule: ``a_full`` with the window's steps set to x (rounded
        to float32, the action space's type, so that replaying it through the
        environment is exact)."""
        a = np.array(a_full, dtype=np.float64)
        if len(self.window):
            a[self.window] = x
        return _f32(a)

    # -- rollouts ------------------------------------------------------------
    def run(self, A: np.ndarray, start: np.ndarray | None = None):
        """Rows of schedules A (B, n) from snapshots ``start`` (default 0, the
        reset state). Returns (returns, energy terms, forces f (B, n), codes)."""
        A = np.ascontiguousarray(_f32(A))
        B = A.shape[0]
        if start is None:
            start = np.zeros(B, dtype=np.int64)
            snap = self.row0.reshape(1, -1)
            base_f = np.zeros(self.n)
        else:
            snap = self.snap
            base_f = self.base_eval.f / self.w_f if self.w_f > 0 else np.zeros(self.n)
        RET = np.empty(B)
        F = np.zeros((B, self.n))
        CODE = np.zeros(B, dtype=np.int64)
        NSTEP = np.zeros(B, dtype=np.int64)
        kern = _run_batch if (self._parallel and B >= 8) else _run_batch_serial
        kern(snap, np.asarray(start, dtype=np.int64), A, base_f, RET, F, CODE, NSTEP)
        self.rollouts += B
        self.env_steps += int(NSTEP.sum())
        bad = (CODE == C.CODE_NONFINITE) | (CODE == C.CODE_MOUTH)
        RET = np.where(bad, -np.inf, RET)
        Fn = F * self.w_f
        peak = Fn.max(axis=1)
        energy = RET + peak
        return RET, energy, Fn, CODE

    def set_base(self, a: np.ndarray) -> Evaluation:
        """Run schedule a from reset, storing the snapshots (base of the differences)."""
        a = np.ascontiguousarray(_f32(a))
        row = self.row0.copy()
        f = np.zeros(self.n)
        code, ns = _run_row(row, a, 0, self.snap, f)
        self.rollouts += 1
        self.env_steps += ns
        if code == C.CODE_RUNNING:
            raise RuntimeError(f"oracle: the episode did not end within {self.n} steps")
        ret = float(_return_of(row))
        if code in (C.CODE_NONFINITE, C.CODE_MOUTH):
            ret = -math.inf
        f = f * self.w_f
        ev = Evaluation(ret, ret + float(f.max()), f, int(code))
        self.base_a = a.copy()
        self.base_eval = ev
        return ev

    def differences(self, x: np.ndarray, eps: float):
        """Forward differences at the base (= expand(x)): one row per window
        variable, started from its snapshot. Returns (g_energy, J_f (n, m),
        h (signed steps))."""
        m = len(x)
        w = self.window
        A = np.repeat(self.base_a[None, :], m, axis=0)
        xb = self.base_a[w]
        up = xb + eps <= 1.0
        A[np.arange(m), w] = _f32(np.where(up, xb + eps, xb - eps))
        h = A[np.arange(m), w] - xb                    # the steps actually taken (float32 grid)
        start = w.copy()
        R, E, Fn, _ = self.run(A, start)
        base = self.base_eval
        g = (E - base.energy) / h
        J = (Fn - base.f[None, :]).T / h[None, :]
        ok = np.isfinite(R)
        g[~ok] = 0.0
        J[:, ~ok] = 0.0
        return g, J, h


# --------------------------------------------------------------------------
# optimizer settings and result

@dataclass
class OracleSettings:
    method: str = "slp"            # "slp" or "lbfgs" (L-BFGS-B on a surrogate, then SLP)
    budget_steps: int = 60_000     # environment control steps for the optimization (per scenario)
    eps: float = 1e-4              # forward-difference step (action units)
    radius: float = 0.25           # initial trust radius (action units, max-norm)
    min_radius: float = 1e-4
    max_iter: int = 400
    lse_temperature: float = 0.01  # surrogate: softness of the peak (return units)
    lbfgs_share: float = 0.5       # share of the budget for the surrogate stage
    global_switches: int = 4       # bang-bang search: switches d_min <-> d_max in the window (0: off)
    global_steps: int = 60_000     # its budget of environment steps (per scenario)
    global_popsize: int = 6        # differential evolution's population per variable
    warm_specs: tuple = WARM_SPECS

    def key(self) -> dict:
        d = asdict(self)
        d["warm_specs"] = list(self.warm_specs)
        return d


@dataclass
class OracleResult:
    schedule: np.ndarray
    ret: float
    warm_starts: dict               # name -> return
    best_warm: str
    best_warm_return: float
    rollouts: int
    env_steps: int
    wall_s: float
    iterations: int
    window: tuple                   # (first step, last step) of the optimized window
    n_steps: int
    history: list = field(default_factory=list)

    @property
    def gain(self) -> float:
        return self.ret - self.best_warm_return

    @property
    def gain_pct(self) -> float:
        return 100.0 * self.gain / max(abs(self.best_warm_return), 1e-12)

    def to_json(self) -> dict:
        return {"schedule": [float(v) for v in self.schedule], "ret": self.ret,
                "warm_starts": self.warm_starts, "best_warm": self.best_warm,
                "best_warm_return": self.best_warm_return, "rollouts": self.rollouts,
                "env_steps": self.env_steps, "wall_s": self.wall_s, "iterations": self.iterations,
                "window": list(self.window), "n_steps": self.n_steps}

    @classmethod
    def from_json(cls, d: dict) -> "OracleResult":
        return cls(np.asarray(d["schedule"], dtype=np.float64), float(d["ret"]), dict(d["warm_starts"]),
                   d["best_warm"], float(d["best_warm_return"]), int(d["rollouts"]), int(d["env_steps"]),
                   float(d["wall_s"]), int(d["iterations"]), tuple(d["window"]), int(d["n_steps"]))


# --------------------------------------------------------------------------
# warm starts

def env_kwargs_of(core: C.EnvCore) -> dict:
    """Arguments of a noise-free, full-observation environment with ``core``'s
    settings (where the warm-start controllers run)."""
    return {"params": core.base.data, "control_dt": core.control_dt, "actuator_tau": core.tau,
            "reward_weights": dict(core.weights), "reference_force": core.f_ref, "observation": "full"}


def controller_schedules(spec: str, entries: Sequence[Mapping], core: C.EnvCore):
    """The realized action schedules (float32 actions, one array per entry) of
    controller ``spec`` (``agents.make_agent``) on the entries, in a
    noise-free full-observation environment with ``core``'s settings (one
    batched :func:`agents.rollout.rollout`), or None if the controller cannot
    be built here (e.g. its tuned parameters do not exist yet)."""
    try:
        from terminal_entry.agents import make_agent
        from terminal_entry.agents.rollout import rollout
        from terminal_entry.envs.terminal_entry import TerminalEntryEnv
        kw = env_kwargs_of(core)
        agent = make_agent(spec, TerminalEntryEnv(distribution=None, **kw))
    except Exception:                      # not tuned yet, unknown name, agents/ incomplete
        return None
    res = rollout(agent, [dict(e) for e in entries], env_kwargs=kw, chunk=32, record=True)
    return [np.asarray(a, dtype=np.float64) for a in res.actions]


def _fit(s, n):
    a = np.empty(n)
    m = min(n, len(s))
    a[:m] = s[:m]
    a[m:] = s[m - 1] if m else 0.0
    return a


def warm_starts(problem: ScheduleProblem, settings: OracleSettings,
                controllers: Mapping | None = None) -> dict:
    """{name: full schedule} of the warm starts: the constants, then the
    controllers' realized schedules (``controllers``: {spec: schedule} already
    computed for this entry, else computed here for ``settings.warm_specs``)."""
    n = problem.n
    ws = {}
    for a in np.linspace(-1.0, 1.0, N_CONSTANT):
        d = C.action_to_damper(float(a), problem.dmin, problem.dmax)
        ws[f"constant:{d:.0f}"] = np.full(n, float(a))
    ws[f"passive:{problem.p[Lo.P_D]:.0f}"] = np.full(n, problem.action(float(problem.p[Lo.P_D])))
    if controllers is None:
        controllers = {}
        for spec in settings.warm_specs:
            s = controller_schedules(spec, [problem.entry], problem.core)
            if s is not None:
                controllers[spec] = s[0]
    for k, v in controllers.items():
        if v is not None:
            ws[k] = _fit(np.asarray(v, dtype=np.float64), n)
    return ws


# --------------------------------------------------------------------------
# the optimization

def _slp(problem: ScheduleProblem, x: np.ndarray, ev: Evaluation, settings: OracleSettings,
         budget_end: int, history: list, radius: float | None = None):
    """Trust-region sequential linear programming on the true return
    (epigraph of the peak). ``problem``'s base must be expand(x)."""
    delta = settings.radius if radius is None else radius
    m = len(x)
    it = 0
    while problem.env_steps < budget_end and delta >= settings.min_radius and it < settings.max_iter:
        it += 1
        g, J, _ = problem.differences(x, settings.eps)
        f = ev.f
        act = np.flatnonzero(f > 0.0)
        fmax = float(f.max()) if len(f) else 0.0
        # variables (d_1..d_m, z); minimize -g.d + z
        c = np.concatenate([-g, [1.0]])
        if len(act):
            A_ub = np.hstack([J[act], -np.ones((len(act), 1))])
            b_ub = -f[act]
        else:
            A_ub, b_ub = None, None
        lo = np.maximum(-delta, -1.0 - x)
        hi = np.minimum(delta, 1.0 - x)
        bounds = list(zip(lo, hi)) + [(0.0, None)]
        res = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
        if res.status != 0:
            delta *= 0.5
            continue
        d = res.x[:m]
        pred = float(g @ d - res.x[m] + fmax)          # model(d) - model(0)
        if pred <= 1e-12:
            break                                       # stationary for the linear model
        xn = np.clip(x + d, -1.0, 1.0)
        evn = problem.set_base(problem.expand(xn, problem.base_a))
        actual = evn.ret - ev.ret
        rho = actual / pred
        if actual > 0.0:
            x, ev = xn, evn
            if rho > 0.75 and np.max(np.abs(d)) > 0.9 * delta:
                delta = min(2.0 * delta, 2.0)
            elif rho < 0.25:
                delta *= 0.5
        else:
            problem.set_base(problem.expand(x, problem.base_a))   # back to x's snapshots
            delta *= 0.25 if rho < 0 else 0.5
        history.append((problem.env_steps, ev.ret, delta))
    return x, ev, it


class _Budget(Exception):
    pass


def _lbfgs(problem: ScheduleProblem, x: np.ndarray, ev: Evaluation, settings: OracleSettings,
           budget_end: int, history: list):
    """L-BFGS-B on the log-sum-exp surrogate of the return; returns the best
    point by the true return seen (and leaves the problem's base there)."""
    T = settings.lse_temperature
    best = [x.copy(), ev]
    a_tail = problem.base_a.copy()

    def surrogate(f):
        top = float(f.max())
        return top + T * math.log(np.exp((f - top) / T).sum())

    def fun(xv):
        xv = np.clip(xv, -1.0, 1.0)
        e = problem.set_base(problem.expand(xv, a_tail))
        if e.ret > best[1].ret:
            best[0], best[1] = xv.copy(), e
        history.append((problem.env_steps, best[1].ret, float("nan")))
        if not math.isfinite(e.ret):
            return 1e6, np.zeros_like(xv)
        g, J, _ = problem.differences(xv, settings.eps)
        w = np.exp((e.f - e.f.max()) / T)
        w /= w.sum()
        val = e.energy - surrogate(e.f)
        grad = g - w @ J
        if problem.env_steps >= budget_end:
            raise _Budget
        return -val, -grad

    try:
        minimize(fun, x, jac=True, method="L-BFGS-B", bounds=[(-1.0, 1.0)] * len(x),
                 options={"maxiter": settings.max_iter, "ftol": 1e-12, "gtol": 1e-9})
    except _Budget:
        pass
    xb, eb = best
    problem.set_base(problem.expand(xb, a_tail))
    return xb, eb


def bang_bang(problem: ScheduleProblem, z: np.ndarray) -> np.ndarray:
    """Schedules (S, n) of bang-bang points z (S, 1 + K) in [0, 1]: z[0] < 0.5
    starts at d_min, else d_max; z[1:] are the K switching times as fractions
    of the window (sorted; two at the same step cancel). Outside the window the
    level in force is held."""
    w = problem.window
    w0, m = int(w[0]), len(w)
    S, K = z.shape[0], z.shape[1] - 1
    sw = np.sort(np.floor(np.clip(z[:, 1:], 0.0, 1.0) * m).astype(np.int64), axis=1) + w0
    k = np.arange(problem.n)
    flips = (k[None, None, :] >= sw[:, :, None]).sum(axis=1) if K else np.zeros((S, problem.n), np.int64)
    high = (z[:, :1] >= 0.5) ^ (flips % 2 == 1)
    return np.where(high, 1.0, -1.0)


def global_search(problem: ScheduleProblem, settings: OracleSettings):
    """The best bang-bang schedule between d_min and d_max with up to
    ``global_switches`` switches in the window: SciPy's differential evolution
    (deterministic seed, one batch of rows per generation) within
    ``global_steps`` environment steps. Returns (schedule, return) or None."""
    K = int(settings.global_switches)
    if K <= 0 or not len(problem.window):
        return None
    best = [None, -math.inf]
    end = problem.env_steps + int(settings.global_steps)

    def f(Z):                              # vectorized: Z (1 + K, S)
        if problem.env_steps >= end:
            return np.full(Z.shape[1], -best[1])
        A = bang_bang(problem, Z.T)
        R, _, _, _ = problem.run(A)
        j = int(np.argmax(R))
        if R[j] > best[1]:
            best[0], best[1] = A[j].copy(), float(R[j])
        return -np.where(np.isfinite(R), R, -1e6)

    pop = max(5, int(settings.global_popsize)) * (K + 1)
    gens = max(1, int(settings.global_steps) // max(1, pop * problem.n) - 1)
    differential_evolution(f, [(0.0, 1.0)] * (K + 1), popsize=max(5, int(settings.global_popsize)),
                           maxiter=gens, seed=0, polish=False, vectorized=True, updating="deferred",
                           tol=0.0)
    return (best[0], best[1]) if best[0] is not None else None


def optimize_schedule(core: C.EnvCore, entry: Mapping, settings: OracleSettings | None = None,
                      controllers: Mapping | None = None, parallel: bool = False) -> OracleResult:
    """The oracle's schedule for one scenario (see the module docstring).
    ``controllers``: the warm-start controllers' realized schedules on this
    entry ({spec: actions}), if already computed (a batch for a whole suite:
    :func:`controller_schedules`); else computed here. ``parallel``: step
    batches on numba's threads (results are the same)."""
    settings = settings or OracleSettings()
    t0 = time.perf_counter()
    prob = ScheduleProblem(core, entry)
    prob._parallel = parallel
    ws = warm_starts(prob, settings, controllers)
    bb = global_search(prob, settings)
    if bb is not None:
        ws["bang-bang"] = bb[0]
    names = list(ws)
    A = np.stack([ws[k] for k in names])
    R, _, _, _ = prob.run(A)
    warm = {k: float(r) for k, r in zip(names, R)}
    ib = int(np.argmax(R))
    best_name, best_ret = names[ib], float(R[ib])
    a_best = A[ib].copy()
    history = [(prob.env_steps, best_ret, settings.radius)]
    it = 0
    ret = best_ret
    if settings.method not in ("slp", "lbfgs"):
        raise ValueError(f"method: expected 'slp' or 'lbfgs', got {settings.method!r}")
    # the local search from the best start and, when that is one of the
    # version-2 starts, from the best of the others too (the version-1 start:
    # its local optimum may be the better one), so the bound never falls
    # below the version-1 oracle's
    starts = [ib]
    old = [j for j, k in enumerate(names) if k not in V2_STARTS]
    if best_name in V2_STARTS and old:
        starts.append(max(old, key=lambda j: R[j]))
    if len(prob.window) and math.isfinite(best_ret):
        for j in starts:
            a0 = A[j].copy()
            budget_end = prob.env_steps + settings.budget_steps
            ev = prob.set_base(a0)
            x = a0[prob.window].copy()
            if settings.method == "lbfgs":
                x, ev = _lbfgs(prob, x, ev, settings,
                               prob.env_steps + int(settings.lbfgs_share * settings.budget_steps), history)
            x, ev, n_it = _slp(prob, x, ev, settings, budget_end, history)
            it += n_it
            if ev.ret > ret:
                a_best = prob.expand(x, a0)
                ret = ev.ret
    return OracleResult(a_best, float(ret), warm, best_name, best_ret, prob.rollouts, prob.env_steps,
                        time.perf_counter() - t0, it,
                        (int(prob.window[0]), int(prob.window[-1])) if len(prob.window) else (-1, -1),
                        prob.n, history)


# --------------------------------------------------------------------------
# the controller

def _core_of(env) -> C.EnvCore:
    if env is None:
        return C.EnvCore(distribution=None)
    from terminal_entry.agents.base import find_core
    core = find_core(env)
    if core is None:
        raise ValueError(f"oracle: expected a TerminalEntry-v0 environment (single, vector or SB3), "
                         f"got {type(env).__name__}")
    return core


def _tuned_fingerprint() -> str:
    """Hash of the tuned baselines' file (the controllers' warm starts depend on it)."""
    try:
        from terminal_entry.agents import TUNED_PATH
        return hashlib.sha256(Path(TUNED_PATH).read_bytes()).hexdigest()[:16]
    except Exception:
        return "none"


def settings_key(core: C.EnvCore) -> dict:
    """The environment settings a schedule depends on (the integrator's version
    too: a schedule optimized on other physics is not this one's optimum)."""
    from terminal_entry.envs.physics.step import INTEGRATOR_VERSION
    return {"base": core.base.data, "control_dt": core.control_dt, "actuator_tau": core.tau,
            "weights": dict(core.weights), "reference_force": core.f_ref,
            "integrator": INTEGRATOR_VERSION}


def cache_key(core: C.EnvCore, entry: Mapping, settings: OracleSettings) -> str:
    """sha256 (24 hex digits) of the scenario, the environment settings, the
    optimizer settings and the tuned controllers (the warm starts)."""
    blob = json.dumps({"version": ORACLE_VERSION, "entry": dict(entry), "env": settings_key(core),
                       "oracle": settings.key(), "tuned": _tuned_fingerprint()},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def parse_settings(arg: str | OracleSettings | None) -> OracleSettings:
    """OracleSettings from ``"budget_steps=50000,method=slp"`` (the ``oracle:...`` spec)."""
    if arg is None or isinstance(arg, OracleSettings):
        return arg or OracleSettings()
    st = OracleSettings()
    for part in (p.strip() for p in str(arg).split(",") if p.strip()):
        k, sep, v = part.partition("=")
        k = k.strip()
        if not sep or k not in OracleSettings.__dataclass_fields__ or k == "warm_specs":
            raise ValueError(f"agent 'oracle': expected key=value settings "
                             f"(keys: budget_steps, method, eps, radius, min_radius, max_iter, "
                             f"global_switches, global_steps, global_popsize), got {part!r}")
        cur = getattr(st, k)
        try:
            setattr(st, k, type(cur)(float(v) if isinstance(cur, int) else v) if not isinstance(cur, str) else v)
        except ValueError:
            raise ValueError(f"agent 'oracle': {k}={v!r} is not a valid value") from None
    return st


try:
    from terminal_entry.agents.base import Controller as _ControllerBase
except Exception:                          # agents.base not importable: a plain object
    _ControllerBase = object


class OracleController(_ControllerBase):
    """Replays the oracle's planned schedule; call :meth:`plan` before each
    episode's ``reset`` (module docstring). Needs full knowledge of the
    scenario (not of the observation: it runs on either observation mode).

    ``env``: the evaluation environment (single, vector or SB3; the schedule
    is optimized for its settings: parameter set, control step, actuator lag,
    reward weights, reference force). ``settings``: :class:`OracleSettings`
    or its ``key=value,...`` string. ``cache_dir``: None for no cache.
    """

    name = "oracle"
    requires = "sensors"
    needs_plan = True

    def __init__(self, env=None, settings: OracleSettings | str | None = None,
                 cache_dir: str | os.PathLike | None = DEFAULT_CACHE_DIR, verbose: bool = False):
        if _ControllerBase is not object:
            super().__init__()
        self.core = _core_of(env)
        if _ControllerBase is not object:
            self.bind(env if env is not None else self.core)
        self.settings = parse_settings(settings)
        self.cache_dir = Path(cache_dir) if cache_dir is not None else None
        self.verbose = verbose
        self.schedules: list[np.ndarray] = []
        self.results: list[OracleResult] = []
        self._obs0: list[np.ndarray] = []

    def bind(self, env):
        core = _core_of(env) if not isinstance(env, C.EnvCore) else env
        if settings_key(core) != settings_key(self.core):
            raise ValueError("oracle: bound to an environment with other settings than the one it plans for")
        if _ControllerBase is not object:
            super().bind(core)
        return self

    def params(self):
        return {"method": self.settings.method, "budget_steps": self.settings.budget_steps}

    def initial_state(self, n: int):
        return np.zeros(n, dtype=np.int64)

    # -- planning ------------------------------------------------------------
    def plan(self, entry):
        """Plan for one entry (a dict) or a list of entries (one per vector row).
        Returns the OracleResult (or their list)."""
        entries = [entry] if isinstance(entry, Mapping) else list(entry)
        results = [self._plan_one(e) for e in entries]
        self.results = results
        self.schedules = [r.schedule for r in results]
        self._obs0 = [self._initial_obs(e) for e in entries]
        return results[0] if isinstance(entry, Mapping) else results

    def _initial_obs(self, entry):
        if self.core.sensor_model:
            return None                   # noisy / delayed readings: no check
        s = self.core.scenario({}, dict(entry))
        p, y0, aux = self.core.entry(s)
        row = np.zeros(C.ROW_SIZE)
        v = C.row_views(row)
        v["p"][:], v["y"][:], v["aux"][:] = p, y0, aux
        C.row_reset(row)
        return row[C.O_OBS:C.O_OBS + self.core.obs_dim].astype(np.float32)

    def _cache_path(self, entry):
        if self.cache_dir is None:
            return None
        return self.cache_dir / f"{cache_key(self.core, entry, self.settings)}.json"

    def load_cached(self, entry) -> OracleResult | None:
        """The cached result for ``entry`` if present and still valid (its
        schedule replayed once reproduces its return), else None."""
        path = self._cache_path(entry)
        if path is None or not path.is_file():
            return None
        try:
            res = OracleResult.from_json(json.loads(path.read_text()))
            prob = ScheduleProblem(self.core, entry)
            if len(res.schedule) != prob.n:
                return None
            R, _, _, _ = prob.run(res.schedule[None, :])
        except (OSError, ValueError, KeyError, TypeError, IndexError):
            return None                       # corrupt: replan
        if abs(float(R[0]) - res.ret) > 1e-9 * max(1.0, abs(res.ret)):
            return None                       # stale (the physics changed): replan
        return res

    def store(self, entry, res: OracleResult):
        path = self._cache_path(entry)
        if path is None:
            return
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(json.dumps({**res.to_json(), "entry": dict(entry)}))
        os.replace(tmp, path)

    def _plan_one(self, entry, controllers=None) -> OracleResult:
        res = self.load_cached(entry)
        if res is not None:
            return res
        res = optimize_schedule(self.core, entry, self.settings, controllers)
        if self.verbose:
            print(f"oracle: {res.ret:.6f} (best warm start {res.best_warm} {res.best_warm_return:.6f}, "
                  f"gain {res.gain_pct:.2f} %), {res.rollouts} rollouts, {res.wall_s:.1f} s")
        self.store(entry, res)
        return res

    # -- acting --------------------------------------------------------------
    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """Action(s) of the planned schedule(s), float32 ``(1,)`` or ``(n, 1)``;
        ``state``: the step indices (one per row)."""
        if not self.schedules:
            raise RuntimeError("oracle: call plan(entry) before the episode (before reset)")
        obs = np.asarray(observation)
        single = obs.ndim == 1
        obs2 = obs.reshape(1, -1) if single else obs
        nb = obs2.shape[0]
        if nb != len(self.schedules):
            raise ValueError(f"oracle: {nb} observations but {len(self.schedules)} planned "
                             "schedules: plan one entry per environment row")
        k = np.zeros(nb, dtype=np.int64) if state is None else np.array(state, dtype=np.int64).reshape(nb)
        if episode_start is not None:
            m = np.asarray(episode_start, dtype=bool).reshape(-1)
            k = np.where(np.broadcast_to(m, (nb,)), 0, k)
        act = np.empty((nb, 1), dtype=np.float32)
        for i in range(nb):
            sched = self.schedules[i]
            o0 = self._obs0[i]
            if k[i] == 0 and o0 is not None and obs2.shape[1] == len(o0) \
                    and not np.allclose(obs2[i], o0, rtol=1e-5, atol=1e-6):
                raise RuntimeError("oracle: the episode's first observation is not the planned "
                                   "scenario's: call plan(entry) with the entry passed to reset")
            act[i, 0] = sched[min(k[i], len(sched) - 1)]
        return (act[0] if single else act), k + 1


__all__ = ["OracleController", "OracleSettings", "OracleResult", "ScheduleProblem",
           "optimize_schedule", "controller_schedules", "warm_starts", "cache_key", "env_kwargs_of"]
