"""A learned plan-value policy (``plans:FOLDER``): ``mpc``'s choice without its planning.

``mpc`` rates its ~80 candidate plans (constant levels, best-passive's
coefficient, bang-bang plans with one or two switches) by rolling each out
on a model of the entry, tens of ms per control step. This policy learns
instead, from the observation alone, what each plan would gain over holding
``best-passive`` from here to the episode's end, and its rise of the peak
contact force, both as the *true* entry (the carrier it really carries)
would give them: a network ``observation -> (gain_b, peak rise_b)`` for
every plan ``b``, fitted by ``training/plan_values.py`` on rollouts of the
simulator (privileged labels; the policy itself sees only the 16 observed
values). Because the carrier mass is not observed, the fit is the expected
gain over the carriers the training distribution puts behind an
observation, so the choice hedges over the unknown load as ``mpc``'s load
check does, without a check.

Acting, every control step in ``mpc``'s planning window (from ``lead``
steps before the mouth until the hinge): the plan with the highest
predicted gain among those whose predicted peak rise is at most
``peak_margin`` [N] and whose gain exceeds ``min_gain``; its first command.
Holding ``best-passive`` (gain 0, rise 0 by definition) is always allowed,
so the policy falls back to it where no plan is predicted to pay. Outside
the window: ``best-passive``'s command (it changes nothing there). So the
policy is memoryless: one forward pass of a small MLP per control step, in
NumPy.

Folder: ``plan_values.npz`` (layer weights ``W0, b0, W1, b1, ...``, the
observation statistics ``obs_mean``, ``obs_var``, each plan's first command
``first_action``) and ``plan_values.json`` (the activation, the output
scale, ``lead``, ``passive_plan``, ``passive_action``, ``min_gain``,
``peak_margin``, ``f_ref`` and what trained it). ``plans:FOLDER,min_gain=G,peak_margin=N``
overrides the two selection settings; ``kappa=K`` and ``kappa_rise=K`` set the
ensemble's pessimism (below).

Pessimism over an ensemble (``kappa=K``, default 0). An ensemble of K
networks fitted on the same samples from different seeds agrees where the
samples are dense and disagrees where the fit extrapolates: at the
envelope's corners, which a uniform draw covers thinly. With ``kappa`` > 0
each plan is rated by its members' mean gain less ``kappa`` standard
deviations across them, and its peak rise by their mean plus ``kappa``
deviations: a plan the members do not agree pays is not chosen. It needs
the members' own output biases (``member_bias`` in the weights file, each
member's last bias less their mean): ``terminal-entry plan-values`` writes
them; for a folder written before, ``terminal-entry plan-values
--calibrate-members FOLDER`` estimates them from the train suite (module
``training.plan_values``). ``kappa=0`` is the members' mean, the policy
unchanged. What it cannot catch is a plan whose value depends on what the
observation does not hold (the carrier's load before the sheave touches):
there the members agree on the mean over the loads (docs/training.md).

``kappa_rise=K`` sets the pessimism of the peak rises alone (default:
``kappa``'s): each plan's rise is rated at the members' mean plus K
deviations, its gain at their mean less ``kappa``'s. Why apart: issue
12's group criterion is on the peak, so the plan to refuse is one the
members disagree keeps it; lowering the gains as well also refuses plans
they agree keep it but disagree pay, and those cost return only. On validation
``kappa_rise=0.5`` keeps every group's p95 peak at or below best-passive's
for 0.0018 of the return, where ``kappa=0.5`` (both) leaves one group
above for 0.0028 (docs/training.md, "Pessimism on the peak rises alone").

With ``"load_inputs": true`` in the JSON the network reads, beside the
observation, ``mpc``'s online load estimate (``agents.mpc.MPC.estimate``,
``mass=auto``: from the sheave's first contact, the summed one-step
prediction errors of five carrier loads across the range, from the last
observation and action) as ``LOAD_FEATURES`` numbers
(``MPC.load_evidence``). The policy then has memory (the estimate's
state, one row per environment) and costs five one-step model predictions
per control step in contact besides the forward pass.

With ``"mass_input": true`` the network reads the carrier mass [kg] beside
the observation (trained on each entry's true one: the value of a plan
*given* the load) and the policy asks it under ``mpc``'s loads, as
``mpc:mass=auto,loads=auto`` plans and checks: a plan is rated by its
predicted gain at the rated load (the estimate once it is trusted, before
that the load range's middle) and kept only if it is predicted to gain
more than ``min_gain`` there, to lose nothing under every checked load
(the estimate's neighbours one grid step away once trusted, before that
the range's ends) and to raise the peak by at most ``peak_margin`` under
each (:meth:`PlanValues.choose_under_loads`). The mean over the loads a
plain fit learns can hide a plan that pays on light carriers and loads
the full one; this names the load it is asked about. Memory and cost as
with ``load_inputs``, and 3 forward passes per row in the window.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .base import Controller
from .mpc import MPC, S_PLAN, S_PLAN0, S_POS, S_PREV_A, S_STEP, parse_coarse, planning_window, step_count

__all__ = ["PlanValues", "load_plan_values", "save_plan_values", "select_plans", "split_ensemble", "WEIGHTS", "META",
           "ACTIVATIONS", "parse_plans_spec"]

WEIGHTS = "plan_values.npz"
META = "plan_values.json"
ACTIVATIONS = ("tanh", "relu")
SETTINGS = ("min_gain", "peak_margin", "kappa", "kappa_rise")
MEMBER_BIAS = "member_bias"    # (K, outputs): each ensemble member's last-layer bias less the members' mean
SEARCH_SETTINGS = ("search", "coarse", "threads", "prune", "etd", "budget", "delay")  # the plan search's (agents.plan_search)
# the search's integer settings: (least, largest or None, what a valid value is)
SEARCH_INTEGERS = {"search": (0, None, "the number of plans to search, >= 0"),
                   "threads": (1, None, "the search's rollout threads, >= 1"),
                   "prune": (0, 1, "0 or 1: whether the search stops a plan's rollout where its peak passes "
                                   "best-passive's"),
                   "etd": (0, 1, "0 or 1: whether its model integrates the damper's term exactly"),
                   "budget": (0, None, "the model steps a replan may take, >= 0; 0: no limit"),
                   "delay": (0, None, "the control steps a replan is computed over, 0 to mpc's replan")}
CLIP = 10.0                    # normalized observations are clipped to +-10 (VecNormalize's default)
VAR_EPS = 1e-8                 # and divided by sqrt(var + VAR_EPS), as VecNormalize's


def activation(name: str):
    """The hidden layers' nonlinearity of ``name`` (one of ``ACTIVATIONS``)."""
    return np.tanh if name == "tanh" else (lambda x: np.maximum(x, 0.0))


