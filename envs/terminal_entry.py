"""TerminalEntry-v0: semi-active damping of a ropeway terminal's entry trumpet."""
from __future__ import annotations

import math
import os
from typing import Any, Mapping, Sequence

import numpy as np
import gymnasium as gym

from . import core as C
from .physics import layout as Lo
from .physics.params import short_repr
from .physics.run import SimulationError, state_text
from .scenarios import ScenarioDistribution


def real_actions(action, name: str = "action") -> np.ndarray:
    """``action`` as an array of real numbers; a complex, string or object
    action raises ``ValueError`` naming ``name`` (NumPy would drop the
    imaginary part with a warning, or fail without saying what)."""
    arr = action if type(action) is np.ndarray else np.asarray(action)
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name}: expected real numbers, got {arr.dtype} values {short_repr(action)}")
    return arr


def action_value(action: np.ndarray | Sequence[float] | float) -> float:
    """The action as a float; NaN / infinite / wrongly shaped -> ValueError."""
    if type(action) is np.ndarray and action.shape == (1,) and action.dtype.kind == "f":
        a = float(action[0])
    else:
        arr = np.asarray(real_actions(action), dtype=np.float64)
        if arr.size != 1:
            raise ValueError(f"action: expected one value (shape (1,)), got shape {arr.shape}")
        a = float(arr.reshape(-1)[0])
    if not math.isfinite(a):
        raise ValueError(f"action: must be finite, got {a!r} (the damper command cannot be NaN or infinite)")
    return a


