"""Learning ``mpc``'s plan values from privileged rollouts (``terminal-entry plan-values``).

Why: DAgger on ``mpc``'s actions (training/imitate.py) reached best-passive,
not the expert: an action label says which command ``mpc`` chose, not what
the alternatives would have cost, and a bang-bang choice flips on small
changes of the state. Here every labelled state carries the value of every
candidate, which is what cost-sensitive imitation (AggreVaTe: Ross &
Bagnell 2014) learns from:

* **Labels.** At a state of a rollout, the environment's own row (the true
  entry: its carrier mass and inertia) is copied and every plan of
  ``mpc``'s candidate set (``agents.mpc.MPC.candidates``: 6 constant levels,
  best-passive's coefficient, bang-bang plans with one and two switches) is
  rolled out from it to the episode's end by the same compiled kernel
  (``agents.mpc._plan_returns``, shared prefixes stepped once). The label
  is each plan's return less the return of holding best-passive, and its
  episode peak contact force less best-passive's [N]; best-passive's own
  episode peak from the state is kept beside them (``peak_passive`` [N]:
  which entries set a group's 95th percentile is a matter of absolute
  peaks, which the rises alone do not tell). The labels use what
  the simulator knows and the policy does not (the load): the fit is their
  expectation given the observation.
* **States.** Every ``label_every``-th control step of ``mpc``'s planning
  window (``lead`` steps before the mouth until the hinge). Iteration 0
  rolls the *privileged expert* out: at a labelled state it adopts the
  plan the labels rate best (peak no higher than best-passive's, gain
  above 0), and follows it until the next. Iteration ``i >= 1`` rolls the
  policy of iteration ``i - 1`` out and labels the states it visits
  (DAgger's aggregation: every iteration's data is kept). ``init_policy``
  (a plans folder) rolls iteration 0 out instead of the expert.
  Every sample also records ``mpc``'s online load estimate at that state
  (``agents.mpc.MPC.load_evidence``, run along the roll-in: all 0 before
  the sheave's first contact) and its entry's carrier mass (``mass``; an
  ``init_data`` set written before masses were recorded gets them from the
  train pool its entry indices name, :func:`fill_masses`).
* **Counterfactual loads** (``counterfactual_loads``, with ``mass_input``):
  every labelled state is labelled again under each listed carrier mass
  (``range``: the load range's ends), the same state and observation with
  the row's parameters those of the entry with that carrier (inertia
  scaled with it, as the distribution scales it). A mass-input fit then
  sees the value's dependence on the load at the states it acts in, not
  only across entries (where speed, swing and load vary together); these
  samples have ``counterfactual`` set and never steer the expert.
* **Fit.** An MLP ``observation -> (gain_b, peak rise_b / f_ref)`` for all
  plans (with ``load_inputs`` the load evidence beside the observation;
  with ``mass_input`` the entry's true carrier mass, so the fit is each
  plan's value *given* the load instead of its mean over the loads behind
  an observation), scaled by ``scale``, Huber loss, Adam, on observations normalized
  by the data's statistics; torch on one thread with a seeded generator
  (the same seed, the same weights). The rises are fitted in units of
  ``rise_unit`` [N] (default the plant's reference force, 50 kN), clipped
  at +-``floor`` units: the rule only asks whether a rise is above a margin
  near 0, and a unit of 5 kN weighs a 100 N rise in the loss as a unit of
  50 kN weighs 1 kN (:func:`rise_unit`).
* **Acting** (``agents.plan_values.PlanValues``, ``plans:FOLDER``): the plan
  of highest predicted gain among those with predicted peak rise at most
  ``peak_margin`` and gain above ``min_gain``, its first command, every
  step in the window; best-passive elsewhere.
* **Selection** on validation only: after each fit the policy runs on the
  first ``validation_episodes`` entries of ``DIST/validation`` beside
  best-passive (the same rows, ``training.es.rollout_rows``: the
  evaluator's returns bit for bit); ``best/`` is the best mean return among
  the iterations whose p95 peak contact force is no higher than
  best-passive's there (else the best mean). Test suites and the envelope
  grid are refused.

Run folder (default ``runs/plan_values/TerminalEntry-v0_SEED/``):
``config.yml``, ``args.json``, ``iter_K/`` (model folders), ``best/``,
``iterations.csv`` / ``.json``, ``dataset.npz`` (obs, load, mass, gain, rise,
peak_passive, entry, step, counterfactual, iteration; written before each fit, the labels
being the cost), ``pending.json`` (the rollouts of the iteration being fitted),
``status.json``. ``resume`` goes on from what a killed run left: its data
set, its last fitted iteration (the fit a kill interrupted is done again,
from the saved labels), the same numbers as a run not interrupted.
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path
from typing import Mapping

import numpy as np
import yaml

from terminal_entry.envs.physics.params import ScenarioError
from terminal_entry.envs.physics.run import atomic_write_npz, atomic_write_text

ENV_ID = "TerminalEntry-v0"
ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = ROOT / "configs" / "plan_values.yml"
DEFAULTS = {
    "distribution": "envelope",    # its train suite trains, its validation suite selects
    "iterations": 3,               # 0: the privileged expert's rollouts; then the policy's, relabelled
    "episodes": 200,               # train entries per iteration (cycling through the train pool)
    "edge_episodes": 0,            # extra train entries pushed to the envelope's faces (training.es.edge_entries)
    "edge_probability": 0.5,       # per dimension: put at one end of its range (0: fresh uniform train-class draws)
    "label_every": 4,              # label every k-th control step of the planning window
    "lead": 10,                    # the window starts this many control steps before the mouth (mpc's)
    "net_arch": [256, 256],
    "activation": "relu",
    "ensemble": 1,                 # networks fitted (seeds seed, seed + 1, ...) and averaged: one wider MLP
    "scale": 10.0,                 # targets are multiplied by this for the fit
    "floor": 0.1,                  # gains clipped below at -floor, peak rises at +-floor rise units (module doc)
    "rise_unit": None,             # the force [N] one unit of a peak-rise target is; null: the plant's f_ref (50 kN)
    "epochs": 150,
    "batch_size": 512,
    "learning_rate": 1.0e-3,
    "weight_decay": 0.0,
    "min_gain": 0.0,               # acting: a plan must be predicted to gain more than this
    "peak_margin": 0.0,            # acting: ... and to raise the peak contact force by at most this [N]
    "validation_episodes": 100,
    "block": 4,                    # entries per collection job (the unit of parallel work)
    "train_suite": None,           # default DIST/train
    "validation_suite": None,      # default DIST/validation; never a held-out suite
    "init_data": None,             # dataset.npz of an earlier run: its samples are kept, the iterations go on
    "init_policy": None,           # a plans folder that rolls the first iteration out instead of the expert
    "load_inputs": False,          # the network also reads mpc's online load estimate (agents.plan_values)
    "mass_input": False,           # the network also reads the carrier mass (the true one; acting: asked under loads)
    "counterfactual_loads": None,  # with mass_input: carrier masses [kg] (or "range") every state is labelled under too
}
_POSITIVE_INTS = ("iterations", "episodes", "label_every", "epochs", "batch_size", "block", "ensemble")
DATA_KEYS = ("obs", "load", "mass", "gain", "rise", "peak_passive", "entry", "step", "counterfactual", "iteration")
SAMPLE_KEYS = DATA_KEYS[:-1]       # what a collection returns per sample (the iteration is the run's)
# keys recorded since the first data sets, and what an older set reads for them:
# the mass unknown (plan_values fills it from the pool), best-passive's own peak
# unknown (only a relabel recovers it), every sample the entry's own load
LATER_KEYS = {"mass": np.nan, "peak_passive": np.nan, "counterfactual": False}
ITER_COLUMNS = ("iteration", "episodes", "samples", "rollout_mean_return", "label_seconds", "fit_seconds",
                "loss_end", "val_mean_return", "val_diff", "val_ci_low", "val_ci_high", "val_p95_peak",
                "passive_p95_peak", "window_share_passive")


# --------------------------------------------------------------------------
# configuration

def load_config(path=None, env_id: str = ENV_ID) -> dict:
    """The settings of ``env_id`` in the YAML file ``path`` (default
    ``configs/plan_values.yml``), as written."""
    from .train import config_section
    return config_section(path if path is not None else DEFAULT_CONFIG, env_id)


def resolve_config(config: Mapping, overrides: Mapping | None = None) -> dict:
    """The settings with their defaults, checked (ScenarioError naming ``config.KEY``)."""
    from terminal_entry.agents.plan_values import ACTIVATIONS
    from .imitate import check_net_arch_and_distribution, merged_settings, resolve_suites
    cfg = merged_settings(DEFAULTS, config, overrides)
    for k in _POSITIVE_INTS:
        if not isinstance(cfg[k], int) or isinstance(cfg[k], bool) or cfg[k] < 1:
            raise ScenarioError(f"config.{k}", f"expected an integer >= 1, got {cfg[k]!r}")
    for k in ("lead", "edge_episodes", "validation_episodes"):
        if not isinstance(cfg[k], int) or isinstance(cfg[k], bool) or cfg[k] < 0:
            raise ScenarioError(f"config.{k}", f"expected an integer >= 0, got {cfg[k]!r}")
    for k, lo in (("scale", 0.0), ("learning_rate", 0.0), ("floor", 0.0)):
        if not isinstance(cfg[k], (int, float)) or isinstance(cfg[k], bool) or not cfg[k] > lo:
            raise ScenarioError(f"config.{k}", f"expected a number > {lo:g}, got {cfg[k]!r}")
    u = cfg["rise_unit"]
    if u is not None and (not isinstance(u, (int, float)) or isinstance(u, bool) or not math.isfinite(u) or u <= 0):
        raise ScenarioError("config.rise_unit", f"expected null or a force > 0 N, got {u!r}")
    for k in ("weight_decay", "min_gain", "peak_margin"):
        if not isinstance(cfg[k], (int, float)) or isinstance(cfg[k], bool) or not math.isfinite(cfg[k]):
            raise ScenarioError(f"config.{k}", f"expected a finite number, got {cfg[k]!r}")
    p = cfg["edge_probability"]
    if not isinstance(p, (int, float)) or isinstance(p, bool) or not 0.0 <= p <= 1.0:
        raise ScenarioError("config.edge_probability", f"expected a probability in [0, 1], got {p!r}")
    if cfg["weight_decay"] < 0:
        raise ScenarioError("config.weight_decay", f"expected a number >= 0, got {cfg['weight_decay']!r}")
    if cfg["activation"] not in ACTIVATIONS:
        raise ScenarioError("config.activation", f"expected one of {', '.join(ACTIVATIONS)}, got {cfg['activation']!r}")
    check_net_arch_and_distribution(cfg)
    resolve_suites(cfg)
    for k in ("load_inputs", "mass_input"):
        if not isinstance(cfg[k], bool):
            raise ScenarioError(f"config.{k}", f"expected true or false, got {cfg[k]!r}")
    if cfg["load_inputs"] and cfg["mass_input"]:
        raise ScenarioError("config.mass_input", "give load_inputs (the estimate's evidence) or mass_input "
                                                 "(the carrier mass), not both")
    if cfg["init_data"] is not None:
        cfg["init_data"] = str(init_data_path(cfg["init_data"]))
    if cfg["init_policy"] is not None:
        if cfg["init_data"] is not None:
            raise ScenarioError("config.init_policy", "give init_data (its refit rolls out next) or "
                                                      "init_policy, not both")
        cfg["init_policy"] = str(init_policy_path(cfg["init_policy"]))
    check_counterfactual_loads(cfg)
    return cfg


def check_counterfactual_loads(cfg: Mapping) -> None:
    """``counterfactual_loads``: null, ``range`` or a list of carrier masses
    [kg] > 0, and only with ``mass_input`` (a network that cannot read the
    load would fit the mean over whatever loads the list adds)."""
    v = cfg["counterfactual_loads"]
    if v is None:
        return
    ok = v == "range" or (isinstance(v, list) and v and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0 for x in v))
    if not ok:
        raise ScenarioError("config.counterfactual_loads", f"expected null, range or a list of carrier masses "
                                                           f"> 0 kg, got {v!r}")
    if not cfg["mass_input"]:
        raise ScenarioError("config.counterfactual_loads", "needs mass_input: true (only a network that reads "
                                                           "the carrier mass can use labels under other loads)")


def _under_project(path, exists) -> Path:
    """``path`` as given, else under the project if it is there (``exists``: Path.is_file / is_dir)."""
    p = Path(str(path))
    if not exists(p) and not p.is_absolute() and exists(ROOT / p):
        p = ROOT / p
    return p


def init_policy_path(path) -> Path:
    """``init_policy`` as given, else under the project: a plans folder (ScenarioError naming it)."""
    from terminal_entry.agents.plan_values import load_plan_values
    p = _under_project(path, Path.is_dir)
    try:
        load_plan_values(p)
    except (OSError, ValueError) as e:
        raise ScenarioError("config.init_policy", str(e)) from None
    return p


def init_data_path(path) -> Path:
    """``init_data`` as given, else under the project (ScenarioError naming it)."""
    p = _under_project(path, Path.is_file)
    if not p.is_file():
        raise ScenarioError("config.init_data", f"{str(path)!r}: no such dataset file")
    return p


def load_dataset(path, plans: int | None = None, key: str = "config.init_data") -> dict:
    """An earlier run's ``dataset.npz`` (ScenarioError naming ``key``; with
    ``plans``, also where it holds another number of plans' values)."""
    try:
        with np.load(path) as d:
            data = {k: d[k] for k in DATA_KEYS if k not in LATER_KEYS or k in d.files}
        for k, v in LATER_KEYS.items():
            data.setdefault(k, np.full(len(data["obs"]), v))
    except (OSError, ValueError, KeyError) as e:
        raise ScenarioError(key, f"{str(path)!r} is not a plan-values data set ({e})") from None
    if data["gain"].ndim != 2 or (plans is not None and data["gain"].shape[1] != plans):
        raise ScenarioError(key, f"{str(path)!r} holds {data['gain'].shape[1:]} plan values, "
                                                f"the plan set has {plans}")
    return data