def input_std(var) -> np.ndarray:
    """The standard deviation the fit divides its inputs by, from their variance."""
    return np.sqrt(np.asarray(var) + VAR_EPS)


def normalized_inputs(raw, mean, std) -> np.ndarray:
    """Observations ``raw`` (n, inputs) as the fit normalized its inputs:
    less ``mean``, over ``std`` (:func:`input_std`), clipped at +-``CLIP``."""
    return np.clip((np.asarray(raw, dtype=np.float64) - mean) / std, -CLIP, CLIP)


def mlp_outputs(layers, mean, std, raw, act) -> np.ndarray:
    """The MLP's raw outputs for observations ``raw`` (n, inputs), normalized
    as the fit normalized its inputs (:func:`normalized_inputs`)."""
    x = normalized_inputs(raw, mean, std)
    for j, (w, b) in enumerate(layers):
        x = x @ w + b
        if j < len(layers) - 1:
            x = act(x)
    return x


def scaled_values(x, plans: int, passive_plan: int, scale: float, f_ref: float) -> tuple[np.ndarray, np.ndarray]:
    """(gain, rise [N]) of raw outputs ``x`` (n, 2 * plans); best-passive's plan 0 and 0."""
    x = x / float(scale)
    gain, rise = x[:, :plans].copy(), x[:, plans:] * float(f_ref)
    gain[:, passive_plan] = 0.0
    rise[:, passive_plan] = 0.0
    return gain, rise


def select_plans(gain, rise, passive_plan: int, min_gain: float = 0.0, peak_margin: float = 0.0) -> np.ndarray:
    """The plan per row of ``gain`` / ``rise`` (n, plans): the highest gain
    among the plans that gain more than ``min_gain`` and raise the peak by at
    most ``peak_margin`` [N]; else ``passive_plan`` (holding best-passive,
    always allowed, rated 0). The policy's rule, and with the true values
    the privileged expert's (training/plan_values.py)."""
    ok = (np.asarray(rise) <= peak_margin) & (np.asarray(gain) > min_gain)
    score = np.where(ok, gain, -np.inf)
    score[:, passive_plan] = 0.0
    return np.argmax(score, axis=1)


