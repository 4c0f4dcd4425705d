"""Controllers of the trumpet damper: one interface for all (``agents.base``).

``make_agent(spec, env)`` builds and binds a controller from a spec string:

==========================  ==================================================
spec                        controller
==========================  ==================================================
``passive:5000``            fixed coefficient [N s/m] (``passive``: the
                            scenario's nominal ``trumpet.damper.coefficient``)
``best-passive``            the fixed coefficient tuned on ``train``
``asymmetric-passive``      tuned deflect / return coefficients
``balance``                 balance logic (Rakheja & Sankar), tuned gain, off state
``force-limit``             force limiting, tuned force limit
``skyhook``                 skyhook on the vehicle's swing (full state), tuned
                            c_sky and off state
``oracle``                  ``agents.oracle.OracleController`` (lazy import)
``scheduled-passive``       ``agents.scheduled.ScheduledPassive``: one
                            coefficient per entry from speed and the swing
                            seen ahead of the mouth (table
                            ``models/baselines/scheduled_passive.json``;
                            ``scheduled-passive:PATH.json`` another)
``mpc``                     ``agents.mpc.MPC``: model-predictive control from
                            the full state, nominal carrier mass
                            (``mpc:replan=4,mass=600|auto,...``;
                            ``,budget=S,delay=D``: each replan at most
                            S model steps, begun D control steps ahead)
``sb3:PATH.zip``            ``agents.policy.load_sb3_agent(PATH, env)``
``plans:FOLDER``            ``agents.plan_values.PlanValues``: a learned
                            plan-value policy (``terminal-entry plan-values``;
                            ``plans:FOLDER,min_gain=G,peak_margin=N``;
                            ``,kappa=K``: an ensemble's plans rated
                            K standard deviations of its members
                            below their mean);
                            ``plans:FOLDER,search=K``:
                            ``agents.plan_search.PlanSearch``: ``mpc``
                            searching only the K plans it rates best
                            (``,coarse=2``: its model at twice the
                            plant's steps; ``,budget=S,delay=D``: each
                            replan at most S model steps, begun D
                            control steps ahead)
``learned``                 the shipped policy chosen on validation: the model
                            folder named in ``models/learned.json`` (the one
                            place that says which; :func:`learned_model`)
``shield:SPEC``             ``agents.shield.Shield``: SPEC's actions where
                            ``mpc``'s load check passes them, else
                            best-passive's (``shield[replan=4]:learned``)
==========================  ==================================================

Tuned laws take their parameters from ``models/baselines/tuned.json``
(written by ``python -m terminal_entry.agents.tuning``); a spec may override them:
``balance:gain=1.5``, ``force-limit:8000``, ``asymmetric-passive:2000,9000``.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from .base import Controller, ObservationView, Plant, plant_of
from .passive import AsymmetricPassive, Passive
from .semi_active import BalanceLogic, ForceLimit, Skyhook

__all__ = ["make_agent", "known_agents", "load_tuned", "tuned_params", "learned_model", "learned_spec", "MODELS_DIR",
           "TUNED_PATH", "LEARNED_PATH", "Controller",
           "ObservationView", "Plant", "Passive", "AsymmetricPassive", "BalanceLogic", "ForceLimit",
           "Skyhook", "TUNED_LAWS"]

ROOT = Path(__file__).resolve().parents[1]
# The shipped models: the repository's models/ in a source tree or an editable
# install, the package data terminal_entry/models/ in a regular install.
MODELS_DIR = ROOT / "models"
TUNED_PATH = MODELS_DIR / "baselines" / "tuned.json"
LEARNED_PATH = MODELS_DIR / "learned.json"

# tuned name -> (class, parameter names in order)
TUNED_LAWS = {
    "best-passive": (Passive, ("coefficient",)),
    "asymmetric-passive": (AsymmetricPassive, ("d_deflect", "d_return")),
    "balance": (BalanceLogic, ("gain", "d_off")),
    "force-limit": (ForceLimit, ("force_limit",)),
    "skyhook": (Skyhook, ("c_sky", "d_off")),
}
_KNOWN = ("passive:D", "best-passive", "asymmetric-passive", "balance", "force-limit", "skyhook",
          "scheduled-passive", "oracle", "mpc", "learned", "sb3:PATH.zip", "plans:FOLDER",
          "shield:SPEC")


def known_agents() -> tuple[str, ...]:
    """The spec forms :func:`make_agent` accepts."""
    return _KNOWN


def load_tuned(path=None) -> dict:
    """The tuned-parameter file (``models/baselines/tuned.json``) as a dict."""
    p = Path(path) if path is not None else TUNED_PATH
    if not p.is_file():
        raise FileNotFoundError(f"tuned parameters: {p} does not exist; run `python -m terminal_entry.agents.tuning` "
                                "to tune the baselines")
    try:
        data = json.loads(p.read_text())
    except (OSError, ValueError) as e:
        raise ValueError(f"tuned parameters: {p} is not valid JSON ({e})") from None
    if not isinstance(data, dict) or not isinstance(data.get("controllers"), dict):
        raise ValueError(f"tuned parameters: {p} has no 'controllers' table")
    return data


def tuned_params(name: str, path=None) -> dict:
    """The tuned parameters (physical units) of one tuned law."""
    data = load_tuned(path)
    entry = data["controllers"].get(name)
    if not isinstance(entry, dict) or not isinstance(entry.get("params"), dict):
        raise ValueError(f"tuned parameters: no entry for {name!r} in {path or TUNED_PATH}; "
                         f"run `python -m terminal_entry.agents.tuning --only {name}`")
    return dict(entry["params"])


def learned_model(path=None) -> Path:
    """The model of the ``learned`` spec: ``models/learned.json``'s ``model``,
    a model folder relative to the models folder (so it resolves from any
    working directory and in an installed package): its ``model.zip`` (an
    SB3 or ES policy), else the folder itself if it holds a plan-value
    policy (``plan_values.npz``). The file also records what chose it
    (``chosen_by``, ``chosen_on``)."""
    p = Path(path) if path is not None else LEARNED_PATH
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"learned: {p} does not exist (it names the shipped policy)") from None
    except (OSError, ValueError) as e:
        raise ValueError(f"learned: {p} is not valid JSON ({e})") from None
    rel = data.get("model") if isinstance(data, dict) else None
    if not isinstance(rel, str) or not rel or Path(rel).is_absolute() or ".." in Path(rel).parts:
        raise ValueError(f"learned: {p} must name the model folder relative to {p.parent} in 'model', "
                         f"got {rel!r}")
    folder = p.parent / rel
    if (folder / "model.zip").is_file():
        return folder / "model.zip"
    from .plan_values import WEIGHTS
    if (folder / WEIGHTS).is_file():
        return folder
    raise FileNotFoundError(f"learned: {p} names {rel}, but {folder} holds neither model.zip nor {WEIGHTS}")


def learned_spec(path=None) -> str:
    """The spec ``learned`` stands for: ``sb3:.../model.zip`` or ``plans:FOLDER``."""
    m = learned_model(path)
    return f"sb3:{m}" if m.name == "model.zip" else f"plans:{m}"


def _parse_args(name, arg, names):
    """'1.5' / 'gain=1.5' / '2000,9000' -> {param: float}."""
    out = {}
    if not arg:
        return out
    for i, part in enumerate(p.strip() for p in arg.split(",")):
        if "=" in part:
            k, v = (x.strip() for x in part.split("=", 1))
        else:
            if i >= len(names):
                raise ValueError(f"agent {name!r}: too many values in {arg!r} (parameters: {', '.join(names)})")
            k, v = names[i], part
        if k not in names:
            raise ValueError(f"agent {name!r}: unknown parameter {k!r} (parameters: {', '.join(names)})")
        try:
            x = float(v)
        except ValueError:
            raise ValueError(f"agent {name!r}: {k}={v!r} is not a number") from None
        if not math.isfinite(x) or x <= 0:
            raise ValueError(f"agent {name!r}: {k} must be a finite number > 0, got {v!r}")
        out[k] = x
    return out


def _best_passive(tuned_path=None) -> float | None:
    """best-passive's tuned coefficient [N s/m] (None before tuning: the
    scenario's nominal one is then used)."""
    try:
        return tuned_params("best-passive", tuned_path)["coefficient"]
    except (FileNotFoundError, ValueError):
        return None