class TerminalEntryEnv(gym.Env):
    r"""A detachable ropeway vehicle enters a terminal; the agent sets the
    semi-active damper of the hinged entry trumpet every control step.

    ## Description

    The vehicle (grip, hanger and carrier: a chain of 1, 2 or 3 pendulum
    bodies, ``rigid``, ``articulated`` or ``double_articulated``) arrives at
    line speed with a transverse swing. Its guide sheave enters the entry
    trumpet, a funnel hinged at its narrow end and held by a spring and a
    damper, and then the fixed guide rail. The trumpet and the rail catch the
    swing through a compliant contact (the sheave's tyre). The damper is
    semi-active: it can only dissipate, and its coefficient ``d`` is what the
    agent sets, between ``trumpet.damper.min`` and ``trumpet.damper.max``,
    through an actuator with a first-order lag. The designer's objective is to
    take as much swing energy out of the vehicle as possible while keeping the
    peak contact force (trumpet and rail) low. The physics is the project's
    simulator (``envs.physics``, the model of docs/model.md): the same
    compiled integrator as ``envs.physics.run.simulate``, whose steps inside
    each control step follow the dynamics (docs/model.md, "Numerics"), peaks
    over every step. Internally everything is float64; observations are
    float32.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``: the damper command, mapped
    **logarithmically** onto the damper range,
    ``d_cmd = d_min * (d_max / d_min) ** ((a + 1) / 2)``
    (reference set: -1 -> 1125, 0 -> 14230, +1 -> 180000 N s/m). The range spans
    a factor 160 and the trumpet's response depends on ``d`` through its
    ratio to the other forces (its time constant ``I_T / (d x_d^2)``), so equal
    action steps should be equal *ratios* of ``d``; a linear map would squeeze
    the whole lower decade (1125 to 18000 N s/m, where the reference set's
    passive setting lies) into [-1, -0.8]. Actions outside [-1, 1] are
    clipped to it; a NaN or infinite action raises ``ValueError``. The
    actuator follows the command with time constant ``actuator_tau``
    (``d`` lags exactly, also inside the step); it starts each episode at
    the scenario's passive ``trumpet.damper.coefficient``.

    ``action="discrete:K"`` (K from 2 to 1024): ``Discrete(K)`` (int64), level
    ``k`` commanding the continuous action ``-1 + 2k/(K-1)``, i.e. K
    coefficients equally spaced on the same logarithmic map, ``d_min`` at
    ``k = 0`` and ``d_max`` at ``k = K-1`` exactly (reference set, K = 5:
    1125, 4000, 14230, 50610, 180000 N s/m). ``discrete:2`` is bang-bang
    between the damper's limits, the form of the oracle's schedules. An
    action that is not an integer in ``[0, K)`` raises ``ValueError`` (no
    clipping: a wrong index is a bug). A level steps exactly as the
    continuous action of its value (same kernel, tested bit for bit);
    ``damper_coefficient`` takes the space's actions, ``core.levels`` holds
    the levels' continuous values. The vector environment's space is
    ``MultiDiscrete([K] * num_envs)``, ``SB3VecEnv``'s ``Discrete(K)``.

    ## Observation Space

    ``Box(float32)`` of one fixed length whatever the hanger (absent bodies
    read 0; the hanger type is one-hot). All values are normalized by fixed
    scales (the same for every scenario, so the agent sees physical
    differences between scenarios). Position ``s = (x_S + L) / L``: the grip's
    position along the trumpet (``x_S`` the sheave's x, ``L`` the trumpet
    length): below 0 in the approach, 0 at the mouth, 1 at the hinge, above 1
    on the rail. Bounds (Min, Max below): every normalized channel is
    clipped to them; a valid entry stays far inside [-100, 100].

    ``observation="full"`` (16 values):

    | Num | Observation                                  | Scale / encoding            | Min  | Max |
    |-----|----------------------------------------------|-----------------------------|------|-----|
    | 0   | vehicle angle phi_1                          | / 0.2 rad                   | -100 | 100 |
    | 1   | vehicle angle phi_2 (0 if absent)            | / 0.2 rad                   | -100 | 100 |
    | 2   | vehicle angle phi_3 (0 if absent)            | / 0.2 rad                   | -100 | 100 |
    | 3   | vehicle rate dphi_1                          | / 1 rad/s                   | -100 | 100 |
    | 4   | vehicle rate dphi_2 (0 if absent)            | / 1 rad/s                   | -100 | 100 |
    | 5   | vehicle rate dphi_3 (0 if absent)            | / 1 rad/s                   | -100 | 100 |
    | 6   | trumpet angle phi_T                          | / 0.02 rad                  | -100 | 100 |
    | 7   | trumpet rate dphi_T                          | / 0.2 rad/s                 | -100 | 100 |
    | 8   | grip position along the trumpet s            | (x_S + L) / L               | -100 | 100 |
    | 9   | line speed                                   | / 3 m/s                     | 0    | 100 |
    | 10  | damper coefficient now (actuator state)      | inverse action map          | -1   | 1   |
    | 11  | contact force F_N (trumpet + rail) now       | / F_ref                     | 0    | 100 |
    | 12  | running peak of F_N (every integration step) | / F_ref                     | 0    | 100 |
    | 13  | hanger is rigid                              | one-hot                     | 0    | 1   |
    | 14  | hanger is articulated                        | one-hot                     | 0    | 1   |
    | 15  | hanger is double_articulated                 | one-hot                     | 0    | 1   |

    ``observation="sensors"`` (9 values, what a terminal can measure):

    | Num | Observation                                  | Scale / encoding            | Min  | Max |
    |-----|----------------------------------------------|-----------------------------|------|-----|
    | 0   | trumpet angle phi_T (encoder)                | / 0.02 rad                  | -100 | 100 |
    | 1   | trumpet rate dphi_T                          | / 0.2 rad/s                 | -100 | 100 |
    | 2   | contact force F_N (load cells, trumpet+rail) | / F_ref                     | 0    | 100 |
    | 3   | peak-hold of the load-cell force             | / F_ref                     | 0    | 100 |
    | 4   | grip position along the trumpet s            | (x_S + L) / L               | -100 | 100 |
    | 5   | line speed                                   | / 3 m/s                     | 0    | 100 |
    | 6   | hanger is rigid (known configuration)        | one-hot                     | 0    | 1   |
    | 7   | hanger is articulated                        | one-hot                     | 0    | 1   |
    | 8   | hanger is double_articulated                 | one-hot                     | 0    | 1   |

    Channels 0-5 may carry Gaussian noise (``sensor_noise``, std in the
    normalized units above, one number or six) and a delay of whole control
    steps (``sensor_delay``); the hanger code carries neither. The running
    peak is in both modes because the reward depends on it.

    ## Rewards

    Per step, with ``E = E_vehicle + E_contact`` (the vehicle's energy with
    the tyre's spring energy, so that the return does not depend on where in
    a bounce against the rail the episode ends) and ``F_peak`` the running
    peak contact force over every integration step (trumpet and rail)::

        r = w_E * (E_before - E_after) / E_ref - w_F * (F_peak_after - F_peak_before) / F_ref

    so the episode return is exactly the designer's objective
    ``w_E * (energy taken out of the vehicle) / E_ref - w_F * (peak contact force) / F_ref``
    (``info["summary"]["objective"]`` on the last step). ``E_ref`` is the
    vehicle's energy at the 0.2 rad design swing of its lowest mode (per
    scenario: it follows the carrier mass), so the energy term is the
    fraction of a design swing taken out. ``F_ref = 50 kN`` (argument
    ``reference_force``, the same for every scenario so that peaks compare
    across scenarios) is the order of the reference entry's passive peak
    (51.5 kN at its passive 4950 N s/m), so the peak term is about 1 for an
    entry as hard as the reference. The default weights ``w_E = w_F = 1``
    (argument ``reward_weights``) say: taking a whole design swing's energy
    out is worth one reference load. Both terms are then O(1) over the
    default distribution (random actions, 200 episodes, 1st to 99th
    percentile: energy term -3.3 to +0.8, peak term 0 to -2.5), and over the damper range they mostly pull apart (more
    damping lowers the peak of a hard entry but lets the rope drive pump
    more energy into the swing), so neither dominates. Energy removed can be
    negative: the rope drive does work through the sloped walls. The terms
    are in ``info`` every step: ``reward_energy``, ``reward_peak``,
    ``energy_removed`` [J], ``peak_rise`` [N]. An optional comfort term,
    ``reward_weights={"comfort": w_C}`` (default 0: no term), adds
    ``-w_C * (rise of the running peak |a| at the passenger point) / g``
    (docs/model.md, section 9), so the return also charges the hardest
    passenger load in g.

    ## Starting State

    ``reset`` draws a scenario from ``distribution`` with ``self.np_random``
    (default ``envs.scenarios.DEFAULT_DISTRIBUTION``, now ``envelope``: the
    operating envelope, line speed 1 to 7 m/s, the empty carrier to 800 kg
    of payload, swing amplitude 0 to 0.25 rad and any phase; ``"legacy"``:
    the default up to issue 11, 2 to 6 m/s, carrier mass 1 to 2 times the
    set's, 0.05 to 0.2 rad, any phase; see ``envs.scenarios``), then applies ``reset(options={...})``:
    dotted scenario keys as in the CLI's ``--set`` (``{"speed": 4.0,
    "vehicle.bodies.1.masses.0.mass": 600.0, "swing.phase": 1.0}``), set
    exactly; ``"params"`` selects a parameter set (then the draw is not used);
    ``"distribution"`` (any value of the argument) draws this episode from
    another distribution, with the same generator (later resets go back to
    the argument's). Unknown or invalid keys raise
    ``ScenarioError`` (a ``ValueError``) naming the key. At t = 0 the sheave
    is ``approach`` before the mouth, the trumpet at rest, the vehicle in its
    initial swing.

    ## Episode End

    * Termination: the sheave leaves the fixed rail (x = ``rail_length``),
      at exactly the time the simulator's run ends (the last control step is
      cut there). The final ``info["summary"]`` carries the episode summary:
      ``peak_contact_force`` (total, ``_trumpet``, ``_rail``),
      ``energy_transferred``, ``residual_swing``, ``contact_time``,
      ``damper_work`` and more, and ``objective``.
    * Termination with ``info["status"] == "mouth_outside"``: the sheave
      reached the mouth behind a lip (the mouth too narrow for the swing: a
      scenario error the default distribution excludes).
    * No truncation: an entry lasts (length + approach + rail) / speed, about
      200 steps at 3 m/s. A non-finite state raises ``SimulationError``.
      Stepping after the end raises ``RuntimeError``.

    ## Info

    ``reset`` returns:

    | key         | type  | meaning                                                         |
    |-------------|-------|-----------------------------------------------------------------|
    | t           | float | time [s], 0                                                     |
    | E_ref       | float | the reward's energy scale [J] for this scenario                 |
    | F_ref       | float | the reward's force scale [N]                                    |
    | damper      | float | the actuator's starting coefficient [N s/m] (the passive one)   |
    | overrides   | dict  | the scenario keys drawn and given in ``options`` (dotted keys)  |

    ``step`` returns:

    | key             | type  | meaning                                                         |
    |-----------------|-------|-----------------------------------------------------------------|
    | t               | float | time at the end of the step [s]                                 |
    | damper          | float | the damper coefficient at the end of the step [N s/m]           |
    | damper_command  | float | the coefficient the action commands [N s/m]                     |
    | contact_force   | float | F_N at the end of the step, trumpet + rail [N]                  |
    | reward_energy   | float | the reward's energy term                                        |
    | reward_peak     | float | the reward's peak term (<= 0)                                   |
    | energy_removed  | float | energy taken out of the vehicle in the step [J]                 |
    | peak_rise       | float | rise of the running peak of F_N in the step [N]                 |
    | carrier_acceleration_lateral | float | a_y of the carrier's centre at the end of the step [m/s^2] |
    | carrier_acceleration_vertical | float | a_z of the carrier's centre there [m/s^2]          |
    | reward_comfort  | float | the reward's comfort term (0 unless weighted)                   |
    | acceleration_peak_rise | float | rise of the passenger point's running peak |a| [m/s^2]  |
    | status          | str   | last step only: ``rail_end`` or ``mouth_outside``               |
    | summary         | dict  | last step only: the episode summary (below)                     |

    ``summary`` (also ``episode_summary()`` at any time): ``status``, ``t``,
    ``peak_contact_force`` [N] (with ``_trumpet`` and ``_rail``),
    ``time_of_peak`` [s], ``impulse`` [N s], ``contact_time`` and
    ``rail_contact_time`` [s], ``n_contacts``, ``max_trumpet_angle`` [rad],
    ``energy_transferred`` [J, taken out of the vehicle], ``damper_work`` [J],
    ``residual_swing`` [rad], ``E_ref``, ``F_ref`` and ``objective`` (the
    episode's return); docs/model.md, section 5 defines them.

    ## Arguments

    ```python
    import terminal_entry, gymnasium as gym
    env = gym.make("TerminalEntry-v0", params="gondola", observation="sensors")
    ```

    | argument          | type                                   | default       | meaning |
    |-------------------|----------------------------------------|---------------|---------|
    | `params`          | str, path, dict or None                | `None`        | None: `reference`; a parameter set (`reference`, `chair`, `gondola`, `gondola_double`), scenario YAML or a mapping merged over `reference`; compliant contact |
    | `distribution`    | str, `ScenarioDistribution`, dict or None | `"default"` | scenario draw at reset: `"default"` (`envs.scenarios.DEFAULT_DISTRIBUTION`), a named distribution (`"legacy"`, `"envelope"`), a suite (`"train"`, `"validation"`, `"test"`, `"envelope/test"`, ...: one of its entries, uniformly; `"suite:envelope"` for the envelope grid, since names are read as distributions first), a distribution or a mapping of its ranges, or `None` (always `params`) |
    | `control_dt`      | float                                  | `0.01`        | control step [s] |
    | `actuator_tau`    | float                                  | `0.015`       | actuator time constant [s]; 0: an ideal damper |
    | `observation`     | str                                    | `"full"`      | `"full"` or `"sensors"` |
    | `sensor_noise`    | float or 6 floats                      | `0.0`         | std of the sensor channels (normalized units; `"sensors"` only) |
    | `sensor_delay`    | float                                  | `0.0`         | delay of the sensor channels [s], whole control steps (`"sensors"` only) |
    | `reward_weights`  | dict or None                           | `None`        | `{"energy": w_E, "peak": w_F}`; None: 1 and 1 |
    | `reference_force` | float                                  | `5e4`         | `F_ref` [N] |
    | `render_mode`     | str or None                            | `None`        | `"rgb_array"` or `"human"` (a window; needs a display): top view of the trumpet (rest and current position), the sheave and its path, the contact-force trace |
    | `action`          | str                                    | `"continuous"` | `"continuous"` (the Box above) or `"discrete:K"` (K damper levels, Action Space) |

    Invalid arguments raise ``ValueError`` / ``ScenarioError`` naming the
    argument or key.

    ## Version History

    * v0: initial version (compliant contact, logarithmic action map,
      observation modes ``full`` and ``sensors``).
    * v0, later additions that leave the defaults bit for bit as they were
      (so no new version): ``action="discrete:K"``; the named distributions
      (``"legacy"``, ``"envelope"``) and ``DIST/NAME`` suites for
      ``distribution``; the ``"distribution"`` reset option.
    * v0, issue 12: the default distribution is ``envelope`` (it was
      ``legacy``: ``distribution="legacy"`` gives the earlier resets bit for
      bit), and the reference set's spring and damper act at 3.0 m instead
      of 4.5 m with the coefficients scaled by 2.25 (the same moments, so the
      same dynamics to rounding; the damper range in N s/m is 1125 to
      180000). The id stays ``v0``: the mission names it, and the earlier
      behaviour is one argument away.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 100}

    def __init__(self, params: str | os.PathLike | Mapping[str, Any] | None = None,
                 distribution: str | ScenarioDistribution | Mapping[str, Any] | None = "default",
                 control_dt: float = C.DEFAULT_CONTROL_DT, actuator_tau: float = C.DEFAULT_TAU,
                 observation: str = "full", sensor_noise: float | Sequence[float] = 0.0,
                 sensor_delay: float = 0.0, reward_weights: Mapping[str, float] | None = None,
                 reference_force: float = C.DEFAULT_F_REF, render_mode: str | None = None,
                 action: str = "continuous") -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None, 'human' or 'rgb_array', got {render_mode!r}")
        self.core = C.EnvCore(params, distribution, control_dt, actuator_tau, observation,
                              sensor_noise, sensor_delay, reward_weights, reference_force, action)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": max(1, int(round(1.0 / self.core.control_dt)))}
        self.action_space = self.core.action_space
        self.observation_space = self.core.observation_space
        self._scenarios = C.EpisodeScenarios(self.core, 1)
        self.overrides = {}
        self._rows = np.zeros((1, C.ROW_SIZE))     # the entry's arrays, one row (envs.core)
        self._bind()
        self._buf = self.core.new_sensor_buffer(1)
        self._code = None
        self._renderer = None

    def _bind(self):
        """Named views of the row (rebuilt after unpickling: pickle copies views apart)."""
        self._row = self._rows[0]
        v = C.row_views(self._row)
        self._p, self._aux, self._y, self._ctl = v["p"], v["aux"], v["y"], v["ctl"]
        self._stats, self._cs, self._terms = v["stats"], v["cs"], v["terms"]
        self._obs64 = self._rows[:, C.O_OBS:C.O_OBS + self.core.obs_dim]
        self._obs_row = self._obs64[0]

    _VIEWS = ("_row", "_p", "_aux", "_y", "_ctl", "_stats", "_cs", "_terms", "_obs64", "_obs_row")

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k not in self._VIEWS}

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._bind()

    # ------------------------------------------------------------------
    def _rng_of(self, row):
        return self.np_random

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        drawn = self.core.draw(self.np_random, options)
        self._p[:], self._y[:], self._aux[:], s = self.core.prepare(drawn, options)
        self._scenarios.set(0, s, drawn, options)
        self.overrides = {k: v for k, v in {**drawn, **(options or {})}.items() if k != "distribution"}
        C.row_reset(self._row)
        if self.core.sensor_model:
            self.core.sensor_reset(self._buf, (0,), self._obs64, self._rng_of)
        self._code = C.CODE_RUNNING
        if self.render_mode is not None:
            self._render_reset()
        info = {"t": 0.0, "E_ref": float(self._aux[C.A_EREF]), "F_ref": self.core.f_ref,
                "damper": float(self._ctl[C.K_D]), "overrides": self.overrides}
        return self._obs_row.astype(np.float32), info

    def step(self, action: np.ndarray | Sequence[float] | float) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._code != C.CODE_RUNNING:
            raise RuntimeError("the episode has ended (or reset() was not called): call reset()")
        a = self._continuous(action)
        code = C.row_step(self._row, a)
        if code == C.CODE_NONFINITE:
            self._code = code
            raise SimulationError("the simulation blew up (non-finite state) after "
                                  + state_text(self._ctl[C.K_T], self._y, int(self._p[Lo.P_NB])))
        self._code = code
        if self.core.sensor_model:
            self.core.sensor_step(self._buf, (0,), self._obs64, self._rng_of, self._ctl[C.K_STEP:C.K_STEP + 1])
        r, r_e, r_p, de, dpeak, d, dcmd, fn, ay, az, r_c, dacc = self._terms.tolist()
        info = {"t": float(self._ctl[C.K_T]), "damper": d, "damper_command": dcmd, "contact_force": fn,
                "reward_energy": r_e, "reward_peak": r_p, "energy_removed": de, "peak_rise": dpeak,
                "carrier_acceleration_lateral": ay, "carrier_acceleration_vertical": az,
                "reward_comfort": r_c, "acceleration_peak_rise": dacc}
        terminated = code != C.CODE_RUNNING
        if terminated:
            info["status"] = C.STATUS_NAMES[code]
            info["summary"] = self.episode_summary()
        if self.render_mode is not None:
            self._render_update()
        return self._obs_row.astype(np.float32), r, terminated, False, info

    def _continuous(self, action) -> float:
        """The continuous action value of ``action`` (a level's for ``discrete:K``)."""
        if self.core.levels is None:
            return action_value(action)
        arr = real_actions(action)
        if arr.size != 1:
            raise ValueError(f"action: expected one integer, got shape {arr.shape}")
        return float(self.core.discrete_actions(arr.reshape(1), np.ones(1, dtype=bool), single=True)[0])

    # ------------------------------------------------------------------
    def episode_summary(self) -> dict[str, Any]:
        """The summary of the episode so far (complete once it has terminated)."""
        return self.core.summary(self._p, self._aux, self._y, self._ctl, self._stats,
                                 self._code)

    def damper_coefficient(self, action: np.ndarray | Sequence[float] | float) -> float:
        """The damper command [N s/m] an action (of the action space) maps to in the current scenario."""
        p = self._p if self._code is not None else self.core.entry(self.core.base)[0]
        return float(C.action_to_damper(TerminalEntryEnv._continuous(self, action), p[Lo.P_DMIN], p[Lo.P_DMAX]))

    def damper_action(self, d: float) -> float:
        """The continuous action whose command is ``d`` [N s/m] (inverse of the
        logarithmic map; with ``discrete:K`` the levels are its values
        ``core.levels``)."""
        p = self._p if self._code is not None else self.core.entry(self.core.base)[0]
        return float(C.damper_to_action(float(d), p[Lo.P_DMIN], p[Lo.P_DMAX]))

    @property
    def scenario(self):
        """The episode's validated :class:`Scenario` (None before the first reset)."""
        return self._scenarios[0]

    @property
    def state(self) -> np.ndarray:
        """(t, physics state vector, layout S_*) copy, float64."""
        return np.concatenate([[self._ctl[C.K_T]], self._y])

    # ------------------------------------------------------------------
    def _render_reset(self):
        from .render import Renderer
        if self._renderer is None:
            self._renderer = Renderer(self.scenario)
        self._renderer.reset(0.0, self._y, scenario=self.scenario, contact_sample=self._cs,
                             d=float(self._ctl[C.K_D]))
        if self.render_mode == "human":
            self._show()

    def _render_update(self):
        self._renderer.update(self._ctl[C.K_T], self._y, self._cs, float(self._ctl[C.K_D]))
        if self.render_mode == "human":
            self._show()

    def _show(self):
        # no window is possible without a display: say so once, not silently
        if not self._renderer.show() and not getattr(self, "_said_no_window", False):
            self._said_no_window = True
            gym.logger.warn("render_mode='human' shows nothing here: no display, or a non-interactive "
                            "matplotlib backend. Set DISPLAY (or an interactive MPLBACKEND such as "
                            "TkAgg), or use render_mode='rgb_array' and record the frames "
                            "(gymnasium.wrappers.RecordVideo)")

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self._renderer is None:
            raise RuntimeError("call reset() before render()")
        if self.render_mode == "rgb_array":
            return self._renderer.frame()
        self._show()
        return None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