def save_plan_values(folder, layers, obs_mean, obs_var, first_action, meta: dict, member_bias=None) -> Path:
    """Write a model folder (``layers``: [(W, b), ...], W of shape (in, out);
    ``member_bias``: an ensemble's (K, outputs), module doc)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    arrays = {"obs_mean": np.asarray(obs_mean, float), "obs_var": np.asarray(obs_var, float),
              "first_action": np.asarray(first_action, float)}
    if member_bias is not None:
        arrays[MEMBER_BIAS] = np.asarray(member_bias, float)
    for j, (w, b) in enumerate(layers):
        arrays[f"W{j}"], arrays[f"b{j}"] = np.asarray(w, float), np.asarray(b, float)
    np.savez_compressed(folder / WEIGHTS, **arrays)      # an ensemble's block-diagonal zeros compress away
    (folder / META).write_text(json.dumps(meta, indent=2) + "\n")
    return folder


def load_plan_values(folder) -> tuple[list, dict, dict]:
    """(layers, arrays, meta) of a model folder (ValueError / FileNotFoundError naming it)."""
    folder = Path(folder)
    if not (folder / WEIGHTS).is_file() or not (folder / META).is_file():
        raise FileNotFoundError(f"agent 'plans': {str(folder)!r} holds no {WEIGHTS} and {META} "
                                "(a folder written by terminal-entry plan-values)")
    try:
        meta = json.loads((folder / META).read_text())
        with np.load(folder / WEIGHTS) as d:
            arrays = {k: d[k] for k in d.files}
    except (OSError, ValueError) as e:
        raise ValueError(f"agent 'plans': {folder} is not readable ({e})") from None
    layers = []
    while f"W{len(layers)}" in arrays:
        j = len(layers)
        layers.append((arrays[f"W{j}"], arrays[f"b{j}"]))
    for k in ("activation", "scale", "lead", "passive_plan", "passive_action", "min_gain", "peak_margin", "f_ref"):
        if k not in meta:
            raise ValueError(f"agent 'plans': {folder / META} lacks {k!r}")
    if meta["activation"] not in ACTIVATIONS:
        raise ValueError(f"agent 'plans': activation {meta['activation']!r} is not one of {ACTIVATIONS}")
    nb = len(arrays["first_action"])
    if not layers or layers[-1][0].shape[1] != 2 * nb or layers[0][0].shape[0] != len(arrays["obs_mean"]):
        raise ValueError(f"agent 'plans': {folder} has layers that do not map {len(arrays['obs_mean'])} "
                         f"observations to 2 x {nb} plan values")
    mb = arrays.get(MEMBER_BIAS)
    if mb is not None and mb.shape != (int(meta.get("ensemble", 1)), 2 * nb):
        raise ValueError(f"agent 'plans': {folder / WEIGHTS} has {MEMBER_BIAS} of shape {mb.shape}, not "
                         f"({int(meta.get('ensemble', 1))}, {2 * nb}): one row per ensemble member")
    return layers, arrays, meta


def split_ensemble(layers, k: int):
    """The members of a merged ensemble (``training.plan_values.merge_ensemble``)
    as stacked layers [(W (K, in, out), b)], the first W (K, in, h) on the
    shared input, the hidden ones (K, h, h), the last (K, h, out) with the
    merged bias (the mean, added once); or None where ``k`` is 1, there is a
    single layer, or a hidden layer is not block-diagonal (then the merged
    layers are used as stored). The same output to rounding, 1/K of the
    hidden layers' multiply-adds: the stored dense blocks are mostly zeros."""
    if k <= 1 or len(layers) < 2 or any(w.shape[1] % k for w, _ in layers[:-1]):
        return None
    out = []
    for j, (w, b) in enumerate(layers):
        h_out = w.shape[1] // k
        if j == 0:
            out.append((w.reshape(w.shape[0], k, h_out).transpose(1, 0, 2).copy(), b.reshape(k, 1, h_out)))
            continue
        h_in = w.shape[0] // k
        blocks = w.reshape(k, h_in, -1)                  # member i's rows
        if j == len(layers) - 1:
            out.append((blocks.copy(), b))
            continue
        diag = np.stack([blocks[i, :, i * h_out:(i + 1) * h_out] for i in range(k)])
        if np.count_nonzero(w) != np.count_nonzero(diag):
            return None                                  # not block-diagonal: not a merged ensemble
        out.append((diag, b.reshape(k, 1, h_out)))
    return out