def entry_masses(entries) -> np.ndarray:
    """The carrier mass [kg] of every entry (its carrier key, else the base
    scenario's): what ``mass_input`` trains on."""
    from terminal_entry.envs.scenarios import carrier_key, value_at
    from .evaluate import make_env
    base = make_env().unwrapped.core.base
    ck = carrier_key(base)
    m0 = float(value_at(base.data, ck))
    return np.array([float(e.get(ck, m0)) for e in entries])


def fill_masses(data: dict, pool_entries) -> None:
    """Fill the unknown carrier masses of ``data`` (an ``init_data`` set
    written before they were recorded) from the entries its ``entry``
    indices name in this run's train pool: the pool that set was drawn
    from when the run continues one (ScenarioError naming ``config.init_data``
    where an index lies outside it)."""
    miss = np.isnan(data["mass"])
    if not miss.any():
        return
    idx = data["entry"][miss]
    if idx.min() < 0 or idx.max() >= len(pool_entries):
        raise ScenarioError("config.init_data", f"its samples name train entry {int(idx.max())}, the pool has "
                                                f"{len(pool_entries)}: not this configuration's pool")
    data["mass"] = data["mass"].copy()
    data["mass"][miss] = entry_masses(pool_entries)[idx]


def train_pool(cfg: Mapping) -> list[dict]:
    """The train entries: ``train_suite`` then ``edge_episodes`` edge entries."""
    from . import es
    from .imitate import entries_of
    pool = entries_of(cfg["train_suite"], "train_suite")
    if cfg["edge_episodes"]:
        pool = pool + es.edge_entries(cfg["distribution"], cfg["edge_episodes"], cfg["edge_probability"])
    return pool


