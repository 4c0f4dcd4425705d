"""What the single and the vector environment share, written once.

* Compiled per-entry kernels (:func:`entry_step`, :func:`entry_reset`) that
  map the action to the damper command, advance the physics with
  :func:`envs.physics.step.advance` (the simulator's own integrator: there is
  no second copy of the equations), and write the reward terms and the
  normalized observation into preallocated arrays. :func:`batch_step` runs
  the same kernel over the rows of a batch (``numba.prange``). One compiled
  call per control step, for one entry or for N.
* :class:`EnvCore`: argument validation, spaces, scenario drawing, the sensor
  model (noise, delay) and the episode summary, all on arrays with one row per
  entry (the single environment is a batch of one).

No Gymnasium import here except the space classes.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np
from gymnasium import spaces
from numba import njit, prange

from .physics import layout as Lo
from .physics.chain import G as GRAVITY
from .physics.chain import (carrier_free_constants, initial_swing, linear_modes, modal_swing,
                            pack_chain, rope_compliant, vehicle_energy, with_carrier)
from .physics.contact import compliant_sample
from .physics.pack import initial_state, pack
from .physics.params import HANGERS, Scenario, ScenarioError, load_scenario
from .physics.run import run_summary
from .physics.numerics import step_limits
from .physics.step import WORK_SIZE, advance

# --------------------------------------------------------------------------
# constants of the environment

DESIGN_SWING = 0.2          # rad: the design swing that defines E_ref
DEFAULT_F_REF = 5.0e4       # N: reference contact force
DEFAULT_WEIGHTS = {"energy": 1.0, "peak": 1.0}
# optional reward terms, 0 unless asked for (and then only are they in EnvCore.weights,
# so that anything keyed on the weights, such as the oracle's caches, stays today's)
OPTIONAL_WEIGHTS = {"comfort": 0.0}
DEFAULT_CONTROL_DT = 0.01   # s
DEFAULT_TAU = 0.015         # s: actuator time constant

# observation normalization scales (fixed: the same for every scenario)
PHI_SCALE = 0.2             # rad, vehicle angles (the design swing)
RATE_SCALE = 1.0            # rad/s, vehicle rates
PHIT_SCALE = 0.02           # rad, trumpet angle
DPHIT_SCALE = 0.2           # rad/s, trumpet rate
SPEED_SCALE = 3.0           # m/s, line speed
OBS_LIMIT = 100.0           # every normalized channel is clipped to [-100, 100]

OBS_MODES = ("full", "sensors")
MODE_FULL = 0
MODE_SENSORS = 1
FULL_NAMES = ("phi_1", "phi_2", "phi_3", "dphi_1", "dphi_2", "dphi_3", "phi_T", "dphi_T",
              "position", "speed", "damper", "contact_force", "peak_contact_force",
              "hanger_rigid", "hanger_articulated", "hanger_double_articulated")
SENSOR_NAMES = ("phi_T", "dphi_T", "contact_force", "peak_contact_force", "position", "speed",
                "hanger_rigid", "hanger_articulated", "hanger_double_articulated")
N_MEASURED_SENSORS = 6      # the first 6 sensor channels are measured (noise, delay)

# aux vector (per entry, constant during an episode)
A_DT = 0            # control step
A_TAU = 1           # actuator time constant (0 ideal)
A_OUTDT = 2         # output.dt of the scenario (the simulator's sampling grid)
A_EREF = 3
A_FREF = 4
A_WE = 5            # energy weight
A_WP = 6            # peak weight
A_MODE = 7          # 0 full, 1 sensors
A_WC = 8            # comfort weight (0: no comfort term)
A_SIZE = 9

# control state (per entry)
K_T = 0             # time
K_D = 1             # actuator state: the damper coefficient now
K_STEP = 2          # control steps taken
K_E = 3             # E_vehicle + E_contact at the end of the last step
K_PEAK = 4          # running peak contact force at the end of the last step
K_CMD = 5           # last damper command
K_E0 = 6            # E_vehicle + E_contact at reset
K_ACC = 7           # running peak |a| at the passenger point at the end of the last step
K_SIZE = 8

# reward terms and step outputs (per entry)
T_REWARD = 0
T_ENERGY = 1        # reward term: w_E * energy removed / E_ref
T_PEAK = 2          # reward term: -w_F * peak rise / F_ref
T_DE = 3            # energy removed from the vehicle in the step [J]
T_DPEAK = 4         # rise of the running peak contact force in the step [N]
T_D = 5             # damper coefficient at the end of the step
T_DCMD = 6          # damper command of the step
T_FN = 7            # contact force at the end of the step
T_AY = 8            # carrier's lateral acceleration at the end of the step [m/s^2]
T_AZ = 9            # carrier's vertical acceleration there
T_COMFORT = 10      # reward term: -w_C * rise of the passenger point's peak |a| / g
T_DACC = 11         # that rise [m/s^2]
T_SIZE = 12

# step codes
CODE_RUNNING = 0
CODE_RAIL_END = 1       # terminated: the sheave left the rail
CODE_MOUTH = 2          # terminated: the sheave reached the mouth behind a lip
CODE_NONFINITE = 3      # the state blew up (the caller raises)

STATUS_NAMES = {CODE_RUNNING: "running", CODE_RAIL_END: "rail_end", CODE_MOUTH: "mouth_outside",
                CODE_NONFINITE: "nonfinite"}


# --------------------------------------------------------------------------
# compiled kernels

@njit(cache=True)
def action_to_damper(a, dmin, dmax):
    """Action in [-1, 1] (clipped) -> damper coefficient, logarithmically:
    d = dmin * (dmax/dmin)^((a + 1)/2)."""
    if a <= -1.0:
        return dmin
    if a >= 1.0:
        return dmax
    return dmin * math.exp(0.5 * (a + 1.0) * math.log(dmax / dmin))


@njit(cache=True)
def damper_to_action(d, dmin, dmax):
    """Inverse of :func:`action_to_damper` (the damper channel of the observation)."""
    return 2.0 * math.log(d / dmin) / math.log(dmax / dmin) - 1.0


@njit(cache=True)
def observe(p, aux, y, ctl, cs, stats, out):
    """The normalized observation (float64) of one entry, written into ``out``."""
    nb = int(p[Lo.P_NB])
    L = p[Lo.P_LEN]
    fref = aux[A_FREF]
    x = p[Lo.P_X0] + p[Lo.P_SPEED] * ctl[K_T]
    position = (x + L) / L
    speed = p[Lo.P_SPEED] / SPEED_SCALE
    if aux[A_MODE] == MODE_FULL:
        for i in range(3):
            out[i] = y[Lo.S_PHI + i] / PHI_SCALE if i < nb else 0.0
            out[3 + i] = y[Lo.S_DPHI + i] / RATE_SCALE if i < nb else 0.0
        out[6] = y[Lo.S_PHIT] / PHIT_SCALE
        out[7] = y[Lo.S_DPHIT] / DPHIT_SCALE
        out[8] = position
        out[9] = speed
        out[10] = damper_to_action(ctl[K_D], p[Lo.P_DMIN], p[Lo.P_DMAX])
        out[11] = cs[Lo.C_FN] / fref
        out[12] = stats[Lo.R_PEAK] / fref
        o = 13
    else:
        out[0] = y[Lo.S_PHIT] / PHIT_SCALE
        out[1] = y[Lo.S_DPHIT] / DPHIT_SCALE
        out[2] = cs[Lo.C_FN] / fref
        out[3] = stats[Lo.R_PEAK] / fref
        out[4] = position
        out[5] = speed
        o = 6
    for i in range(o):
        if out[i] > OBS_LIMIT:
            out[i] = OBS_LIMIT
        elif out[i] < -OBS_LIMIT:
            out[i] = -OBS_LIMIT
    for i in range(3):
        out[o + i] = 1.0 if nb == i + 1 else 0.0


@njit(cache=True)
def entry_reset(p, aux, y, ctl, stats, cs, obs):
    """Start an episode: y holds the initial state; the actuator starts at the
    scenario's passive coefficient."""
    for i in range(stats.shape[0]):
        stats[i] = 0.0
    compliant_sample(p, 0.0, y, cs)
    e = vehicle_energy(p, y) + cs[Lo.C_ECON]
    ctl[K_T] = 0.0
    ctl[K_D] = p[Lo.P_D]
    ctl[K_STEP] = 0.0
    ctl[K_E] = e
    ctl[K_PEAK] = 0.0
    ctl[K_CMD] = p[Lo.P_D]
    ctl[K_E0] = e
    ctl[K_ACC] = 0.0
    observe(p, aux, y, ctl, cs, stats, obs)