def parse_plans_spec(arg: str) -> tuple[str, dict]:
    """``FOLDER[,min_gain=G][,peak_margin=N][,kappa=K][,search=K[,coarse=F][,threads=N][,prune=0][,etd=1][,budget=S][,delay=D]]``
    -> (folder, overrides; ``search`` an integer >= 0: the best-rated plans ``mpc`` searches, agents.plan_search;
    ``coarse`` its model's step factor, ``threads`` its rollouts' threads, ``prune`` whether its
    rollouts stop where a plan's peak passes best-passive's, ``etd`` whether its model integrates
    the damper's term exactly, agents.mpc; ``budget`` the model steps a replan may take, ``delay``
    the control steps its computation spans)."""
    parts = [p.strip() for p in arg.split(",")]
    folder, over = parts[0], {}
    if not folder:
        raise ValueError("agent 'plans': give the model folder, plans:FOLDER")
    for part in parts[1:]:
        k, sep, v = (x.strip() for x in part.partition("="))
        if not sep or k not in SETTINGS + SEARCH_SETTINGS:
            raise ValueError(f"agent 'plans': expected {', '.join(SETTINGS + SEARCH_SETTINGS[:-1])} or "
                             f"{SEARCH_SETTINGS[-1]}=VALUE after the folder, got {part!r}")
        if k == "coarse":
            over[k] = parse_coarse("plans", v)
            continue
        if k in SEARCH_INTEGERS:
            lo, hi, what = SEARCH_INTEGERS[k]
            if not v.isdigit() or int(v) < lo or (hi is not None and int(v) > hi):
                raise ValueError(f"agent 'plans': {k}={v!r} is not valid ({what})")
            over[k] = int(v)
            continue
        try:
            x = float(v)
        except ValueError:
            x = math.nan
        if not math.isfinite(x):
            raise ValueError(f"agent 'plans': {k}={v!r} is not a finite number")
        if k in ("kappa", "kappa_rise") and x < 0:
            raise ValueError(f"agent 'plans': {k}={v!r} is not valid (the ensemble's standard deviations "
                             "a plan's rating is lowered by, >= 0)")
        over[k] = x
    for k in SEARCH_SETTINGS[1:]:
        if k in over and not over.get("search"):
            raise ValueError(f"agent 'plans': {k}= sets the model of the plan search; give search=K too")
    return folder, over