# --------------------------------------------------------------------------
# labels on the true entry's row

class Labeller:
    """Every candidate plan's gain and peak rise from a row's state (module doc)."""

    def __init__(self):
        from terminal_entry.agents import make_agent
        from terminal_entry.agents.base import damper_actions
        from .evaluate import make_env
        self.mpc = make_agent("mpc", make_env())
        self.jp = self.mpc.passive_plan
        self.passive_action = float(np.float32(damper_actions(self.mpc.d_passive, self.mpc.plant.d_min,
                                                              self.mpc.plant.d_max)))
        self.min_horizon = max(self.mpc.settings["switches"]) + 1   # every switch inside: one plan set
        self._cand: dict = {}
        self.seconds = 0.0          # wall time spent in label()
        self.first_action = self.candidates(self.min_horizon)[0][:, 0].copy()

    def candidates(self, H: int):
        c = self._cand.get(H)
        if c is None:
            if len(self._cand) > 512:
                self._cand.clear()
            c = self._cand[H] = self.mpc.candidates(H, None)
        return c

    def steps_of(self, row) -> int:
        from terminal_entry.agents.mpc import episode_steps
        from terminal_entry.envs import core as C
        return episode_steps(row[C.O_P:C.O_AUX], self.mpc.core.control_dt)

    def label(self, row, step: int, n_steps: int):
        """(plans (B, H), gain (B,), peak rise [N] (B,), best-passive's episode
        peak [N]) from ``row`` at control step ``step``."""
        from terminal_entry.agents.mpc import NO_BUDGET, _plan_returns
        from terminal_entry.envs import core as C
        t0 = time.perf_counter()
        A, parent, slot, start, soff, snap = self.candidates(max(n_steps - step, self.min_horizon))
        R, PK = np.empty(len(A)), np.empty(len(A))
        snaps = np.empty((max(1, len(snap)), C.ROW_SIZE))
        _plan_returns(row.copy(), A, parent, slot, start, soff, snap, snaps, R, PK, -1, np.inf, NO_BUDGET)
        self.seconds += time.perf_counter() - t0
        return A, R - R[self.jp], PK - PK[self.jp], float(PK[self.jp])

    def loads(self, spec) -> tuple:
        """The carrier masses [kg] of ``counterfactual_loads`` (``range``: the load range's ends)."""
        if spec is None:
            return ()
        return tuple(self.mpc.check_masses) if spec == "range" else tuple(float(x) for x in spec)

    def carrier_params(self, entries, masses) -> dict:
        """{(entry index, mass): the p and aux blocks of ``entries[r]`` with
        carrier ``mass``} for every entry and mass (one vector reset)."""
        from terminal_entry.envs import core as C
        from . import es
        keys = [(r, m) for r in range(len(entries)) for m in masses]
        if not keys:
            return {}
        rows = es.suite_rows([{**entries[r], **self.mpc.overrides(m)} for r, m in keys])
        return dict(zip(keys, rows[:, C.O_P:C.O_Y].copy()))

    def in_window(self, obs: np.ndarray, lead: int) -> bool:
        from terminal_entry.agents.mpc import planning_window
        q = self.mpc.view(obs.reshape(1, -1))
        return bool(planning_window(q.position[0], q.speed[0], self.mpc.plant.trumpet_length,
                                    self.mpc.core.control_dt, lead))