@njit(cache=True)
def entry_step(p, aux, y, ctl, stats, work, last, cs, a, obs, terms):
    """One control step of one entry. ``a``: the finite action (clipped here).

    The step ends at (k+1)*control_dt, or at t_end on the last step, which
    is laid on the simulator's output grid (it stops at the last output sample
    before t_end, then at t_end) as run.simulate's last rows are. Returns a
    CODE_*.
    """
    dmin = p[Lo.P_DMIN]
    dmax = p[Lo.P_DMAX]
    dcmd = action_to_damper(a, dmin, dmax)
    dt = aux[A_DT]
    tau = aux[A_TAU]
    tend = p[Lo.P_TEND]
    t = ctl[K_T]
    d = ctl[K_D]
    t_stop = (ctl[K_STEP] + 1.0) * dt
    final = t_stop >= tend - 1e-9 * dt
    status = Lo.OK
    if final:
        odt = aux[A_OUTDT]
        n_out = math.floor(tend / odt + 1e-9)
        t_out = n_out * odt
        if t_out > t + 1e-9 * odt and tend - t_out > 1e-9 * odt:
            status, t1, d = advance(p, t, y, d, dcmd, tau, t_out, stats, work, last)
            if status == Lo.OK:
                t = t_out
        t_stop = tend
    if status == Lo.OK:
        status, t1, d = advance(p, t, y, d, dcmd, tau, t_stop, stats, work, last)
        t = t_stop if status == Lo.OK else t1
    if status == Lo.NONFINITE:
        ctl[K_T] = last[Lo.S_SIZE]
        return CODE_NONFINITE
    ctl[K_T] = t
    ctl[K_D] = d
    ctl[K_CMD] = dcmd
    ctl[K_STEP] += 1.0
    compliant_sample(p, t, y, cs)
    e = vehicle_energy(p, y, t) + cs[Lo.C_ECON]
    peak = stats[Lo.R_PEAK]
    de = ctl[K_E] - e
    dpeak = peak - ctl[K_PEAK]
    r_e = aux[A_WE] * de / aux[A_EREF]
    r_p = -aux[A_WP] * dpeak / aux[A_FREF]
    terms[T_REWARD] = r_e + r_p
    # the comfort term: the rise of the passenger point's peak |a| in the step, in g
    acc_peak = stats[Lo.R_MAX_A_P]
    dacc = acc_peak - ctl[K_ACC]
    r_c = 0.0
    if aux[A_WC] != 0.0:        # added only when weighted: today's rewards bit for bit
        r_c = -aux[A_WC] * dacc / GRAVITY
        terms[T_REWARD] += r_c
    a4 = work[WORK_SIZE - 4:WORK_SIZE]     # advance leaves its end state's accelerations here
    terms[T_AY] = a4[0]
    terms[T_AZ] = a4[1]
    terms[T_COMFORT] = r_c
    terms[T_DACC] = dacc
    ctl[K_ACC] = acc_peak
    terms[T_ENERGY] = r_e
    terms[T_PEAK] = r_p
    terms[T_DE] = de
    terms[T_DPEAK] = dpeak
    terms[T_D] = d
    terms[T_DCMD] = dcmd
    terms[T_FN] = cs[Lo.C_FN]
    ctl[K_E] = e
    ctl[K_PEAK] = peak
    observe(p, aux, y, ctl, cs, stats, obs)
    if status == Lo.MOUTH_OUTSIDE:
        return CODE_MOUTH
    return CODE_RAIL_END if final else CODE_RUNNING