def make_agent(spec: str, env: Any = None, *, tuned_path: str | Path | None = None) -> Controller:
    """Build the controller named by ``spec`` and bind it to ``env`` (an
    environment, vector environment, SB3 VecEnv or observation space; None:
    the default environment). Unknown names raise ``ValueError`` with a
    one-line message that lists the known ones."""
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"agent: expected a spec string, got {spec!r}; known: {', '.join(_KNOWN)}")
    spec = spec.strip()
    name, _, arg = spec.partition(":")
    name = name.strip().lower()
    if name == "sb3":
        if not arg:
            raise ValueError("agent 'sb3': give the model file, sb3:PATH.zip")
        from .policy import load_sb3_agent
        return load_sb3_agent(arg, env)
    if name == "plans":
        from .plan_values import PlanValues, parse_plans_spec
        folder, over = parse_plans_spec(arg)
        search = over.pop("search", 0)
        if search:
            from .plan_search import PlanSearch
            ctrl = PlanSearch(folder, search, d_passive=_best_passive(tuned_path), **over)
        else:
            ctrl = PlanValues(folder, **over)
        return ctrl.bind(env if env is not None else Plant.reference("full"))
    if name == "learned":
        if arg:
            raise ValueError("agent 'learned' takes no arguments (models/learned.json names the policy)")
        return make_agent(learned_spec(), env, tuned_path=tuned_path)
    if name == "shield" or name.startswith("shield["):
        from .shield import Shield, parse_shield
        settings, inner = parse_shield(spec)
        ctrl = Shield(make_agent(inner, env, tuned_path=tuned_path), _best_passive(tuned_path), settings)
        return ctrl.bind(env if env is not None else Plant.reference("full"))
    if name == "oracle":
        from .oracle import OracleController
        ctrl = OracleController(env, arg) if arg else OracleController(env)
        return ctrl
    target = env if env is not None else Plant.reference("full")
    if name == "scheduled-passive":
        from .scheduled import ScheduledPassive, load_table
        return ScheduledPassive(load_table(arg or None)).bind(target)
    if name == "mpc":
        from .mpc import MPC
        ctrl = MPC(arg, d_passive=_best_passive(tuned_path))
        return ctrl.bind(target)
    if name == "passive":
        plant = plant_of(target)
        if arg:
            d = _parse_args(name, arg, ("coefficient",)).get("coefficient")
        else:
            d = plant.d_nominal
        ctrl = Passive(d)
        ctrl.name = f"passive:{d:g}"
        return ctrl.bind(target)
    if name in TUNED_LAWS:
        cls, names = TUNED_LAWS[name]
        over = _parse_args(name, arg, names)
        params = {} if len(over) == len(names) else tuned_params(name, tuned_path)
        params.update(over)
        ctrl = cls(**{k: params[k] for k in names})
        ctrl.name = name
        return ctrl.bind(target)
    raise ValueError(f"unknown agent {spec!r}; known: {', '.join(_KNOWN)}")