def expert_choice(gain: np.ndarray, rise: np.ndarray, jp: int) -> int:
    """The privileged expert's plan (the policy's rule on the true values:
    the best gain above 0 with no peak rise, else best-passive's)."""
    from terminal_entry.agents.plan_values import select_plans
    return int(select_plans(np.asarray(gain)[None], np.asarray(rise)[None], jp)[0])


def collect_block(policy_folder: str | None, indices, entries, label_every: int, lead: int,
                  counterfactual=None) -> dict:
    """Roll ``entries`` out (the expert without a policy folder, else the
    policy) and label every ``label_every``-th window step (and again under
    every ``counterfactual`` load, a ``counterfactual_loads`` value). Returns
    the samples and per-entry returns."""
    from terminal_entry.envs import core as C
    from . import es
    from terminal_entry.agents.mpc import MPC
    from .evaluate import make_env
    lab = Labeller()
    policy = None
    if policy_folder is not None:
        from terminal_entry.agents.plan_values import PlanValues
        policy = PlanValues(policy_folder).bind(make_env())
    estimator = MPC("mass=auto").bind(make_env())          # the load evidence at every labelled state
    rows0 = es.suite_rows(entries)
    masses = entry_masses(entries)
    cf_loads = lab.loads(counterfactual)
    cf_params = lab.carrier_params(entries, cf_loads)
    obs_dim = lab.mpc.view.obs_dim
    out = {k: [] for k in SAMPLE_KEYS}
    returns = np.zeros(len(entries))
    for r, idx in enumerate(indices):
        row = rows0[r].copy()
        n = lab.steps_of(row)
        k, seen, plan, k0 = 0, 0, None, 0
        est, pstate = estimator.initial_state(1), None
        while True:
            obs = row[C.O_OBS:C.O_OBS + obs_dim].astype(np.float32)
            q = estimator.view(obs)
            evidence = estimator.update_estimate(q, 0, est)
            a = lab.passive_action
            if policy is not None:       # every step: a policy with memory sees the whole entry
                act, pstate = policy.predict(obs, state=pstate)
            if lab.in_window(obs, lead):
                if seen % label_every == 0:
                    A, gain, rise, peak = lab.label(row, k, n)
                    state = {"obs": obs, "load": evidence, "entry": idx, "step": k}
                    labelled = [(masses[r], gain, rise, peak, False)]
                    for m in cf_loads:
                        if abs(m - masses[r]) > 1e-9 * m:             # the entry's own load: labelled above
                            cf = row.copy()
                            cf[C.O_P:C.O_Y] = cf_params[(r, m)]      # the same state, the other carrier
                            labelled.append((m, *lab.label(cf, k, n)[1:], True))
                    for m, g, u, pk, other in labelled:
                        for key, v in {**state, "mass": m, "gain": g, "rise": u, "peak_passive": pk,
                                       "counterfactual": other}.items():
                            out[key].append(v)
                    if policy is None:
                        plan, k0 = A[expert_choice(gain, rise, lab.jp)], k
                seen += 1
                if policy is None:
                    a = plan[k - k0] if plan is not None else a
                else:
                    a = float(act[0])
            estimator.remember(q, 0, est, k, float(np.float32(a)))
            code = C.row_step(row, float(np.float32(a)))
            returns[r] += row[C.O_TERMS + C.T_REWARD]
            k += 1
            if code == C.CODE_NONFINITE:
                from terminal_entry.envs.physics.run import SimulationError
                raise SimulationError(f"plan-values: the rollout of train entry {idx} blew up (non-finite state)")
            if code != C.CODE_RUNNING:
                break
    res = {"obs": np.array(out["obs"], dtype=np.float32).reshape(-1, obs_dim),
           "load": np.array(out["load"]).reshape(len(out["obs"]), -1),
           "mass": np.array(out["mass"], dtype=np.float64),
           "gain": np.array(out["gain"]).reshape(len(out["obs"]), -1),
           "rise": np.array(out["rise"]).reshape(len(out["obs"]), -1),
           "peak_passive": np.array(out["peak_passive"], dtype=np.float64),
           "entry": np.array(out["entry"], dtype=np.int64), "step": np.array(out["step"], dtype=np.int64),
           "counterfactual": np.array(out["counterfactual"], dtype=np.bool_)}
    res.update(returns=returns, indices=np.asarray(indices, dtype=np.int64), label_seconds=lab.seconds)
    return res