# One row per entry holds all its arrays back to back, so that a step is one
# compiled call with two arguments (the dispatch cost grows with the number
# of arguments) and a batch is one 2-D array. The offsets are frozen into the
# compiled kernels; physics/kernel_cache.py makes numba's cache of every
# kernel follow the layout's file too.
OBS_MAX = max(len(FULL_NAMES), len(SENSOR_NAMES))
O_P = 0
O_AUX = O_P + Lo.P_SIZE
O_Y = O_AUX + A_SIZE
O_CTL = O_Y + Lo.S_SIZE
O_STATS = O_CTL + K_SIZE
O_WORK = O_STATS + Lo.R_SIZE
O_LAST = O_WORK + WORK_SIZE
O_CS = O_LAST + Lo.S_SIZE + 1
O_OBS = O_CS + Lo.C_SIZE
O_TERMS = O_OBS + OBS_MAX
ROW_SIZE = O_TERMS + T_SIZE
ROW_BLOCKS = {"p": (O_P, O_AUX), "aux": (O_AUX, O_Y), "y": (O_Y, O_CTL), "ctl": (O_CTL, O_STATS),
              "stats": (O_STATS, O_WORK), "work": (O_WORK, O_LAST), "last": (O_LAST, O_CS),
              "cs": (O_CS, O_OBS), "obs": (O_OBS, O_TERMS), "terms": (O_TERMS, ROW_SIZE)}


def row_views(rows: np.ndarray) -> dict:
    """Named views of the blocks of a (n, ROW_SIZE) array (1-D views for n = 1
    given as a 1-D row)."""
    return {k: rows[..., a:b] for k, (a, b) in ROW_BLOCKS.items()}


@njit(cache=True)
def row_reset(row):
    """entry_reset on one entry's row."""
    entry_reset(row[O_P:O_AUX], row[O_AUX:O_Y], row[O_Y:O_CTL], row[O_CTL:O_STATS],
                row[O_STATS:O_WORK], row[O_CS:O_OBS], row[O_OBS:O_TERMS])


