"""Native vector environment: N terminal entries stepped by one compiled call.

:class:`TerminalEntryVectorEnv` is a ``gymnasium.vector.VectorEnv`` whose
rows are the single environment's entries: the same :class:`envs.core.EnvCore`
(arguments, scenario drawing, sensor model, summary) and the same compiled
per-entry kernel (``envs.core.entry_step``, which calls the simulator's
``advance``), run over the rows in parallel by ``envs.core.batch_step``. Row
``i`` draws its scenarios with its own generator, seeded ``seed + i`` as
``SyncVectorEnv`` seeds its sub-environments, so the vector environment equals
N single environments stepped in lockstep.

Autoreset follows Gymnasium 1.x (``gymnasium.vector.AutoresetMode``):

* ``NEXT_STEP`` (default): the step after a row terminates resets that row
  (its action is ignored) and returns the reset observation, reward 0,
  ``terminated = truncated = False``.
* ``SAME_STEP``: the row is reset in the step it terminates; the returned
  observation is the reset one, the final one is in ``info["final_obs"]``
  and the final step's info in ``info["final_info"]``.
* ``DISABLED``: rows are reset only by ``reset(options={"reset_mask": m})``.

:class:`SB3VecEnv` adapts it to Stable-Baselines3's ``VecEnv`` interface
(``terminal_observation`` in the infos, automatic reset).
"""
from __future__ import annotations

import copy
import os
from typing import Any, Mapping, Sequence

import numpy as np
import gymnasium as gym
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import core as C
from .physics import layout as Lo
from .physics.params import ScenarioError
from .terminal_entry import real_actions
from .physics.run import SimulationError, state_text
from .scenarios import ScenarioDistribution
from .terminal_entry import TerminalEntryEnv

PARALLEL_MIN_ROWS = 64   # narrower batches step on one thread (thread start-up costs more)

STEP_INFO_KEYS = ("damper", "damper_command", "contact_force", "reward_energy", "reward_peak",
                  "energy_removed", "peak_rise", "carrier_acceleration_lateral",
                  "carrier_acceleration_vertical", "reward_comfort", "acceleration_peak_rise")
_TERM_OF = {"damper": C.T_D, "damper_command": C.T_DCMD, "contact_force": C.T_FN,
            "reward_energy": C.T_ENERGY, "reward_peak": C.T_PEAK, "energy_removed": C.T_DE,
            "peak_rise": C.T_DPEAK, "carrier_acceleration_lateral": C.T_AY,
            "carrier_acceleration_vertical": C.T_AZ, "reward_comfort": C.T_COMFORT,
            "acceleration_peak_rise": C.T_DACC}