def collect(pool, policy_folder, indices, entries, cfg) -> dict:
    from .evaluate import blocks
    jobs = [([indices[j] for j in b], [entries[j] for j in b]) for b in blocks(entries, None, cfg["block"])]
    args = (cfg["label_every"], cfg["lead"], cfg["counterfactual_loads"])
    if pool is None:
        parts = [collect_block(policy_folder, *j, *args) for j in jobs]
    else:
        parts = [f.result() for f in [pool.submit(collect_block, policy_folder, *j, *args) for j in jobs]]
    res = {k: np.concatenate([p[k] for p in parts]) for k in SAMPLE_KEYS}
    srt = np.lexsort((res["mass"], res["counterfactual"], res["step"], res["entry"]))   # independent of the workers
    res = {k: v[srt] for k, v in res.items()}
    order = np.argsort(np.concatenate([p["indices"] for p in parts]), kind="stable")
    res["returns"] = np.concatenate([p["returns"] for p in parts])[order]
    res["label_seconds"] = float(sum(p["label_seconds"] for p in parts))
    return res


# --------------------------------------------------------------------------
# the fit

def fit_inputs(data: Mapping, cfg: Mapping) -> np.ndarray:
    """The network's inputs of the samples: the observation, and with
    ``load_inputs`` the load evidence beside it (``agents.mpc.MPC.load_evidence``),
    with ``mass_input`` the entry's carrier mass [kg]."""
    if cfg["load_inputs"]:
        return np.concatenate([data["obs"], data["load"]], axis=1)
    if cfg["mass_input"]:
        return np.concatenate([data["obs"], np.asarray(data["mass"], dtype=np.float64)[:, None]], axis=1)
    return data["obs"]


def merge_ensemble(members: list) -> list:
    """One MLP whose output is the mean of ``members``' (each [(W, b)] of the
    same shapes, on the same inputs): the first layers side by side, the
    hidden ones block-diagonal, the last stacked and divided by their number.
    So an ensemble acts as one network, in the same folder format."""
    k = len(members)
    if k == 1:
        return members[0]
    out = []
    for j in range(len(members[0])):
        ws, bs = [m[j][0] for m in members], [m[j][1] for m in members]
        if j == 0 and j == len(members[0]) - 1:
            out.append((sum(ws) / k, sum(bs) / k))
        elif j == 0:
            out.append((np.concatenate(ws, axis=1), np.concatenate(bs)))
        elif j == len(members[0]) - 1:
            out.append((np.concatenate(ws, axis=0) / k, sum(bs) / k))
        else:
            w = np.zeros((sum(x.shape[0] for x in ws), sum(x.shape[1] for x in ws)))
            r = c = 0
            for x in ws:
                w[r:r + x.shape[0], c:c + x.shape[1]] = x
                r, c = r + x.shape[0], c + x.shape[1]
            out.append((w, np.concatenate(bs)))
    return out


EXACT_BIAS = "exact: each member's last-layer bias less their mean"   # plan_values.json's member_bias


def folder_members(folder) -> tuple[list, dict, dict]:
    """(members [[(W, b)], ...], arrays, meta) of a model folder: an
    ensemble's members with their own last-layer biases (its exact member
    biases needed), else the one network (ValueError naming the folder)."""
    from terminal_entry.agents.plan_values import MEMBER_BIAS, load_plan_values, split_ensemble
    layers, arrays, meta = load_plan_values(folder)
    k = int(meta.get("ensemble", 1))
    if k == 1:
        return [layers], arrays, meta
    st = split_ensemble(layers, k)
    if st is None or meta.get("member_bias") != EXACT_BIAS or MEMBER_BIAS not in arrays:
        raise ValueError(f"{str(folder)!r}: an ensemble without its members' exact biases cannot be split")
    last = len(st) - 1
    return ([[(w[i] * k, arrays[MEMBER_BIAS][i] + b.reshape(-1)) if j == last else (w[i], b[i].reshape(-1))
              for j, (w, b) in enumerate(st)] for i in range(k)], arrays, meta)


def merge_folders(folders, out) -> Path:
    """One ensemble folder ``out`` of every member of the model ``folders``
    (the same plan set, inputs and scale; e.g. the fits of two iterations:
    a snapshot ensemble), its output the mean over all members. The first
    folder's input normalization is kept and each other's folded into its
    members' first layer (x_j = (x_0 s_0 + m_0 - m_j) / s_j): the same
    values wherever no normalized input reaches the +-10 clip."""
    from terminal_entry.agents.plan_values import input_std, save_plan_values
    members, arrays, meta = folder_members(folders[0])
    s0, m0 = input_std(arrays["obs_var"]), arrays["obs_mean"]
    for f in folders[1:]:
        more, a, m = folder_members(f)
        for k in ("activation", "scale", "f_ref", "plans", "mass_input", "load_inputs"):
            if m.get(k) != meta.get(k):
                raise ValueError(f"{str(f)!r}: its {k} ({m.get(k)!r}) is not {str(folders[0])!r}'s ({meta.get(k)!r})")
        if not np.array_equal(a["first_action"], arrays["first_action"]) or a["obs_mean"].shape != m0.shape:
            raise ValueError(f"{str(f)!r}: another plan set or input than {str(folders[0])!r}'s")
        s = input_std(a["obs_var"])
        for mem in more:
            w, b = mem[0]
            members.append([((s0 / s)[:, None] * w, b + ((m0 - a["obs_mean"]) / s) @ w)] + mem[1:])
    meta = {**{k: v for k, v in meta.items() if k not in ("iteration", "samples")},   # the first folder's fit's
            "ensemble": len(members), "member_bias": EXACT_BIAS, "merged_from": [str(f) for f in folders],
            "trained_by": "training.plan_values.merge_folders of plan-values folders"}
    return save_plan_values(out, merge_ensemble(members), m0, arrays["obs_var"], arrays["first_action"], meta,
                            member_bias(members))