@njit(cache=True)
def row_step(row, a):
    """entry_step on one entry's row."""
    return entry_step(row[O_P:O_AUX], row[O_AUX:O_Y], row[O_Y:O_CTL], row[O_CTL:O_STATS],
                      row[O_STATS:O_WORK], row[O_WORK:O_LAST], row[O_LAST:O_CS], row[O_CS:O_OBS],
                      a, row[O_OBS:O_TERMS], row[O_TERMS:ROW_SIZE])


@njit(cache=True, parallel=True)
def batch_step(ROWS, ACT, ACTIVE, CODE):
    """row_step over the active rows of a batch, in parallel (numba threads)."""
    for b in prange(ROWS.shape[0]):
        if ACTIVE[b]:
            CODE[b] = row_step(ROWS[b], ACT[b])


@njit(cache=True)
def batch_step_serial(ROWS, ACT, ACTIVE, CODE):
    """batch_step on one thread (small batches: no thread start-up)."""
    for b in range(ROWS.shape[0]):
        if ACTIVE[b]:
            CODE[b] = row_step(ROWS[b], ACT[b])


# --------------------------------------------------------------------------
# Python side, shared by both environments

_EREF_CACHE: dict = {}


def reference_energy(s: Scenario, p: np.ndarray) -> float:
    """E_ref: the vehicle's energy (E_vehicle, exact, nonlinear) at the 0.2 rad
    design swing of its lowest mode, at the outermost position (phase 0)."""
    veh = s.data["vehicle"]
    key = repr(veh)
    e = _EREF_CACHE.get(key)
    if e is None:
        phi, dphi = initial_swing(veh, {"amplitude": DESIGN_SWING, "phase": 0.0})
        y = np.zeros(Lo.S_SIZE)
        y[Lo.S_PHI:Lo.S_PHI + len(phi)] = phi
        y[Lo.S_DPHI:Lo.S_DPHI + len(phi)] = dphi
        e = float(vehicle_energy(p, y))
        if len(_EREF_CACHE) > 256:
            _EREF_CACHE.clear()
        _EREF_CACHE[key] = e
    return e


def _float_arg(name, v, *, positive=False, nonneg=False):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
        raise ValueError(f"{name}: expected a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {v!r}")
    if positive and v <= 0.0:
        raise ValueError(f"{name}: must be > 0, got {v:g}")
    if nonneg and v < 0.0:
        raise ValueError(f"{name}: must be >= 0, got {v:g}")
    return v


def _is_multiple(a, b):
    r = a / b
    return abs(r - round(r)) <= 1e-9 * max(1.0, r) and round(r) >= 1