class PlanValues(Controller):
    """The plan-value policy (module doc)."""

    name = "plans"
    requires = "full"

    def __init__(self, folder, **overrides):
        super().__init__()
        self.folder = Path(folder)
        self.layers, arrays, self.meta = load_plan_values(self.folder)
        self.mean, self.std = arrays["obs_mean"], input_std(arrays["obs_var"])
        self.first_action = arrays["first_action"]
        self.nb = len(self.first_action)
        self.jp = int(self.meta["passive_plan"])
        self.settings = {k: float(self.meta.get(k, 0.0)) for k in SETTINGS if k != "kappa_rise"}
        self.settings.update(overrides)
        # the rises' pessimism is kappa's unless set (in the folder or the spec)
        self.settings.setdefault("kappa_rise", float(self.meta.get("kappa_rise", self.settings["kappa"])))
        self.act = activation(self.meta["activation"])
        self.members = split_ensemble(self.layers, int(self.meta.get("ensemble", 1)))
        self.member_bias = arrays.get(MEMBER_BIAS)
        pessimism = [(k, self.settings[k]) for k in ("kappa", "kappa_rise") if self.settings[k] > 0]
        if pessimism and (self.members is None or self.member_bias is None):
            raise ValueError(f"agent 'plans': {pessimism[0][0]}={pessimism[0][1]:g} needs an ensemble with its "
                             f"members' output biases; {self.folder} has " + (
                                 "a single network" if self.members is None else
                                 f"no {MEMBER_BIAS} (terminal-entry plan-values --calibrate-members FOLDER)"))
        self.stats = {"window_steps": 0, "passive_choices": 0}      # counters over predict's calls
        self.load_inputs = bool(self.meta.get("load_inputs", False))
        self.mass_input = bool(self.meta.get("mass_input", False))
        self.estimator = None
        if self.load_inputs or self.mass_input:
            self.state_size = S_PLAN                # mpc's state up to its plan: the estimate's memory

    def bind(self, env):
        super().bind(env)
        if self.state_size:
            self.estimator = MPC("mass=auto").bind(env)
        return self

    def initial_state(self, n: int):
        st = super().initial_state(n)
        if st is not None:
            st[:, S_POS] = -np.inf                  # as mpc's: no step seen yet
            st[:, S_PLAN0] = -1.0
        return st

    def inputs(self, q, state) -> np.ndarray:
        """The network's inputs for every row of ``q``: the observation, and
        with ``load_inputs`` the load estimate after this step's evidence
        (updating ``state``)."""
        if not self.load_inputs:
            return q.raw
        ev = np.stack([self.estimator.update_estimate(q, i, state, owner=self) for i in range(q.n)])
        return np.concatenate([q.raw, ev], axis=1)

    def values(self, raw) -> tuple[np.ndarray, np.ndarray]:
        """(predicted gain over holding best-passive, predicted peak rise [N]),
        each (n, plans), for normalized observations ``raw`` (n, obs_dim);
        with ``kappa`` or ``kappa_rise`` > 0 the ensemble's pessimistic ones (module doc)."""
        k, kr = self.settings["kappa"], self.settings["kappa_rise"]
        if k > 0 or kr > 0:
            y = self.member_values(raw)             # (K, n, outputs)
            gain = y[..., :self.nb].mean(axis=0) - k * y[..., :self.nb].std(axis=0)
            rise = y[..., self.nb:].mean(axis=0) + kr * y[..., self.nb:].std(axis=0)
            return self._scaled(np.concatenate([gain, rise], axis=1))
        if self.members is None:
            return self._scaled(mlp_outputs(self.layers, self.mean, self.std, raw, self.act))
        return self._scaled(self._member_shares(raw).sum(axis=0) + self.members[-1][1])

    def _member_shares(self, raw) -> np.ndarray:
        """The K members side by side, (K, n, outputs): each one's last layer
        without its bias, as the merged file holds it (its share / K)."""
        x = normalized_inputs(raw, self.mean, self.std)
        last = len(self.members) - 1
        for j, (w, b) in enumerate(self.members):
            x = np.matmul(x, w)
            if j < last:
                x = self.act(x + b)
        return x

    def member_values(self, raw, bias: bool = True) -> np.ndarray:
        """Each ensemble member's raw outputs (K, n, outputs) for observations
        ``raw``: its gains and peak rises / ``f_ref``, times ``scale``; with
        ``bias`` its own last bias (``member_bias``), else the members' mean
        bias (what the merged file holds)."""
        if self.members is None:
            raise ValueError(f"agent 'plans': {self.folder} holds a single network, not an ensemble")
        x = len(self.members[-1][0]) * self._member_shares(raw) + self.members[-1][1]
        if bias:
            if self.member_bias is None:
                raise ValueError(f"agent 'plans': {self.folder} has no {MEMBER_BIAS}")
            x = x + self.member_bias[:, None, :]
        return x

    def _scaled(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(gain, rise [N]) of raw outputs ``x`` (n, outputs): :func:`scaled_values`."""
        return scaled_values(x, self.nb, self.jp, self.meta["scale"], self.meta["f_ref"])

    def values_at(self, raw, masses) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`values` of observations ``raw`` (n, obs_dim), a mass-input
        network asked at carrier ``masses`` [kg] (n,), one per row (ignored
        by a network without the mass input)."""
        return self.values(np.column_stack([raw, masses]) if self.mass_input else raw)

    def choose(self, raw) -> np.ndarray:
        """The chosen plan per row (:func:`select_plans` on the predicted values)."""
        gain, rise = self.values(raw)
        return select_plans(gain, rise, self.jp, self.settings["min_gain"], self.settings["peak_margin"])

    def loads_of(self, q, i: int, state) -> tuple:
        """mass_input: the carrier masses row ``i`` is rated and checked under
        (after this step's evidence), the rated one first: ``mpc``'s online
        estimate and its neighbours once it is trusted (``mpc:mass=auto,loads=auto``),
        before that the model's middle load and the load range's ends."""
        step_count(self, state, i, q.position[i])
        self.estimator.estimate(q, i, state)
        return self.held_loads(state, i)

    def choose_under_loads(self, q, state, rows) -> np.ndarray:
        """mass_input: the chosen plan of each of ``rows``: the highest gain
        predicted under the rated load among the plans predicted to gain
        more than ``min_gain`` there, to lose nothing (gain >= 0) under every
        checked load, and to raise the peak by at most ``peak_margin`` under
        every one; else best-passive's. ``mpc``'s rating and load check, on
        the learned values instead of model rollouts."""
        sets = [self.loads_of(q, i, state) for i in range(q.n)]      # the estimate sees every step
        if not len(rows):
            return np.zeros(0, dtype=np.int64)
        return self._choose_rated(q.raw[rows], [sets[i] for i in rows])

    def _choose_rated(self, raw, sets) -> np.ndarray:
        """:meth:`choose_under_loads` for observations ``raw`` (n, obs_dim)
        and each row's loads, the rated one first."""
        gain, rise = self.values_at(np.repeat(raw, [len(x) for x in sets], axis=0), np.concatenate(sets))
        cut = np.cumsum([0] + [len(x) for x in sets])
        rated = gain[cut[:-1]]
        worst_gain = np.minimum.reduceat(gain, cut[:-1], axis=0)
        worst_rise = np.maximum.reduceat(rise, cut[:-1], axis=0)
        return select_plans(np.where(worst_gain >= 0.0, rated, -np.inf), worst_rise, self.jp,
                            self.settings["min_gain"], self.settings["peak_margin"])

    def in_window(self, q) -> np.ndarray:
        """Rows in ``mpc``'s planning window (``agents.mpc.planning_window``)."""
        return planning_window(q.position, q.speed, self.plant.trumpet_length, self.plant.control_dt,
                               float(self.meta["lead"]))

    def held_loads(self, state, i: int) -> tuple:
        """:meth:`loads_of` as row ``i``'s memory holds them (no new evidence)."""
        m, near = self.estimator.held_loads(state, i)
        checks = near if near is not None else self.estimator.check_masses
        return (m,) + tuple(x for x in checks if x != m)

    def rollout_actor(self, state_row):
        """The policy as a memoryless function of observations (n, obs_dim)
        -> actions (n,), its memory held as ``state_row`` (one row of its
        state) has it: the loads it rates and checks (``mass_input``) or the
        load evidence it reads (``load_inputs``) stay those of that moment.
        What a load check's model rollouts play (``agents.shield``)."""
        st = np.array(state_row, dtype=np.float64).reshape(1, -1)
        loads = np.array(self.held_loads(st, 0)) if self.mass_input else None
        evidence = self.estimator.load_evidence(st, 0) if self.load_inputs else None

        def act(obs):
            q = self.view(np.asarray(obs, dtype=np.float32))
            a = np.full(q.n, float(self.meta["passive_action"]))
            rows = np.flatnonzero(self.in_window(q))
            if len(rows):
                raw = q.raw[rows]
                if loads is not None:
                    b = self._choose_rated(raw, [loads] * len(rows))
                else:
                    b = self.choose(raw if evidence is None else
                                    np.column_stack([raw, np.tile(evidence, (len(rows), 1))]))
                a[rows] = self.first_action[b]
            return a
        return act

    def applied(self, state, actions):
        """The commands the plant got (a wrapper's, where it overrode this
        policy's): the load estimate predicts the next step from them."""
        if self.estimator is not None:
            state[:, S_PREV_A] = np.asarray(actions, dtype=np.float32).reshape(-1)
        return state

    def predict_actions(self, q, state):
        a = np.full(q.n, float(self.meta["passive_action"]))
        w = self.in_window(q)
        if self.mass_input:
            b = self.choose_under_loads(q, state, np.flatnonzero(w))
        else:
            x = self.inputs(q, state)
            b = self.choose(x[w]) if w.any() else None
        if w.any():
            a[w] = self.first_action[b]
            self.stats["window_steps"] += int(w.sum())
            self.stats["passive_choices"] += int((b == self.jp).sum())
        if self.estimator is not None:
            for i in range(q.n):
                MPC.remember(q, i, state, int(state[i, S_STEP]), a[i])
        return a, state

    def params(self) -> dict:
        return {"folder": str(self.folder), **self.settings}