def member_bias(members: list):
    """Each member's last-layer bias less the members' mean, (K, outputs): what
    :func:`merge_ensemble` averages away and the policy's ``kappa`` needs to
    tell the members apart; None for a single network."""
    if len(members) == 1:
        return None
    b = np.stack([m[-1][1] for m in members])
    return b - b.mean(axis=0)


def fit(obs, gain, rise, cfg: Mapping, seed: int, f_ref: float, pool=None):
    """(layers [(W, b)], mean, var, final loss, member bias) of the MLP fitted to
    the labels (clipped at ``floor``: a plan that loses more than that is not
    chosen whatever its exact loss, and the fit's capacity goes to the plans
    that can be). With ``ensemble`` K > 1: K networks on seeds ``seed .. seed
    + K - 1``, merged into one (:func:`merge_ensemble`), with their
    :func:`member_bias`; the loss is their mean. ``pool`` (an executor)
    fits the members side by side, each on one torch thread: the same weights."""
    jobs = [(obs, gain, rise, dict(cfg), seed + j, f_ref) for j in range(cfg["ensemble"])]
    if pool is None or len(jobs) == 1:
        fits = [_fit_one(*j) for j in jobs]
    else:
        fits = [f.result() for f in [pool.submit(_fit_one, *j) for j in jobs]]
    members = [f[0] for f in fits]
    return (merge_ensemble(members), fits[0][1], fits[0][2], float(np.mean([f[3] for f in fits])),
            member_bias(members))


def calibrate_members(folder, entries, label: str) -> dict:
    """Estimate the member biases of an ensemble folder written before they
    were kept (the merged file holds only their mean), and write them into it.

    The members were fitted on the same samples, so on the states the policy
    meets they should agree on average: each member's offset is taken as its
    mean deviation from the ensemble over the window states of the policy's
    own roll-out on ``entries`` (a train suite), and its bias the one that
    makes that mean deviation 0. The layers are not touched:
    the policy at ``kappa=0`` is unchanged. Returns what was written."""
    from terminal_entry.agents.plan_values import MEMBER_BIAS, META, WEIGHTS, PlanValues
    from . import es
    from .evaluate import make_env
    folder = Path(folder)
    seen = []

    class Recording(PlanValues):
        def values(self, raw):
            seen.append(np.array(raw, dtype=np.float64))
            return super().values(raw)

    pol = Recording(folder, kappa=0.0).bind(make_env())
    if pol.members is None:
        raise ValueError(f"plan-values --calibrate-members: {folder} holds a single network, not an ensemble")
    if pol.load_inputs or pol.mass_input:
        raise ValueError(f"plan-values --calibrate-members: {folder} reads the load (load_inputs or mass_input); "
                         "only an observation-only ensemble is calibrated")
    roll_out(pol, es.suite_rows(entries))
    states = np.concatenate(seen)
    y = pol.member_values(states, bias=False)                # (K, n, outputs), the mean bias
    bias = -(y - y.mean(axis=0)).mean(axis=1)                # what centres each member's deviations
    with np.load(folder / WEIGHTS) as d:
        arrays = {k: d[k] for k in d.files}
    arrays[MEMBER_BIAS] = bias
    np.savez_compressed(folder / WEIGHTS, **arrays)
    meta = json.loads((folder / META).read_text())
    meta[MEMBER_BIAS] = (f"calibrated: each member's mean deviation from the ensemble made 0 over {len(states)} "
                         f"window states of the policy's roll-out on {label} ({len(entries)} entries)")
    atomic_write_text(folder / META, json.dumps(meta, indent=2) + "\n")
    return {"states": int(len(states)), "entries": len(entries), "member_bias_rms": float(np.sqrt((bias ** 2).mean())),
            "deviation_rms": float(np.sqrt(((y - y.mean(axis=0)) ** 2).mean()))}


def rise_unit(cfg: Mapping, plant_f_ref: float) -> float:
    """The force [N] one unit of the fit's peak-rise targets stands for: ``rise_unit``,
    else the plant's reference force. It is the folder's ``f_ref``, which the
    policy multiplies the rise outputs by. A smaller unit makes a rise of
    100 N as large a target as a larger gain, near 0 where the rule's sign
    test is, and ``floor`` clips rises at +-floor units (+-500 N at 5 kN),
    so the large rises, whose size the rule never asks, do not take the
    fit's capacity."""
    return float(plant_f_ref if cfg.get("rise_unit") is None else cfg["rise_unit"])


def fit_targets(gain, rise, cfg: Mapping, f_ref: float) -> np.ndarray:
    """What the network is fitted to: each plan's gain and peak rise / ``f_ref``,
    clipped at ``floor`` (module doc), times ``scale``."""
    fl = cfg["floor"]
    return cfg["scale"] * np.concatenate([np.maximum(gain, -fl), np.clip(rise / f_ref, -fl, fl)], axis=1)


def _fit_one(obs, gain, rise, cfg: Mapping, seed: int, f_ref: float):
    import torch as th
    threads = th.get_num_threads()
    th.set_num_threads(1)          # the run's setting, in a worker process too: the same weights
    try:
        return _fit_net(obs, gain, rise, cfg, seed, f_ref)
    finally:
        th.set_num_threads(threads)