class EnvCore:
    """Validated configuration and the array-level logic of both environments.

    Arguments are those of :class:`envs.terminal_entry.TerminalEntryEnv`.
    """

    def __init__(self, params=None, distribution="default", control_dt=DEFAULT_CONTROL_DT,
                 actuator_tau=DEFAULT_TAU, observation="full", sensor_noise=0.0, sensor_delay=0.0,
                 reward_weights=None, reference_force=DEFAULT_F_REF, action="continuous"):
        try:
            self.base = load_scenario(params)
        except ScenarioError as e:
            if e.key == "params":
                raise
            raise ScenarioError(f"params.{e.key}" if e.key else "params", e.reason) from None
        if self.base.data["contact"]["model"] != "compliant":
            raise ScenarioError("params.contact.model",
                                "the environment integrates the compliant contact model; got 'rigid'")
        self.control_dt = _float_arg("control_dt", control_dt, positive=True)
        self.tau = _float_arg("actuator_tau", actuator_tau, nonneg=True)
        if observation not in OBS_MODES:
            raise ValueError(f"observation: unknown mode {observation!r}; expected one of {', '.join(OBS_MODES)}")
        self.mode = observation
        self.obs_names = FULL_NAMES if observation == "full" else SENSOR_NAMES
        self.obs_dim = len(self.obs_names)
        # sensor model
        noise = np.asarray(sensor_noise, dtype=float)
        if noise.ndim > 1 or (noise.ndim == 1 and noise.shape[0] != N_MEASURED_SENSORS) \
                or not np.all(np.isfinite(noise)) or np.any(noise < 0):
            raise ValueError(f"sensor_noise: expected a number >= 0 or {N_MEASURED_SENSORS} of them "
                             f"(std in observation units of {', '.join(SENSOR_NAMES[:N_MEASURED_SENSORS])}), "
                             f"got {sensor_noise!r}")
        self.noise = np.broadcast_to(noise, (N_MEASURED_SENSORS,)).copy()
        delay = _float_arg("sensor_delay", sensor_delay, nonneg=True)
        if delay > 0.0 and not _is_multiple(delay, self.control_dt):
            raise ValueError(f"sensor_delay: must be a whole number of control steps "
                             f"({self.control_dt:g} s), got {delay:g}")
        self.delay_steps = int(round(delay / self.control_dt))
        if observation != "sensors" and (self.delay_steps > 0 or np.any(self.noise > 0)):
            key = "sensor_noise" if np.any(self.noise > 0) else "sensor_delay"
            raise ValueError(f"{key}: sensor noise and delay apply to observation='sensors' only")
        self.noisy = bool(np.any(self.noise > 0))
        self.sensor_model = self.delay_steps > 0 or self.noisy
        # reward
        w = dict(DEFAULT_WEIGHTS)
        known = ", ".join([*DEFAULT_WEIGHTS, *OPTIONAL_WEIGHTS])
        if reward_weights is not None:
            if not isinstance(reward_weights, Mapping):
                raise ValueError(f"reward_weights: expected a mapping with keys {known}, got {reward_weights!r}")
            for k, v in reward_weights.items():
                if k not in DEFAULT_WEIGHTS and k not in OPTIONAL_WEIGHTS:
                    raise ValueError(f"reward_weights.{k}: unknown weight (known: {known})")
                w[k] = _float_arg(f"reward_weights.{k}", v, nonneg=True)
                if k in OPTIONAL_WEIGHTS and w[k] == OPTIONAL_WEIGHTS[k]:
                    del w[k]
        self.weights = w
        self.f_ref = _float_arg("reference_force", reference_force, positive=True)
        self._base_entry = None
        self._fast = None
        # scenario distribution
        self.distribution = distribution
        self._params = params
        self._sampler = self._make_sampler(distribution, params)
        # spaces
        self.action = action
        self.levels = action_levels(action)
        if self.levels is None:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(len(self.levels))
        low = np.full(self.obs_dim, -OBS_LIMIT, dtype=np.float32)
        high = np.full(self.obs_dim, OBS_LIMIT, dtype=np.float32)
        for name in ("contact_force", "peak_contact_force", "speed"):
            low[self.obs_names.index(name)] = 0.0
        low[-3:] = 0.0
        high[-3:] = 1.0
        if observation == "full":
            low[10], high[10] = -1.0, 1.0
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self._low = low.astype(np.float64)
        self._high = high.astype(np.float64)

    def discrete_actions(self, k: np.ndarray, rows: np.ndarray, single: bool = False) -> np.ndarray:
        """The continuous actions (float64) of discrete actions ``k`` (one per
        row); only ``rows`` (a bool mask) are checked, the others give 0.
        A non-integer or out-of-range action raises ValueError naming the rows."""
        k = np.asarray(k, dtype=np.float64)
        n = len(self.levels)
        bad = rows & ~((k == np.floor(k)) & (k >= 0) & (k < n))
        if bad.any():
            r = np.flatnonzero(bad)
            if single:
                raise ValueError(f"action: expected an integer 0 to {n - 1} (action={self.action!r}), "
                                 f"got {k[0]!r}")
            raise ValueError(f"actions: expected integers 0 to {n - 1} (action={self.action!r}); rows "
                             f"{r.tolist()} got {k[r].tolist()}")
        return np.where(rows, self.levels[np.where(rows, k, 0).astype(np.int64)], 0.0)

    # -- validation ------------------------------------------------------
    def _make_sampler(self, dist, params):
        if dist is None:
            return None
        from . import scenarios as sc
        if isinstance(dist, str) and (dist == "default" or dist in sc.DISTRIBUTIONS):
            dist = sc.distribution(dist)
        if isinstance(dist, str):
            # a suite's entries; "suite:NAME" for a suite named like a distribution ("suite:envelope")
            name = dist[len("suite:"):] if dist.startswith("suite:") else dist
            base = params if (params is None or isinstance(params, str)) else self.base
            try:
                entries = list(sc.suite(name, base))
            except ScenarioError as e:
                raise ScenarioError(f"distribution.{e.key}" if e.key else "distribution", e.reason) from None
            if not entries:
                raise ValueError(f"distribution: suite {dist!r} is empty")
            return ("suite", entries)
        if isinstance(dist, Mapping):
            try:
                dist = sc.ScenarioDistribution.from_dict(dist)
            except ScenarioError as e:
                raise ScenarioError(f"distribution.{e.key}" if e.key else "distribution", e.reason) from None
        if not isinstance(dist, sc.ScenarioDistribution):
            raise ValueError(f"distribution: expected None, 'default', a distribution or suite name, a mapping of ranges "
                             f"or a ScenarioDistribution, got {type(dist).__name__}")
        try:
            dist.validate(self.base)
        except ScenarioError as e:
            raise ScenarioError(f"distribution.{e.key}" if e.key else "distribution", e.reason) from None
        return ("dist", dist)

    # -- scenarios -------------------------------------------------------
    def draw(self, rng: np.random.Generator, options: Mapping | None = None) -> dict:
        """Dotted overrides of the next episode's scenario, drawn with ``rng``
        (may carry ``"params"``: the parameter set they apply to) from the
        environment's distribution, or from ``options["distribution"]`` (any
        value the ``distribution`` argument takes) for this episode."""
        sampler = self._sampler
        if isinstance(options, Mapping) and "distribution" in options:
            sampler = self._option_sampler(options["distribution"])
        if sampler is None:
            return {}
        kind, obj = sampler
        if kind == "suite":
            return dict(obj[int(rng.integers(len(obj)))])
        return obj.sample(rng, self.base)

    def _option_sampler(self, dist):
        # names (and None) are resolved once per environment; ranges every time
        cache = self.__dict__.setdefault("_option_samplers", {})
        named = dist is None or isinstance(dist, str)
        if named and dist in cache:
            return cache[dist]
        try:
            sampler = self._make_sampler(dist, self._params)
        except (ScenarioError, ValueError) as e:
            k, reason = (e.key, e.reason) if isinstance(e, ScenarioError) else ("distribution", str(e))
            raise ScenarioError(f"options.{k}", reason.removeprefix("distribution: ")) from None
        if named:
            cache[dist] = sampler
        return sampler

    def carrier_range(self) -> tuple[float, float] | None:
        """(low, high) carrier mass [kg] the resets draw: the distribution's on
        the base set, a suite's entries' extremes; None if they keep the base's
        carrier (or the environment only replays given entries)."""
        from .scenarios import carrier_key, value_at
        if self._sampler is None:
            return None
        kind, src = self._sampler
        ck = carrier_key(self.base)
        if kind == "dist":
            return src.carrier_range(float(value_at(self.base.data, ck)))
        ms = [e[ck] for e in src if ck in e]
        return (float(min(ms)), float(max(ms))) if ms and min(ms) < max(ms) else None

    def scenario(self, drawn: Mapping, options: Mapping | None) -> Scenario:
        """The episode's scenario: the base (or the drawn ``params`` set), the
        drawn overrides, then the reset options (dotted keys, set exactly).
        Options naming ``params`` start from that set and drop the draw.
        Errors name the key."""
        over = dict(drawn)
        if options:
            if not isinstance(options, Mapping):
                raise ValueError(f"options: expected a mapping of dotted scenario keys, got {options!r}")
            for k in options:
                if not isinstance(k, str):
                    raise ScenarioError(str(k), "option keys must be dotted scenario keys (strings)")
            if "params" in options:
                over = {}
            for k, v in options.items():
                if k == "distribution":      # chose the draw (draw()); not a scenario key
                    continue
                over.pop(k, None)
                over[k] = v
        name = over.pop("params", None)
        if name is None:
            base = self.base
        else:
            from . import scenarios as sc
            if not isinstance(name, str):
                raise ScenarioError("params", f"expected a parameter-set name, got {name!r}")
            base = sc.build_scenario({"params": name})
        s = base.replace(over) if over else base
        if s.data["contact"]["model"] != "compliant":
            raise ScenarioError("contact.model", "the environment integrates the compliant contact model; got 'rigid'")
        return s

    def entry(self, s: Scenario):
        """(p, y0, aux) of a scenario (fresh arrays)."""
        if s is self.base:          # the fixed scenario: packed once
            if self._base_entry is None:
                self._base_entry = self._entry(s)
            return tuple(a.copy() for a in self._base_entry)
        return self._entry(s)

    def prepare(self, drawn: Mapping, options: Mapping | None):
        """(p, y0, aux, scenario) of an episode. Drawn overrides that only set
        the line speed, the swing and the carrier's mass and inertia (what the
        distributions and the suites vary) are packed from the base's arrays
        directly, without building and validating a Scenario (the distribution
        was validated at its corners): ``scenario`` is then None, and
        :meth:`scenario` gives the same one on demand."""
        if not options or options.keys() == {"distribution"}:
            fast = self._fast_entry(drawn)
            if fast is not None:
                return (*fast, None)
        s = self.scenario(drawn, options)
        return (*self.entry(s), s)

    def _fast_entry(self, drawn: Mapping):
        if self._fast is None:
            from .scenarios import carrier_key
            ck = carrier_key(self.base)
            self._fast = {"carrier": ck, "inertia": ck[:-len("mass")] + "inertia", "chains": {}}
        f = self._fast
        keys = {"speed", "swing.amplitude", "swing.phase", f["carrier"], f["inertia"]}
        if not drawn.keys() <= keys or rope_compliant(self.base.data):
            return None             # (a compliant rope's swing is the coupled mode: the general path)
        p, y0, aux = self.entry(self.base)
        d = self.base.data
        m = drawn.get(f["carrier"], None)
        J = drawn.get(f["inertia"], None)
        chain = f["chains"].get((m, J)) if (m is not None or J is not None) else None
        if (m is not None or J is not None) and chain is None:
            chain = self._chain_block(m, J)
            if len(f["chains"]) > 100_000:
                f["chains"].clear()
            f["chains"][(m, J)] = chain
        if chain is not None:
            block, omega, u, e_ref = chain
            for k, v in block.items():
                p[k] = v
            aux[A_EREF] = e_ref
        else:
            omega, u = self._base_mode()
        speed = float(drawn.get("speed", d["speed"]))
        p[Lo.P_SPEED] = speed
        p[Lo.P_TEND] = (d["trumpet"]["rail_length"] - p[Lo.P_X0]) / speed
        p[Lo.P_T_MOUTH] = d["approach"] / speed
        sw = d["swing"]
        if "angles" in sw and not ({"swing.amplitude", "swing.phase"} & drawn.keys()):
            if chain is not None:
                return None       # explicit angles on a changed vehicle: the general path
        else:
            phi, dphi = modal_swing(omega, u, float(drawn.get("swing.amplitude", sw.get("amplitude", 0.0))),
                                    float(drawn.get("swing.phase", sw.get("phase", 0.0))))
            if np.any(np.abs(phi) >= math.pi / 2):
                return None       # the general path names the key at fault
            y0 = np.zeros(Lo.S_SIZE)
            nb = len(u)
            y0[Lo.S_PHI:Lo.S_PHI + nb] = phi
            y0[Lo.S_DPHI:Lo.S_DPHI + nb] = dphi
        return p, y0, aux

    def _base_mode(self):
        if "base_mode" not in self._fast:
            omega, U = linear_modes(self.base.data["vehicle"])
            self._fast["base_mode"] = (float(omega[0]), U[:, 0].copy())
        return self._fast["base_mode"]

    def _chain_block(self, m, J):
        """Everything of an entry that the carrier's mass and inertia change:
        the packed chain and step limits, the lowest mode, E_ref (the same
        arithmetic as pack / initial_swing / reference_energy)."""
        f = self._fast
        if "parts" not in f:
            f["parts"] = carrier_free_constants(self.base.data["vehicle"])
        data = self.base.data
        base_carrier = data["vehicle"]["bodies"][-1]["masses"][-1]
        carrier = {"mass": base_carrier["mass"] if m is None else float(m),
                   "inertia": base_carrier["inertia"] if J is None else float(J)}
        const = with_carrier(*f["parts"], carrier)
        veh = data["vehicle"]       # joints and rope torsion: only those are read with const
        q = np.zeros(Lo.P_SIZE)
        pack_chain(q, veh, const)
        block = {k: q[k] for k in range(Lo.P_NB, Lo.P_ROPE_C + 1)}
        block[Lo.P_H_FREE], block[Lo.P_H_RAIL], block[Lo.P_H_CONTACT] = step_limits(data, const)
        omega, U = linear_modes(veh, const)
        y = np.zeros(Lo.S_SIZE)       # as reference_energy: the design swing at phase 0
        y[Lo.S_PHI:Lo.S_PHI + len(omega)] = modal_swing(float(omega[0]), U[:, 0], DESIGN_SWING, 0.0)[0]
        e_ref = float(vehicle_energy(q, y))
        return block, float(omega[0]), U[:, 0].copy(), e_ref


    def _entry(self, s: Scenario):
        p = pack(s)
        y0 = initial_state(s)
        aux = np.empty(A_SIZE)
        aux[A_DT] = self.control_dt
        aux[A_TAU] = self.tau
        aux[A_OUTDT] = s.data["output"]["dt"]
        aux[A_EREF] = reference_energy(s, p)
        aux[A_FREF] = self.f_ref
        aux[A_WE] = self.weights["energy"]
        aux[A_WP] = self.weights["peak"]
        aux[A_MODE] = MODE_FULL if self.mode == "full" else MODE_SENSORS
        aux[A_WC] = self.weights.get("comfort", 0.0)
        return p, y0, aux

    # -- sensor model ----------------------------------------------------
    def new_sensor_buffer(self, n):
        return np.zeros((n, self.delay_steps + 1, N_MEASURED_SENSORS))

    def sensor_reset(self, buf, rows, obs64, rng_of):
        """Fill the delay line of ``rows`` with their first reading; add noise."""
        for r in rows:
            buf[r, :, :] = obs64[r, :N_MEASURED_SENSORS]
            self._noisy(obs64, r, rng_of(r))

    def sensor_step(self, buf, rows, obs64, rng_of, step_index):
        """Delay then noise, on the measured channels of ``rows`` (in place)."""
        m = self.delay_steps + 1
        for r in rows:
            if self.delay_steps:
                k = int(step_index[r])
                buf[r, k % m, :] = obs64[r, :N_MEASURED_SENSORS]
                # slots not yet written since reset hold the first reading
                obs64[r, :N_MEASURED_SENSORS] = buf[r, (k - self.delay_steps) % m, :]
            self._noisy(obs64, r, rng_of(r))

    def _noisy(self, obs64, r, rng):
        if self.noisy:
            x = obs64[r, :N_MEASURED_SENSORS] + self.noise * rng.standard_normal(N_MEASURED_SENSORS)
            # a noisy reading stays inside the observation space (forces >= 0)
            obs64[r, :N_MEASURED_SENSORS] = np.clip(x, self._low[:N_MEASURED_SENSORS],
                                                    self._high[:N_MEASURED_SENSORS])

    # -- episode summary -------------------------------------------------
    def summary(self, p, aux, y, ctl, stats, code) -> dict:
        """Episode summary (keys as run.summarize) and the designer's objective."""
        cs = np.zeros(Lo.C_SIZE)
        compliant_sample(p, ctl[K_T], y, cs)
        ev = float(vehicle_energy(p, y, ctl[K_T]))
        ec = float(cs[Lo.C_ECON])
        e_end = ev + ec
        energy = float(ctl[K_E0] - e_end)
        peak = float(stats[Lo.R_PEAK])
        acc = float(stats[Lo.R_MAX_A_P])
        return {
            "status": STATUS_NAMES[int(code)],
            "t": float(ctl[K_T]),
            **run_summary(p, int(p[Lo.P_NB]), stats, float(ctl[K_E0]), e_end, y[Lo.S_WD]),
            "E_ref": float(aux[A_EREF]),
            "F_ref": float(aux[A_FREF]),
            "objective": objective(energy, peak, aux[A_EREF], aux[A_FREF], aux[A_WE], aux[A_WP],
                                   acc, aux[A_WC]),
        }