class TerminalEntryVectorEnv(VectorEnv):
    """``num_envs`` entries of TerminalEntry-v0 at once (see
    :class:`envs.terminal_entry.TerminalEntryEnv` for the spaces, reward and
    arguments, which are the same). ``autoreset_mode``: an
    ``AutoresetMode`` or its string value.

    ``reset(options=...)`` takes the single environment's dotted scenario
    keys (applied to every reset row), plus ``"reset_mask"`` (bool array:
    reset only those rows) and ``"scenarios"`` (a list of one override dict
    per row, applied after the shared keys). Infos are dicts of arrays with
    ``_key`` masks; a terminated row adds ``status`` and ``summary``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, params: str | os.PathLike | Mapping[str, Any] | None = None,
                 distribution: str | ScenarioDistribution | Mapping[str, Any] | None = "default",
                 control_dt: float = C.DEFAULT_CONTROL_DT, actuator_tau: float = C.DEFAULT_TAU,
                 observation: str = "full", sensor_noise: float | Sequence[float] = 0.0,
                 sensor_delay: float = 0.0, reward_weights: Mapping[str, float] | None = None,
                 reference_force: float = C.DEFAULT_F_REF, render_mode: str | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 action: str = "continuous") -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs: expected an integer >= 1, got {num_envs!r}")
        try:
            autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(f"autoreset_mode: expected one of {[m.value for m in AutoresetMode]}, "
                             f"got {autoreset_mode!r}") from None
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.core = C.EnvCore(params, distribution, control_dt, actuator_tau, observation,
                              sensor_noise, sensor_delay, reward_weights, reference_force, action)
        n = int(num_envs)
        self.num_envs = n
        self.render_mode = render_mode
        self.autoreset_mode = autoreset_mode
        self.metadata = {**self.metadata, "autoreset_mode": autoreset_mode,
                         "render_fps": max(1, int(round(1.0 / self.core.control_dt)))}
        self.single_action_space = self.core.action_space
        self.single_observation_space = self.core.observation_space
        self.action_space = batch_space(self.single_action_space, n)
        self.observation_space = batch_space(self.single_observation_space, n)
        self._ROWS = np.zeros((n, C.ROW_SIZE))     # one row per entry (envs.core)
        self._ACT = np.zeros(n)
        self._ACTIVE = np.zeros(n, dtype=np.bool_)
        self._CODE = np.zeros(n, dtype=np.int64)
        self._bind()
        # one thread below this width (no thread start-up per step); the same kernel
        self._kernel = C.batch_step if n >= PARALLEL_MIN_ROWS else C.batch_step_serial
        self._buf = self.core.new_sensor_buffer(n)
        self.scenarios = C.EpisodeScenarios(self.core, n)
        self._rngs = [None] * n
        self._started = False
        self._autoreset = np.zeros(n, dtype=np.bool_)
        self._done = np.zeros(n, dtype=np.bool_)
        self._renderer = None

    def _bind(self):
        v = C.row_views(self._ROWS)
        self._P, self._AUX, self._Y, self._CTL = v["p"], v["aux"], v["y"], v["ctl"]
        self._STATS, self._CS, self._TERMS = v["stats"], v["cs"], v["terms"]
        self._OBS = self._ROWS[:, C.O_OBS:C.O_OBS + self.core.obs_dim]

    _VIEWS = ("_P", "_AUX", "_Y", "_CTL", "_STATS", "_CS", "_TERMS", "_OBS", "_kernel")

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k not in self._VIEWS}

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._bind()
        self._kernel = C.batch_step if self.num_envs >= PARALLEL_MIN_ROWS else C.batch_step_serial

    # ------------------------------------------------------------ seeding
    @property
    def np_random(self) -> np.random.Generator:
        """The generator of row 0 (each row draws with its own)."""
        if self._rngs[0] is None:
            self._rngs[0], _ = seeding.np_random()
        return self._rngs[0]

    def _rng_of(self, row):
        return self._rngs[row]

    # ------------------------------------------------------------ rows
    def _plan_rows(self, rows, options=None, per_row=None, rngs=None):
        """Each row's generator, draw, scenario and initial state; raises
        before any row is touched. Options can be refused, so with options
        the rows draw on copies of their generators (a refused reset leaves
        every generator as it was); a plain draw cannot fail."""
        core = self.core
        rngs = self._rngs if rngs is None else rngs
        copies = bool(options) or (per_row is not None and any(per_row))
        plan = []
        for r in rows:
            rng = rngs[r]
            if rng is None:
                rng = seeding.np_random()[0]
            elif copies:
                rng = copy.deepcopy(rng)
            opts = options
            if per_row is not None and per_row[r]:
                opts = {**(options or {}), **per_row[r]}
            drawn = core.draw(rng, opts)
            try:
                p, y0, aux, s = core.prepare(drawn, opts)
            except ScenarioError as e:
                raise ScenarioError(e.key, f"{e.reason} (row {r}; no row was reset)") from None
            plan.append((r, rng, drawn, opts, s, (p, y0, aux)))
        return plan

    def _reset_rows(self, rows, options=None, per_row=None, rngs=None):
        core = self.core
        for r, rng, drawn, opts, s, (p, y0, aux) in self._plan_rows(rows, options, per_row, rngs):
            self._rngs[r] = rng
            self.scenarios.set(r, s, drawn, opts)
            self._P[r] = p
            self._Y[r] = y0
            self._AUX[r] = aux
            C.row_reset(self._ROWS[r])
            if core.sensor_model:
                core.sensor_reset(self._buf, (r,), self._OBS, self._rng_of)
            self._CODE[r] = C.CODE_RUNNING
            self._done[r] = False

    def _reset_info(self, mask):
        e_ref = self._AUX[:, C.A_EREF].copy()
        t = self._CTL[:, C.K_T].copy()
        return {"E_ref": e_ref, "_E_ref": mask.copy(), "t": t, "_t": mask.copy()}

    def reset(self, *, seed: int | list | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        n = self.num_envs
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        per_row = options.pop("scenarios", None)
        if mask is None:
            mask = np.ones(n, dtype=np.bool_)
        else:
            if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ or mask.shape != (n,):
                raise ValueError(f"options.reset_mask: expected a bool numpy array of shape ({n},), got {mask!r}")
            if not mask.any():
                raise ValueError("options.reset_mask: must select at least one row")
            if not self._started and not mask.all():
                raise ValueError("options.reset_mask: the first reset must reset every row")
        if per_row is not None:
            if not isinstance(per_row, (list, tuple)) or len(per_row) != n:
                raise ValueError(f"options.scenarios: expected a list of {n} override dicts (or None)")
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed: a list of seeds must have num_envs = {n} entries, got {len(seeds)}")
        rngs = list(self._rngs)     # committed only if every row's options are valid
        for r in range(n):
            if mask[r] and (seeds[r] is not None or rngs[r] is None):
                rngs[r], _ = seeding.np_random(seeds[r])
        rows = np.flatnonzero(mask)
        self._reset_rows(rows, options, per_row, rngs)
        self._started = True
        self._autoreset[mask] = False
        if self.render_mode is not None:
            self._render_reset()
        return self._observations(), self._reset_info(mask)

    def _observations(self):
        return self._OBS.astype(np.float32)

    # ------------------------------------------------------------ step
    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        a = np.asarray(real_actions(actions, "actions"), dtype=np.float64)
        if a.shape == (n,):
            a = a.reshape(n, 1)
        if a.shape != (n, 1):
            raise ValueError(f"actions: expected shape ({n}, 1), got {a.shape}")
        act = a[:, 0]
        finite = np.isfinite(act)
        mode = self.autoreset_mode
        if mode == AutoresetMode.NEXT_STEP:
            resetting = self._autoreset.copy()
        else:
            resetting = np.zeros(n, dtype=np.bool_)
            if mode == AutoresetMode.DISABLED and self._done.any():
                rows = np.flatnonzero(self._done)
                raise RuntimeError(f"rows {rows.tolist()} have ended; with autoreset disabled reset them "
                                   "with reset(options={'reset_mask': mask})")
        active = ~resetting
        if not finite[active].all():
            bad = np.flatnonzero(active & ~finite)
            raise ValueError(f"actions: must be finite; rows {bad.tolist()} got {act[bad].tolist()} "
                             "(the damper command cannot be NaN or infinite)")
        if self.core.levels is not None:
            act = self.core.discrete_actions(act, active)
        self._ACT[:] = np.where(active, act, 0.0)
        self._ACTIVE[:] = active
        self._kernel(self._ROWS, self._ACT, self._ACTIVE, self._CODE)
        code = self._CODE
        if (code[active] == C.CODE_NONFINITE).any():
            r = int(np.flatnonzero(active & (code == C.CODE_NONFINITE))[0])
            raise SimulationError(f"row {r}: the simulation blew up (non-finite state) after "
                                  + state_text(self._CTL[r, C.K_T], self._Y[r], int(self._P[r, Lo.P_NB])))
        core = self.core
        if core.sensor_model:
            core.sensor_step(self._buf, np.flatnonzero(active), self._OBS, self._rng_of,
                             self._CTL[:, C.K_STEP])
        terminated = active & (code != C.CODE_RUNNING)
        rewards = np.where(active, self._TERMS[:, C.T_REWARD], 0.0)
        infos = {}
        am = active.copy()
        for k in STEP_INFO_KEYS:
            infos[k] = np.where(active, self._TERMS[:, _TERM_OF[k]], 0.0)
            infos["_" + k] = am
        infos["t"] = self._CTL[:, C.K_T].copy()
        infos["_t"] = np.ones(n, dtype=np.bool_)
        ended = np.flatnonzero(terminated)
        final = {}
        for r in ended:
            self._done[r] = True
            final = self._add_info(final, {"status": C.STATUS_NAMES[int(code[r])],
                                           "summary": self.row_summary(r)}, r)
        obs_now = self._observations()
        if len(ended) and mode == AutoresetMode.SAME_STEP:
            fin_info = {k: v for k, v in infos.items()}
            fin_info.update(final)
            final_obs = np.full(n, None, dtype=object)
            for r in ended:
                final_obs[r] = obs_now[r].copy()
            self._reset_rows(ended)
            obs_now = self._observations()
            emask = terminated.copy()
            infos = {**{k: v for k, v in infos.items()},
                     "final_obs": final_obs, "_final_obs": emask,
                     "final_info": fin_info, "_final_info": emask.copy()}
            rinfo = self._reset_info(emask)
            for k in ("E_ref", "_E_ref"):
                infos[k] = rinfo[k]
        else:
            infos.update(final)
        if resetting.any():
            rows = np.flatnonzero(resetting)
            self._reset_rows(rows)
            obs_now[rows] = self._OBS[rows].astype(np.float32)
            rinfo = self._reset_info(resetting)
            infos["E_ref"], infos["_E_ref"] = rinfo["E_ref"], rinfo["_E_ref"]
            infos["t"][rows] = 0.0
        if mode == AutoresetMode.NEXT_STEP:
            self._autoreset = terminated.copy()
        truncated = np.zeros(n, dtype=np.bool_)
        if self.render_mode is not None:
            self._render_update()
        return obs_now, rewards, terminated, truncated, infos

    # ------------------------------------------------------------ helpers
    def row_summary(self, r: int) -> dict:
        """The episode summary of row ``r`` so far (as the single environment's)."""
        return self.core.summary(self._P[r], self._AUX[r], self._Y[r],
                                 self._CTL[r], self._STATS[r], self._CODE[r])

    def state_rows(self) -> np.ndarray:
        """A float64 copy of every row's whole state (``envs.core``'s flat row
        layout: parameters, physics state, controller state, observation).
        ``envs.core.batch_step`` steps such a copy exactly as ``step`` steps
        the rows (without sensor noise or delay, which live outside the row):
        a suite's entries reset once and replayed many times without
        rebuilding their scenarios (``training.es``)."""
        return self._ROWS.copy()

    def row_state(self, r: int) -> np.ndarray:
        """(t, physics state vector) of row ``r``, float64 copy."""
        return np.concatenate([[self._CTL[r, C.K_T]], self._Y[r]])

    def _render_reset(self):
        from .render import Renderer
        if self._renderer is None:
            self._renderer = Renderer(self.scenarios[0])
        self._renderer.reset(self._CTL[0, C.K_T], self._Y[0], scenario=self.scenarios[0],
                             contact_sample=self._CS[0], d=float(self._CTL[0, C.K_D]))

    def _render_update(self):
        if self._CTL[0, C.K_STEP] == 0:
            self._render_reset()
        else:
            self._renderer.update(self._CTL[0, C.K_T], self._Y[0], self._CS[0], float(self._CTL[0, C.K_D]))

    def render(self):
        """Row 0's frame (``rgb_array``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode")
            return None
        if self._renderer is None:
            raise RuntimeError("call reset() before render()")
        return self._renderer.frame()

    def close_extras(self, **kwargs):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


# --------------------------------------------------------------------------
# Stable-Baselines3

def _sb3_vecenv_base():
    from stable_baselines3.common.vec_env import VecEnv
    return VecEnv


class SB3VecEnv(_sb3_vecenv_base()):
    """Stable-Baselines3 ``VecEnv`` over :class:`TerminalEntryVectorEnv`.

    SB3 resets a finished entry in the same step and passes its last
    observation as ``info["terminal_observation"]``; this adapter runs the
    vector environment in ``SAME_STEP`` autoreset mode and builds SB3's list of
    per-entry info dicts (reward terms; ``summary`` and ``status`` on the last
    step; ``TimeLimit.truncated`` False: episodes only terminate). Wrap it in
    ``VecMonitor`` for episode statistics. Arguments: those of
    :class:`TerminalEntryVectorEnv` (``num_envs`` first), or ``venv=`` an
    existing one in ``SAME_STEP`` mode.
    """

    def __init__(self, num_envs: int = 1, venv: TerminalEntryVectorEnv | None = None, **kwargs):
        if venv is None:
            venv = TerminalEntryVectorEnv(num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
        elif venv.autoreset_mode != AutoresetMode.SAME_STEP:
            raise ValueError("venv: SB3VecEnv needs autoreset_mode=SAME_STEP")
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self.render_mode = venv.render_mode
        self._actions = None

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        opts = self._options if any(self._options) else None
        options = None
        if opts is not None:
            # SB3 gives options per entry; shared keys go to all, per-entry ones as scenarios
            options = {"scenarios": [dict(o or {}) for o in opts]}
        obs, info = self.venv.reset(seed=seeds, options=options)
        self.reset_infos = [{"E_ref": float(info["E_ref"][i])} for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, rew, term, trunc, info = self.venv.step(self._actions)
        cols = [info[k].tolist() for k in STEP_INFO_KEYS]
        infos = [dict(zip(STEP_INFO_KEYS, vals)) for vals in zip(*cols)]
        if "final_obs" in info:
            fin = info["final_info"]
            for r in np.flatnonzero(info["_final_obs"]):
                d = infos[r]
                d["terminal_observation"] = info["final_obs"][r]
                d["TimeLimit.truncated"] = bool(trunc[r] and not term[r])
                d["status"] = fin["status"][r]
                d["summary"] = {k: v[r] for k, v in fin["summary"].items() if not k.startswith("_")}
        dones = term | trunc
        return obs, rew.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    # DummyVecEnv's semantics: index i is entry i, seen as a single
    # environment (EntryView), so the single environment's attributes and
    # methods (scenario, state, episode_summary, damper_coefficient, ...) work.
    def get_attr(self, attr_name: str, indices: int | Sequence[int] | None = None) -> list[Any]:
        return [getattr(self._view(i), attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: int | Sequence[int] | None = None) -> None:
        rows = list(self._get_indices(indices))
        if attr_name in EntryView.SHARED:
            # one value for every entry (the spaces, the core): only all at once
            if sorted(rows) != list(range(self.num_envs)):
                raise ValueError(f"set_attr: {attr_name!r} is shared by all entries of SB3VecEnv; "
                                 f"set it for every index, not {rows}")
            setattr(self.venv, attr_name, value)
            return
        for i in rows:
            setattr(self._view(i), attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: int | Sequence[int] | None = None,
                   **method_kwargs) -> list[Any]:
        return [getattr(self._view(i), method_name)(*method_args, **method_kwargs)
                for i in self._get_indices(indices)]

    def _view(self, i):
        if not hasattr(self, "_views"):
            self._views = [EntryView(self.venv, r) for r in range(self.num_envs)]
        return self._views[i]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        return [self.venv.render()] if self.venv.render_mode == "rgb_array" else []

    def _get_indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, (int, np.integer)):
            indices = [indices]
        rows = [int(i) for i in indices]
        bad = [i for i in rows if not -self.num_envs <= i < self.num_envs]
        if bad:
            raise IndexError(f"indices: {bad} out of range for {self.num_envs} entries")
        return [i % self.num_envs for i in rows]


class EntryView:
    """Entry ``row`` of a :class:`TerminalEntryVectorEnv` seen as a single
    ``TerminalEntryEnv``: its scenario, state, generator, summary and action
    map, and (read-only) the spaces and arguments every entry shares.
    Attributes set on a view stay with that entry (``SB3VecEnv.set_attr``)."""

    SHARED = ("core", "observation_space", "action_space", "metadata", "render_mode", "spec")

    def __init__(self, venv: TerminalEntryVectorEnv, row: int):
        self.venv = venv
        self.row = row

    def __getattr__(self, name):
        # only reached when the name is not a per-entry attribute
        if name in self.SHARED:
            if name == "observation_space":
                return self.venv.single_observation_space
            if name == "action_space":
                return self.venv.single_action_space
            return getattr(self.venv, name, None)
        raise AttributeError(f"{name!r}: not an attribute of a TerminalEntry-v0 entry")

    @property
    def unwrapped(self):
        return self

    @property
    def scenario(self):
        return self.venv.scenarios[self.row]

    @property
    def np_random(self):
        return self.venv._rngs[self.row]

    @property
    def state(self) -> np.ndarray:
        return self.venv.row_state(self.row)

    # the arrays the single environment's methods read
    _p = property(lambda self: self.venv._P[self.row])
    _aux = property(lambda self: self.venv._AUX[self.row])
    _y = property(lambda self: self.venv._Y[self.row])
    _ctl = property(lambda self: self.venv._CTL[self.row])
    _stats = property(lambda self: self.venv._STATS[self.row])
    _code = property(lambda self: int(self.venv._CODE[self.row]))

    episode_summary = TerminalEntryEnv.episode_summary
    damper_coefficient = TerminalEntryEnv.damper_coefficient
    damper_action = TerminalEntryEnv.damper_action