def _fit_net(obs, gain, rise, cfg: Mapping, seed: int, f_ref: float):
    import torch as th
    from terminal_entry.agents.plan_values import input_std, normalized_inputs
    x = np.asarray(obs, dtype=np.float64)
    mean, var = x.mean(axis=0), x.var(axis=0)
    xn = normalized_inputs(x, mean, input_std(var))
    y = fit_targets(gain, rise, cfg, f_ref)
    th.manual_seed(seed)
    act = th.nn.Tanh if cfg["activation"] == "tanh" else th.nn.ReLU
    mods, width = [], x.shape[1]
    for h in cfg["net_arch"]:
        mods += [th.nn.Linear(width, h), act()]
        width = h
    mods.append(th.nn.Linear(width, y.shape[1]))
    net = th.nn.Sequential(*mods).double()
    opt = th.optim.Adam(net.parameters(), lr=cfg["learning_rate"], weight_decay=cfg["weight_decay"])
    X, Y = th.from_numpy(xn), th.from_numpy(y)
    gen = th.Generator().manual_seed(seed)
    loss_fn = th.nn.HuberLoss(delta=1.0)
    steps = cfg["epochs"] * max(1, math.ceil(len(X) / cfg["batch_size"]))
    sched = th.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=steps)
    last = math.nan
    for _ in range(cfg["epochs"]):
        perm = th.randperm(len(X), generator=gen)
        tot = 0.0
        for i in range(0, len(X), cfg["batch_size"]):
            b = perm[i:i + cfg["batch_size"]]
            loss = loss_fn(net(X[b]), Y[b])
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            tot += loss.item() * len(b)
        last = tot / len(X)
    lin = [m for m in net if isinstance(m, th.nn.Linear)]
    layers = [(m.weight.detach().numpy().T.copy(), m.bias.detach().numpy().copy()) for m in lin]
    return layers, mean, var, last


# --------------------------------------------------------------------------
# validation

def validation_rows(cfg: Mapping):
    from . import es
    from .imitate import entries_of
    entries = entries_of(cfg["validation_suite"], "validation_suite")[:cfg["validation_episodes"]]
    return es.suite_rows(entries) if entries else None


def passive_reference(rows0, lab: "Labeller"):
    """(returns, peaks [N]) of holding best-passive on ``rows0``: the reference of every score."""
    from . import es
    ret, peak, _ = es.rollout_rows(rows0, lambda o: np.full(len(o), lab.passive_action, np.float32),
                                   lab.mpc.view.obs_dim)
    return ret, peak


def score(folder, rows0, overrides: Mapping | None = None):
    """(returns, peaks [N], share of window steps at best-passive's plan) of the policy in ``folder``."""
    from terminal_entry.agents.plan_values import PlanValues
    from .evaluate import make_env
    pol = PlanValues(folder, **dict(overrides or {})).bind(make_env())
    ret, peak = roll_out(pol, rows0)
    return ret, peak, pol.stats["passive_choices"] / max(1, pol.stats["window_steps"])


def roll_out(pol, rows0):
    """(returns, peaks [N]) of the bound plan-value policy ``pol`` on the
    prepared rows ``rows0`` (``es.suite_rows``), its memory one row per entry."""
    from . import es
    mem = [None]                                  # rows keep their places

    def act(obs):
        a, mem[0] = pol.predict(obs, state=mem[0])
        return a.reshape(-1)
    ret, peak, _ = es.rollout_rows(rows0, act, pol.view.obs_dim)
    return ret, peak


def read_run(run_dir) -> tuple[dict, dict, int, int]:
    """(resolved config, args, iterations labelled, iterations fitted) of a
    plan-values run folder that holds labels; ScenarioError naming
    ``--resume`` if it is not one."""
    p = Path(run_dir)
    try:
        cfg = yaml.safe_load((p / "config.yml").read_text())[ENV_ID]
        args = json.loads((p / "args.json").read_text())
        rows = json.loads((p / "iterations.json").read_text()) if (p / "iterations.json").is_file() else []
        if args.get("method") != "plan-values" or not isinstance(cfg, dict):
            raise ValueError
        with np.load(p / "dataset.npz") as d:
            labelled = int(d["iteration"].max()) + 1
    except (OSError, ValueError, KeyError, TypeError, AttributeError, yaml.YAMLError):
        raise ScenarioError("--resume", f"{str(p)!r} is not a plan-values run folder with labels "
                                        "(config.yml, args.json, dataset.npz)") from None
    # where the run began is a record only: its data set holds those samples now
    began = {k: cfg.pop(k, None) for k in ("init_data", "init_policy")}
    return {**resolve_config(cfg), **began}, args, labelled, (int(rows[-1]["iteration"]) + 1 if rows else 0)


def default_run_dir(seed: int, root="runs") -> Path:
    return Path(root) / "plan_values" / f"{ENV_ID}_{seed}"