class EpisodeScenarios:
    """The scenario of each row's episode, built on demand (a reset on the fast
    path of :meth:`EnvCore.prepare` builds none) from what it was drawn with."""

    def __init__(self, core: EnvCore, n: int):
        self._core = core
        self._built = [None] * n
        self._source = [None] * n

    def set(self, r: int, scenario, drawn, options) -> None:
        self._built[r] = scenario
        self._source[r] = (drawn, options)

    def __getitem__(self, r: int):
        if self._built[r] is None and self._source[r] is not None:
            self._built[r] = self._core.scenario(*self._source[r])
        return self._built[r]

    def __len__(self) -> int:
        return len(self._built)

    def __iter__(self):
        return (self[r] for r in range(len(self)))


MAX_LEVELS = 1024          # discrete:K: more levels than this is the continuous action


def action_levels(action) -> np.ndarray | None:
    """The ``action`` argument: ``"continuous"`` (None: the Box action) or
    ``"discrete:K"``, K >= 2 damper levels as continuous actions, equally
    spaced on the logarithmic map from -1 (d_min) to +1 (d_max) exactly;
    ``discrete:2`` is bang-bang between d_min and d_max."""
    if action == "continuous":
        return None
    kind, _, k = action.partition(":") if isinstance(action, str) else ("", "", "")
    if kind == "discrete" and k.isascii() and k.isdigit() and 2 <= int(k) <= MAX_LEVELS:
        return np.linspace(-1.0, 1.0, int(k), dtype=np.float64)
    raise ValueError(f"action: expected 'continuous' or 'discrete:K' with K from 2 to {MAX_LEVELS}, "
                     f"got {action!r}")


def objective(energy, peak, e_ref, f_ref=DEFAULT_F_REF, w_energy=1.0, w_peak=1.0,
              acceleration=0.0, w_comfort=0.0) -> float:
    """The designer's objective: w_E * energy taken out / E_ref - w_F * peak / F_ref
    - w_C * peak |a| at the passenger point / g (what an episode's return equals;
    the comfort part only where w_C is not 0)."""
    v = w_energy * energy / e_ref - w_peak * peak / f_ref
    if w_comfort != 0.0:
        v -= w_comfort * acceleration / GRAVITY
    return float(v)


def hanger_code(nbodies: int) -> str:
    return {v: k for k, v in HANGERS.items()}[nbodies]


__all__ = ["EnvCore", "entry_step", "entry_reset", "row_step", "row_reset", "batch_step",
           "batch_step_serial", "row_views", "ROW_SIZE", "action_to_damper", "damper_to_action",
           "objective"]
