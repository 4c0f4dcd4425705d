"""The one controller interface of the project, and what a controller knows
about the plant it is bound to.

Every controller (passive, semi-active, oracle, a loaded SB3 policy) is a
:class:`Controller`::

    action, state = controller.predict(observation, state=None, episode_start=None,
                                       deterministic=True)

* ``observation``: one observation ``(obs_dim,)`` or a batch ``(n, obs_dim)``
  of ``TerminalEntry-v0`` (either mode); the action is float32 of shape
  ``(1,)`` or ``(n, 1)`` in the environment's action space [-1, 1] (the
  logarithmic damper map of ``envs.core.action_to_damper``). That is the
  signature of Stable-Baselines3's ``model.predict``, so SB3's
  ``evaluate_policy(controller, vec_env)`` and the project's evaluator both
  accept a controller.
* ``state`` / ``episode_start``: the SB3 recurrent convention. A controller
  with memory keeps it in ``state`` (an array, one row per environment) and
  starts a row afresh where ``episode_start`` is true (or when ``state`` is
  ``None``); memoryless controllers return ``state`` unchanged (``None``).
* ``requires``: ``"sensors"`` (the law needs only what a terminal measures, so
  it runs on both observation modes) or ``"full"`` (it needs the vehicle's
  state: refused on a sensors-only environment by :meth:`Controller.bind`).

A controller computes in physical units through an :class:`ObservationView`
(the only place that knows the observation's channel order and scales; it
takes them from ``envs.core``) and returns damper coefficients in N s/m; the
base class maps them onto actions with the damper range of the environment it
is bound to (:class:`Plant`, read from the environment's base scenario).
:func:`agents.make_agent` binds the controllers it builds.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from terminal_entry.envs import core as C
from terminal_entry.envs.physics import layout as Lo

__all__ = ["Controller", "ObservationView", "Quantities", "Plant", "plant_of", "find_core",
           "damper_actions", "action_dampers", "mode_of_length"]

MODES = {"full": C.FULL_NAMES, "sensors": C.SENSOR_NAMES}
_LENGTHS = {len(v): k for k, v in MODES.items()}


def mode_of_length(n: int) -> str:
    """The observation mode of an observation of length ``n`` ("full" 16, "sensors" 9)."""
    try:
        return _LENGTHS[int(n)]
    except KeyError:
        raise ValueError(f"observation: {n} values is neither mode of TerminalEntry-v0 "
                         f"(full: {len(C.FULL_NAMES)}, sensors: {len(C.SENSOR_NAMES)})") from None


# --------------------------------------------------------------------------
# the plant

@dataclass(frozen=True)
class Plant:
    """What a controller may know of the installation it is bound to: the
    observation mode, the damper range and the trumpet's design constants
    (the environment's base scenario: a controller knows its design's nominal
    values, not the per-episode draw)."""

    mode: str = "full"                 # observation mode
    d_min: float = 1125.0              # damper range [N s/m] (the reference set's)
    d_max: float = 180000.0
    d_nominal: float = 4950.0          # the scenario's passive coefficient (actuator start)
    damper_lever: float = 3.0          # x_d [m]: damper force = d * x_d * dphi_T
    spring_moment: float = 182250.0    # c x_c^2 [N m/rad]: spring moment per rad of phi_T
    trumpet_inertia: float = 275.0     # I_T [kg m^2]
    sheave_distance: float = 0.35      # a [m]: sheave below the rope axis (y_S = a sin phi_1)
    trumpet_length: float = 3.24       # L [m]
    f_ref: float = C.DEFAULT_F_REF     # force scale of the observation [N]
    control_dt: float = C.DEFAULT_CONTROL_DT

    @property
    def obs_dim(self) -> int:
        return len(MODES[self.mode])

    @classmethod
    def from_core(cls, core) -> "Plant":
        """The plant of an ``envs.core.EnvCore`` (its base scenario)."""
        p = core.entry(core.base)[0]
        return cls(mode=core.mode, d_min=float(p[Lo.P_DMIN]), d_max=float(p[Lo.P_DMAX]),
                   d_nominal=float(p[Lo.P_D]), damper_lever=math.sqrt(float(p[Lo.P_XD2])),
                   spring_moment=float(p[Lo.P_KT]), trumpet_inertia=float(p[Lo.P_IT]),
                   sheave_distance=float(p[Lo.P_SHEAVE_A]), trumpet_length=float(p[Lo.P_LEN]),
                   f_ref=float(core.f_ref), control_dt=float(core.control_dt))

    @classmethod
    def reference(cls, mode: str = "full") -> "Plant":
        """The plant of the default environment (``reference`` set) in ``mode``."""
        return cls.from_core(C.EnvCore(observation=mode, distribution=None))


def find_core(env) -> Any:
    """The ``envs.core.EnvCore`` behind an environment: a ``TerminalEntryEnv``
    (wrapped or not), a ``TerminalEntryVectorEnv``, an ``SB3VecEnv``, an SB3
    ``DummyVecEnv`` / ``VecEnvWrapper`` over them; ``None`` if there is none."""
    seen = 0
    stack = [env]
    while stack and seen < 32:
        e = stack.pop()
        seen += 1
        if e is None:
            continue
        if isinstance(e, C.EnvCore):
            return e
        d = getattr(e, "__dict__", {})
        if isinstance(d.get("core"), C.EnvCore):
            return d["core"]
        for attr in ("venv", "env"):        # VecEnvWrapper / SB3VecEnv; gymnasium Wrapper
            if d.get(attr) is not None:
                stack.append(d[attr])
        if d.get("envs"):                  # DummyVecEnv, SyncVectorEnv
            stack.append(d["envs"][0])
        try:
            u = e.unwrapped
            if u is not e:
                stack.append(u)
        except Exception:
            pass
    return None


def plant_of(env) -> Plant:
    """The :class:`Plant` of an environment (see :func:`find_core`), of an
    ``EnvCore``, or of a bare observation space / observation length (then
    the mode comes from the length and the constants from the default
    environment's ``reference`` set)."""
    if isinstance(env, Plant):
        return env
    core = find_core(env)
    if core is not None:
        return Plant.from_core(core)
    mode = getattr(env, "observation_mode", None)
    shape = getattr(env, "shape", None)          # a Box
    if shape is None:
        space = getattr(env, "observation_space", None)
        shape = getattr(space, "shape", None)
    if mode is None:
        if isinstance(env, (int, np.integer)):
            mode = mode_of_length(int(env))
        elif shape is not None and len(shape) >= 1:
            mode = mode_of_length(shape[-1])
        else:
            raise ValueError(f"bind: cannot tell the observation mode of {type(env).__name__} "
                             "(expected a TerminalEntry-v0 environment, an observation space or a length)")
    return _reference_plant(mode)


_REFERENCE: dict = {}


def _reference_plant(mode):
    if mode not in MODES:
        raise ValueError(f"observation mode {mode!r}: expected one of {', '.join(MODES)}")
    if mode not in _REFERENCE:
        _REFERENCE[mode] = Plant.reference(mode)
    return _REFERENCE[mode]


# --------------------------------------------------------------------------
# damper <-> action (the environment's logarithmic map, vectorized)

def damper_actions(d, d_min: float, d_max: float) -> np.ndarray:
    """Actions (float64) whose commands are ``d`` [N s/m] (``envs.core.damper_to_action``;
    ``d`` is clipped to the range first)."""
    d = np.clip(np.asarray(d, dtype=np.float64), d_min, d_max)
    return 2.0 * np.log(d / d_min) / math.log(d_max / d_min) - 1.0


def action_dampers(a, d_min: float, d_max: float) -> np.ndarray:
    """Damper commands [N s/m] of actions (``envs.core.action_to_damper``, clipped)."""
    a = np.clip(np.asarray(a, dtype=np.float64), -1.0, 1.0)
    return d_min * np.exp(0.5 * (a + 1.0) * math.log(d_max / d_min))


# --------------------------------------------------------------------------
# named physical quantities of an observation batch

# name -> (unit, how the channel decodes); "scale" channels are value * scale
_SCALES = {
    "phi_1": C.PHI_SCALE, "phi_2": C.PHI_SCALE, "phi_3": C.PHI_SCALE,
    "dphi_1": C.RATE_SCALE, "dphi_2": C.RATE_SCALE, "dphi_3": C.RATE_SCALE,
    "phi_T": C.PHIT_SCALE, "dphi_T": C.DPHIT_SCALE,
    "position": 1.0, "speed": C.SPEED_SCALE,
    "hanger_rigid": 1.0, "hanger_articulated": 1.0, "hanger_double_articulated": 1.0,
}
_FORCES = ("contact_force", "peak_contact_force")
UNITS = {"phi_1": "rad", "phi_2": "rad", "phi_3": "rad", "dphi_1": "rad/s", "dphi_2": "rad/s",
         "dphi_3": "rad/s", "phi_T": "rad", "dphi_T": "rad/s", "position": "1", "speed": "m/s",
         "damper": "N s/m", "contact_force": "N", "peak_contact_force": "N", "hanger_rigid": "1",
         "hanger_articulated": "1", "hanger_double_articulated": "1"}


class ObservationView:
    """Decodes observations of one mode into physical quantities.

    ``view = ObservationView(plant)``; ``q = view(obs)`` with ``obs`` of shape
    ``(n, obs_dim)`` (or ``(obs_dim,)``: treated as ``n = 1``) gives a
    :class:`Quantities`: ``q.phi_T`` [rad], ``q.dphi_T`` [rad/s],
    ``q.contact_force`` and ``q.peak_contact_force`` [N], ``q.position``
    (s = (x_S + L)/L), ``q.speed`` [m/s], and in ``full`` mode ``q.phi_1..3``
    [rad], ``q.dphi_1..3`` [rad/s], ``q.damper`` [N s/m] (the actuator's
    state), plus ``q.sheave_rate`` [m/s] (transverse velocity of the sheave,
    a cos(phi_1) dphi_1) and ``q.nbodies``. Each is an array of shape (n,),
    float64. Channel order and scales are those of ``envs.core``
    (``FULL_NAMES`` / ``SENSOR_NAMES``, ``PHI_SCALE`` ...): nothing else in
    ``agents`` indexes an observation.
    """

    def __init__(self, plant: Plant):
        self.plant = plant
        self.mode = plant.mode
        self.names = MODES[plant.mode]
        self.index = {n: i for i, n in enumerate(self.names)}
        self.obs_dim = len(self.names)

    def __call__(self, observation) -> "Quantities":
        obs = np.asarray(observation, dtype=np.float64)
        if obs.ndim == 1:
            obs = obs[None, :]
        if obs.ndim != 2 or obs.shape[1] != self.obs_dim:
            got = obs.shape[-1] if obs.ndim >= 1 else 0
            hint = ""
            if got in _LENGTHS and _LENGTHS[got] != self.mode:
                hint = f" (a {_LENGTHS[got]!r} observation)"
            raise ValueError(f"observation: expected shape ({self.obs_dim},) or (n, {self.obs_dim}) of a "
                             f"{self.mode!r} environment, got {tuple(np.shape(observation))}{hint}")
        return Quantities(self, obs)

    def encode(self, **values) -> np.ndarray:
        """A normalized observation batch from physical values (arrays or scalars,
        broadcast; channels not given are 0): the inverse of decoding, for tests
        and synthetic inputs."""
        arrays = {k: np.asarray(v, dtype=np.float64) for k, v in values.items()}
        n = max([a.size for a in arrays.values()] + [1])
        out = np.zeros((n, self.obs_dim), dtype=np.float64)
        for k, v in arrays.items():
            if k not in self.index:
                raise KeyError(f"{k!r} is not a channel of the {self.mode!r} observation "
                               f"({', '.join(self.names)})")
            j = self.index[k]
            if k in _FORCES:
                out[:, j] = v / self.plant.f_ref
            elif k == "damper":
                out[:, j] = damper_actions(v, self.plant.d_min, self.plant.d_max)
            else:
                out[:, j] = v / _SCALES[k]
        return out.astype(np.float32)


class Quantities:
    """Physical quantities of an observation batch (see :class:`ObservationView`)."""

    def __init__(self, view: ObservationView, obs: np.ndarray):
        self._view = view
        self.raw = obs
        self.n = obs.shape[0]

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        v = self._view
        if name == "sheave_rate":
            a = v.plant.sheave_distance
            val = a * np.cos(self.phi_1) * self.dphi_1
        elif name == "nbodies":
            val = 1 + np.argmax(self.raw[:, [v.index[h] for h in ("hanger_rigid", "hanger_articulated",
                                                                  "hanger_double_articulated")]], axis=1)
        elif name not in v.index:
            if name in UNITS:
                raise ValueError(f"{name} is not observed in {v.mode!r} mode (a full-state quantity; "
                                 f"observed: {', '.join(v.names)})")
            raise AttributeError(f"no observed quantity {name!r} (known: {', '.join(v.names)}, "
                                 "sheave_rate, nbodies)")
        else:
            x = self.raw[:, v.index[name]]
            if name in _FORCES:
                val = x * v.plant.f_ref
            elif name == "damper":
                val = action_dampers(x, v.plant.d_min, v.plant.d_max)
            else:
                val = x * _SCALES[name]
        self.__dict__[name] = val
        return val


# --------------------------------------------------------------------------
# the controller

class Controller:
    """Base of every controller (see the module doc).

    Subclasses implement :meth:`damper` (N s/m from decoded quantities) and,
    with memory, :meth:`initial_state` and the state argument of
    :meth:`damper`; or override :meth:`predict_actions` to work on actions.
    """

    name: str = "controller"
    requires: str = "sensors"          # "sensors" (either mode) or "full"
    state_size: int = 0                # columns of the state array (0: memoryless)

    def __init__(self):
        self.plant: Plant | None = None
        self.view: ObservationView | None = None

    # -- binding ---------------------------------------------------------
    def bind(self, env) -> "Controller":
        """Bind to an environment (or an observation space / length / ``Plant``):
        learn its damper range, design constants and observation mode. Refuses a
        sensors-only environment for a law that needs the full state. Returns self."""
        plant = plant_of(env)
        if self.requires == "full" and plant.mode != "full":
            raise ValueError(f"{self.name}: needs the full state (observation='full', "
                             f"{len(C.FULL_NAMES)} values: vehicle angles and rates); this environment "
                             f"observes {plant.mode!r} ({plant.obs_dim} values)")
        self.plant = plant
        self.view = ObservationView(plant)
        return self

    def _check_bound(self):
        if self.plant is None:
            raise RuntimeError(f"{self.name}: not bound to an environment; call bind(env) first "
                               "(agents.make_agent binds)")

    # -- the interface ---------------------------------------------------
    def initial_state(self, n: int):
        """The memory of ``n`` fresh episodes (``None`` for a memoryless law)."""
        if self.state_size == 0:
            return None
        return np.zeros((n, self.state_size))

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """``(action, state)``: float32 actions ``(1,)`` for one observation or
        ``(n, 1)`` for a batch (SB3's ``predict``)."""
        self._check_bound()
        obs = np.asarray(observation)
        single = obs.ndim == 1
        q = self.view(obs)
        n = q.n
        if self.state_size:
            state = self._start(state, episode_start, n)
        a, state = self.predict_actions(q, state)
        a = np.clip(np.asarray(a, dtype=np.float64).reshape(n), -1.0, 1.0).astype(np.float32)
        return (a.reshape(1) if single else a.reshape(n, 1)), state

    def __call__(self, observation):
        return self.predict(observation)[0]

    def _start(self, state, episode_start, n):
        fresh = self.initial_state(n)
        if state is None:
            return fresh
        state = np.array(state, dtype=np.float64).reshape(n, self.state_size)
        if episode_start is not None:
            m = np.asarray(episode_start, dtype=bool).reshape(-1)
            if m.size == 1 and n > 1:
                m = np.repeat(m, n)
            state[m] = fresh[m]
        return state

    def predict_actions(self, q: Quantities, state):
        """Actions (n,) float64 and the new state, from decoded quantities."""
        d, state = self.damper(q, state)
        return damper_actions(np.broadcast_to(d, (q.n,)), self.plant.d_min, self.plant.d_max), state

    def damper(self, q: Quantities, state):
        """Damper commands [N s/m], shape (n,), and the new state."""
        raise NotImplementedError

    # -- description -----------------------------------------------------
    def params(self) -> dict:
        """The law's parameters (physical units), as stored in the tuned file."""
        return {}

    def __repr__(self):
        p = ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v!r}" for k, v in self.params().items())
        return f"{type(self).__name__}({p})"