def plan_values(cfg: Mapping, run_dir, seed: int = 0, workers: int = 1, progress: bool = True,
                config_file: str | None = None, resume: bool = False) -> dict:
    """Run the iterations with the resolved settings ``cfg`` into ``run_dir``;
    returns the status. ``resume``: go on from the run's data set and last
    fitted iteration to ``cfg["iterations"]`` (a fit the kill interrupted is
    done again: the same numbers as a run planned that long)."""
    import shutil
    import torch as th
    from terminal_entry.agents.plan_values import save_plan_values
    from .evaluate import csv_text
    from .stats import paired_difference_ci
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(run_dir / "config.yml", yaml.safe_dump({ENV_ID: dict(cfg)}, sort_keys=False))
    if not resume:
        atomic_write_text(run_dir / "args.json", json.dumps({"method": "plan-values", "env_id": ENV_ID,
                                                             "seed": int(seed), "workers": int(workers),
                                                             "config_file": config_file}, indent=2) + "\n")
    th.set_num_threads(1)
    say = (lambda s: print(s, file=sys.stderr, flush=True)) if progress else (lambda s: None)
    t_run = time.perf_counter()
    pool_entries = train_pool(cfg)
    lab = Labeller()
    f_ref = rise_unit(cfg, lab.mpc.plant.f_ref)
    val = validation_rows(cfg)
    ref = None
    if val is not None:
        ret, peak = passive_reference(val, lab)
        ref = {"returns": ret, "peaks": peak, "mean_return": float(ret.mean()),
               "p95_peak": float(np.percentile(peak, 95))}
    pool = None
    if workers > 1:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor
        pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"))
    data = {k: [] for k in DATA_KEYS}
    rows, folder, start = [], None, 0

    def fit_and_score(it: int, got: dict | None) -> str:
        cat = {k: np.concatenate(v) for k, v in data.items()}
        if got is not None:       # the rollouts' record; a resumed fit's is the one saved before it
            rec = {"iteration": it, "episodes": len(got["returns"]),
                   "rollout_mean_return": float(got["returns"].mean()), "label_seconds": got["label_seconds"]}
        else:
            rec = pending if pending.get("iteration") == it else {}
        if got is not None or not resume:   # before the fit: the labels are the cost, a resume refits from them
            atomic_write_npz(run_dir / "dataset.npz", cat)
        if got is not None:
            atomic_write_text(run_dir / "pending.json", json.dumps(rec) + "\n")
        t_fit = time.perf_counter()
        layers, mean, var, loss, bias = fit(fit_inputs(cat, cfg), cat["gain"], cat["rise"], cfg, seed, f_ref, pool)
        fit_s = time.perf_counter() - t_fit
        meta = {"activation": cfg["activation"], "scale": float(cfg["scale"]), "lead": int(cfg["lead"]),
                "passive_plan": int(lab.jp), "passive_action": lab.passive_action,
                "min_gain": float(cfg["min_gain"]), "peak_margin": float(cfg["peak_margin"]),
                "f_ref": float(f_ref), "plans": int(len(lab.first_action)),
                "trained_by": "terminal-entry plan-values (training/plan_values.py)", "iteration": it,
                "samples": int(len(cat["obs"])), "seed": int(seed), "distribution": cfg["distribution"],
                "load_inputs": bool(cfg["load_inputs"]), "mass_input": bool(cfg["mass_input"]),
                "ensemble": int(cfg["ensemble"])}
        if bias is not None:
            meta["member_bias"] = EXACT_BIAS
        out = str(save_plan_values(run_dir / f"iter_{it}", layers, mean, var, lab.first_action, meta, bias))
        row = {"iteration": it, "episodes": rec.get("episodes", 0), "samples": int(len(cat["obs"])),
               "rollout_mean_return": rec.get("rollout_mean_return"), "label_seconds": rec.get("label_seconds", 0.0),
               "fit_seconds": fit_s, "loss_end": loss}
        if val is not None:
            ret, peak, share = score(out, val)
            m, lo, hi = paired_difference_ci(ret, ref["returns"])
            row.update(val_mean_return=float(ret.mean()), val_diff=m, val_ci_low=lo, val_ci_high=hi,
                       val_p95_peak=float(np.percentile(peak, 95)), passive_p95_peak=ref["p95_peak"],
                       window_share_passive=share)
        rows.append(row)
        atomic_write_text(run_dir / "iterations.csv",        # a refit's rollout return: an empty cell
                          csv_text([{k: v for k, v in r.items() if v is not None} for r in rows], ITER_COLUMNS))
        atomic_write_text(run_dir / "iterations.json", json.dumps(rows, indent=2) + "\n")
        say(f"plan-values: iteration {it}{'' if rec else ' (init_data refitted)'}: {len(cat['obs'])} samples, "
            + (f"rollouts {row['rollout_mean_return']:.4f}, " if rec else "")
            + (f"validation {row['val_mean_return']:.4f} ({row['val_diff']:+.4f} [{row['val_ci_low']:+.4f}, "
               f"{row['val_ci_high']:+.4f}] vs best-passive, p95 {row['val_p95_peak'] / 1e3:.1f} kN), "
               if val is not None else "") + f"fit {fit_s:.0f} s")
        return out

    pending = {}
    try:
        old = None
        if resume:
            old = load_dataset(run_dir / "dataset.npz", len(lab.first_action), "--resume")
            if (run_dir / "iterations.json").is_file():
                rows = json.loads((run_dir / "iterations.json").read_text())
            if (run_dir / "pending.json").is_file():
                pending = json.loads((run_dir / "pending.json").read_text())
        elif cfg["init_data"] is not None:
            old = load_dataset(cfg["init_data"], len(lab.first_action))
        if old is not None:
            fill_masses(old, pool_entries)
            for k in DATA_KEYS:
                data[k].append(old[k])
            start = int(old["iteration"].max()) + 1
            if rows and rows[-1]["iteration"] == start - 1:
                folder = str(run_dir / f"iter_{start - 1}")        # resumed after its fit and score
            else:
                folder = fit_and_score(start - 1, None)           # init_data's refit, or a fit the kill cut short
        else:
            folder = cfg["init_policy"]
        for it in range(start, cfg["iterations"]):
            idx = [(it * cfg["episodes"] + j) % len(pool_entries) for j in range(cfg["episodes"])]
            got = collect(pool, folder, idx, [pool_entries[i] for i in idx], cfg)
            for k in SAMPLE_KEYS:
                data[k].append(got[k])
            data["iteration"].append(np.full(len(got["obs"]), it, dtype=np.int64))
            folder = fit_and_score(it, got)
    finally:
        if pool is not None and sys.exc_info()[0] is not None:      # an error or a kill: no label job runs on
            from .evaluate import stop_workers
            stop_workers(pool)
        elif pool is not None:
            pool.shutdown()
    if val is not None:
        ok = [r for r in rows if r["val_p95_peak"] <= r["passive_p95_peak"]] or rows
        best_row = max(ok, key=lambda r: r["val_mean_return"])
    else:
        best_row = rows[-1]
    best = best_row["iteration"]
    shutil.rmtree(run_dir / "best", ignore_errors=True)
    shutil.copytree(run_dir / f"iter_{best}", run_dir / "best")
    status = {"finished": True, "resumed": bool(resume), "iterations_done": len(rows), "best_iteration": int(best),
              "best": best_row, "reference": {k: v for k, v in (ref or {}).items() if k in ("mean_return", "p95_peak")},
              "wall_time_s": time.perf_counter() - t_run}          # this invocation: a resume counts from itself
    atomic_write_text(run_dir / "status.json", json.dumps(status, indent=2) + "\n")
    return status
