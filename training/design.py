"""Design studies of the terminal: which trumpet mounting (spring, damper,
levers, profile) and hanger damping take the most pendulum energy out of the
vehicle without excessive grip loads (issue 6, ``terminal-entry design``).

A *design* is a set of values of scenario keys (``--vary KEY=LOW:HIGH``) over
a base scenario (a parameter set or YAML file, with ``--set`` edits). It is
measured on the entries of a named scenario suite (``envs.scenarios``: the
suite's speeds, carrier masses and swings applied over the design), in the
fast compliant mode, by the same evaluator as every controller
(``training.evaluate``), giving per design:

============== ========= =======================================================
metric         direction what
============== ========= =======================================================
peak_mean      minimize  mean over the entries of the peak contact force [N]
peak_p95       minimize  95th percentile of the peak contact force [N]
energy_out     maximize  mean energy taken out of the vehicle [J]
residual_swing minimize  mean residual swing amplitude on the rail [rad]
return         maximize  mean return of TerminalEntry-v0 (energy / E_ref - peak / F_ref)
============== ========= =======================================================

The objectives (``--objective``, default ``peak_mean,energy_out``) are kept
apart: the search is multi-objective (Optuna's NSGA-II sampler; TPE for one
objective), every metric is recorded with every trial. A design is
*infeasible* when an entry ends with the sheave reaching the mouth behind a
lip (a trumpet too narrow for the swing envelope): an Optuna constraint, so
infeasible designs never enter the front. A combination of values that is not
a valid scenario (a profile that narrows, say) is recorded and pruned.

The damper of a design is run by ``controller``: ``passive`` (the design's
own ``trumpet.damper.coefficient``), or re-tuned for each candidate mounting
on the entries: ``best-passive`` (the constant coefficient, bounded Brent on
its log over the damper range) or a classical semi-active law (``skyhook``,
``balance``, ``force-limit``; ``agents.tuning.tune_law`` started from the
candidate's own coefficient). Re-tuning multiplies a trial's cost by the
optimizer's evaluations (about 15 for best-passive, 30 to 60 for a law).

The search lives in an Optuna storage (``sqlite:///OUT/study.db`` by
default; ``journal:PATH``; a database URL for several machines): every
process that names it works on the same study, and a killed search resumes
from it. The study remembers its settings and refuses to be continued with
different ones.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from terminal_entry.envs.physics.params import Scenario, ScenarioError, load_scenario

METRICS = {
    "peak_mean": ("minimize", "mean peak contact force", "N"),
    "peak_p95": ("minimize", "95th percentile of the peak contact force", "N"),
    "energy_out": ("maximize", "mean energy taken out of the vehicle", "J"),
    "residual_swing": ("minimize", "mean residual swing on the rail", "rad"),
    "return": ("maximize", "mean return (energy / E_ref - peak / F_ref)", "-"),
}
DEFAULT_OBJECTIVES = ("peak_mean", "energy_out")
CONTROLLERS = ("passive", "best-passive", "skyhook", "balance", "force-limit")
LAWS = ("skyhook", "balance", "force-limit")
FAILED_STATUS = "mouth_outside"


# --------------------------------------------------------------------------
# the design space

@dataclass(frozen=True)
class Variable:
    """One design key searched over [low, high] (log-uniformly if ``log``)."""
    key: str
    low: float
    high: float
    log: bool = False
    base: float = float("nan")       # the value in the base scenario

    def suggest(self, trial) -> float:
        return float(trial.suggest_float(self.key, self.low, self.high, log=self.log))

    def grid(self, n: int) -> np.ndarray:
        return np.geomspace(self.low, self.high, n) if self.log else np.linspace(self.low, self.high, n)

    def text(self) -> str:
        return f"{self.key}={self.low:g}:{self.high:g}" + (":log" if self.log else "")


def parse_vary(text: str) -> Variable:
    """``KEY=LOW:HIGH`` or ``KEY=LOW:HIGH:log`` -> Variable (bounds checked, not the key)."""
    key, eq, rng = str(text).partition("=")
    key = key.strip()
    if not eq or not key:
        raise ScenarioError("--vary", f"expected KEY=LOW:HIGH[:log], got {text!r}")
    parts = [p.strip() for p in rng.split(":")]
    log = len(parts) == 3 and parts[2].lower() == "log"
    if len(parts) not in (2, 3) or (len(parts) == 3 and not log):
        raise ScenarioError(key, f"expected LOW:HIGH or LOW:HIGH:log, got {rng!r}")
    try:
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise ScenarioError(key, f"bounds must be numbers, got {rng!r}") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ScenarioError(key, f"bounds must be finite, got {rng!r}")
    if low >= high:
        raise ScenarioError(key, f"LOW must be below HIGH, got {low:g} >= {high:g}")
    if log and low <= 0:
        raise ScenarioError(key, f"a log range needs LOW > 0, got {low:g}")
    return Variable(key, low, high, log)


@dataclass(frozen=True)
class DesignSpace:
    """The base scenario (with fixed edits) and the searched keys, validated:
    every key is a numeric key of the base, and the scenario is valid at each
    key's LOW and HIGH with the others at their base values (the one-line
    error names the key)."""
    base: Scenario
    variables: tuple[Variable, ...]

    @classmethod
    def build(cls, variables: Sequence[Variable], params=None, sets: Mapping | None = None) -> "DesignSpace":
        from terminal_entry.envs.scenarios import value_at
        base = load_scenario(params, sets or None)
        if base.data["contact"]["model"] != "compliant":
            raise ScenarioError("contact.model", "the design search runs in compliant mode (rigid is the re-check); "
                                                 "got 'rigid'")
        if not variables:
            raise ScenarioError("--vary", "give at least one KEY=LOW:HIGH")
        seen, out = set(), []
        for v in variables:
            if v.key in seen:
                raise ScenarioError(v.key, "given twice in --vary")
            seen.add(v.key)
            if v.key.split(".")[0] in ("speed", "swing", "approach", "output", "numerics"):
                raise ScenarioError(v.key, "is set by the suite's entries or the numerics, not a design key")
            value = value_at(base.data, v.key)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ScenarioError(v.key, f"is not a numeric key (base value {value!r})")
            for end in (v.low, v.high):
                try:
                    base.replace({v.key: end})
                except ScenarioError as e:
                    raise ScenarioError(v.key, f"{end:g} is outside physical sense: "
                                               f"{e.key + ': ' if e.key != v.key else ''}{e.reason}") from None
            out.append(Variable(v.key, v.low, v.high, v.log, float(value)))
        return cls(base, tuple(out))

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(v.key for v in self.variables)

    def candidate(self, values: Mapping[str, float]) -> Scenario:
        """The validated scenario of one design (ScenarioError if invalid)."""
        return self.base.replace({k: float(values[k]) for k in self.keys})

    def base_values(self) -> dict:
        return {v.key: v.base for v in self.variables}


def parse_objectives(text) -> tuple[str, ...]:
    names = tuple(t.strip() for t in (text.split(",") if isinstance(text, str) else text) if t.strip())
    if not names:
        raise ScenarioError("--objective", "give at least one of " + ", ".join(METRICS))
    for n in names:
        if n not in METRICS:
            raise ScenarioError("--objective", f"unknown objective {n!r}; expected some of {', '.join(METRICS)}")
    if len(set(names)) != len(names):
        raise ScenarioError("--objective", f"an objective is given twice: {','.join(names)}")
    return names


def check_controller(name: str) -> str:
    if name not in CONTROLLERS:
        raise ScenarioError("--controller", f"unknown controller {name!r}; expected one of {', '.join(CONTROLLERS)}")
    return name


# --------------------------------------------------------------------------
# evaluating one design

@dataclass
class DesignResult:
    values: dict
    metrics: dict
    failures: int
    rows: list = field(repr=False)
    controller: str = "passive"
    controller_spec: str = ""
    controller_params: dict = field(default_factory=dict)


def metrics_of(rows) -> tuple[dict, int]:
    """(metrics, failed entries) of per-episode rows (training.evaluate)."""
    peak = np.array([r["peak_contact_force"] for r in rows], float)
    metrics = {
        "peak_mean": float(peak.mean()),
        "peak_p95": float(np.percentile(peak, 95)),
        "energy_out": float(np.mean([r["energy_transferred"] for r in rows])),
        "residual_swing": float(np.mean([r["residual_swing"] for r in rows])),
        "return": float(np.mean([r["return"] for r in rows])),
    }
    return metrics, int(sum(r["status"] == FAILED_STATUS for r in rows))


def _spec(name: str, params: Mapping[str, float]) -> str:
    if name == "passive":
        return f"passive:{params['coefficient']!r}"
    return f"{name}:" + ",".join(f"{k}={v!r}" for k, v in params.items())


def tune_controller(name: str, scenario: Scenario, entries) -> dict:
    """Parameters of controller ``name`` for the mounting ``scenario``,
    re-tuned on ``entries`` (physical units). ``passive``: the design's own
    coefficient."""
    coef = float(scenario.data["trumpet"]["damper"]["coefficient"])
    if name == "passive":
        return {"coefficient": coef}
    from scipy import optimize

    from terminal_entry.agents import Passive
    from terminal_entry.agents.tuning import Objective, tune_law
    kw = {"params": scenario.data}
    if name == "best-passive":
        d = scenario.data["trumpet"]["damper"]
        obj = Objective(entries, Passive, kw)
        optimize.minimize_scalar(obj.neg_log, bounds=(math.log(d["min"]), math.log(d["max"])),
                                 method="bounded", options={"xatol": 1e-2, "maxiter": 30})
        obj.mean(d["min"])          # bounded Brent never evaluates the bounds themselves
        obj.mean(d["max"])
        k = int(np.argmax([m for _, m in obj.calls]))
        return {"coefficient": float(obj.calls[k][0][0])}
    return dict(tune_law(name, entries, kw, best_passive=coef, diagnostics=False, maxfev=40)["params"])


def evaluate_design(space: DesignSpace, values: Mapping[str, float], entries, controller: str = "passive",
                    evaluator=None, tune_entries=None, params: Mapping | None = None) -> DesignResult:
    """Run one design on ``entries`` (its controller re-tuned on
    ``tune_entries``, default ``entries``, unless ``params`` are given)."""
    from .evaluate import Evaluator, trim_cache
    scenario = space.candidate(values)
    if params is None:
        params = tune_controller(controller, scenario, tune_entries if tune_entries is not None else entries)
    spec = _spec("passive" if controller == "best-passive" else controller, params)
    ev = evaluator or Evaluator(1, progress=False)
    rows = ev.run(spec, entries, env_kwargs={"params": scenario.data})
    trim_cache()
    m, failures = metrics_of(rows)
    return DesignResult({k: float(values[k]) for k in space.keys}, m, failures, rows, controller, spec, dict(params))


# --------------------------------------------------------------------------
# the search (Optuna)

def directions(objectives) -> list[str]:
    return [METRICS[o][0] for o in objectives]


def minimized(values: np.ndarray, objectives) -> np.ndarray:
    """Objective values turned into minimization (maximized ones negated)."""
    v = np.array(values, dtype=float)
    for j, o in enumerate(objectives):
        if METRICS[o][0] == "maximize":
            v[:, j] = -v[:, j]
    return v


def search_settings(space: DesignSpace, suite: str, n_entries: int, objectives, controller: str) -> dict:
    """What a study was started with (stored in it; a resume must match)."""
    import hashlib
    import json
    fp = hashlib.sha256(json.dumps(space.base.data, sort_keys=True).encode()).hexdigest()[:16]
    return {"vary": [v.text() for v in space.variables], "suite": suite, "episodes": int(n_entries),
            "objectives": list(objectives), "controller": controller, "base": fp}


def make_storage(url: str):
    from .tune import make_storage as tune_storage
    return tune_storage(url)


def open_study(storage: str, name: str, settings: dict, objectives, seed: int = 0, population: int = 20,
               worker: int = 0):
    """Create or load the study (its sampler seeded ``seed + worker``);
    refuses one started with other settings."""
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    st = make_storage(storage)
    # the constraint (failed entries) is set on the trial where Optuna can (>= 5), else by a function
    cons = {} if _SET_CONSTRAINT else {"constraints_func": _constraints}
    if len(objectives) > 1:
        sampler = optuna.samplers.NSGAIISampler(population_size=population, seed=seed + worker, **cons)
    else:
        sampler = optuna.samplers.TPESampler(seed=seed + worker, n_startup_trials=10, **cons)
    study = optuna.create_study(study_name=name, storage=st, load_if_exists=True,
                                directions=directions(objectives), sampler=sampler)
    have = study.user_attrs.get("settings")
    if have is None:
        study.set_user_attr("settings", settings)
    elif have != settings:
        diff = [k for k in settings if have.get(k) != settings[k]]
        raise ScenarioError("--out", f"the study {name!r} in {storage} was started with other settings "
                                     f"({', '.join(f'{k}: {have.get(k)!r}' for k in diff)}); "
                                     "use another --out or --study-name")
    return study


def _constraints(trial) -> list[float]:
    return [float(trial.user_attrs.get("failures", 0))]


def _has_set_constraint() -> bool:
    try:
        from optuna.trial import Trial
    except ImportError:
        return False
    return hasattr(Trial, "set_constraint")


_SET_CONSTRAINT = _has_set_constraint()


def finished_count(study) -> int:
    from optuna.trial import TrialState
    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))


def run_worker(job: Mapping) -> None:
    """One search process: trials until the study holds ``job['trials']``
    finished ones. ``job`` is picklable (spawned workers)."""
    import optuna
    from tqdm import tqdm

    from .tune import claim_slot, run_trials
    space = DesignSpace(Scenario(job["base"]), tuple(Variable(**v) for v in job["variables"]))
    objectives = tuple(job["objectives"])
    study = open_study(job["storage"], job["study_name"], job["settings"], objectives, job["seed"],
                       job["population"])
    slot = claim_slot(study, job["storage"])    # distinct seeds, also across separate commands
    study = open_study(job["storage"], job["study_name"], job["settings"], objectives, job["seed"],
                       job["population"], slot)
    entries = job["entries"]
    controller = job["controller"]
    from .evaluate import Evaluator
    ev = Evaluator(1, progress=False)

    def objective(trial):
        values = {v.key: v.suggest(trial) for v in space.variables}
        try:
            res = evaluate_design(space, values, entries, controller, ev)
        except ScenarioError as e:
            trial.set_user_attr("invalid", f"{e.key}: {e.reason}")
            raise optuna.TrialPruned() from None
        for k, v in res.metrics.items():
            trial.set_user_attr(k, v)
        trial.set_user_attr("failures", res.failures)
        if _SET_CONSTRAINT:
            trial.set_constraint("failed_entries", float(res.failures))   # > 0: infeasible
        trial.set_user_attr("controller_params", res.controller_params)
        return tuple(res.metrics[o] for o in objectives)

    total = job["trials"]
    bar = tqdm(total=total, initial=min(finished_count(study), total), desc="design", unit="trial",
               disable=not job.get("progress", False), leave=False)

    def tick(study_):
        bar.n = min(finished_count(study_), total)
        bar.refresh()

    try:
        run_trials(study, objective, total, job["storage"], after_trial=tick)
    finally:
        bar.close()


def search_job(space: DesignSpace, entries, objectives, controller: str, trials: int, storage: str,
               study_name: str, suite: str, seed: int = 0, population: int = 20, progress: bool = False) -> dict:
    return {"base": space.base.data, "variables": [vars(v) for v in space.variables],
            "objectives": list(objectives), "controller": controller, "trials": int(trials),
            "storage": storage, "study_name": study_name, "seed": int(seed), "population": int(population),
            "entries": [dict(e) for e in entries], "worker": 0, "progress": progress,
            "settings": search_settings(space, suite, len(entries), objectives, controller)}


def run_search(job: Mapping, workers: int = 1):
    """Run the search with ``workers`` processes on this machine (sharing the
    study storage); returns the study. Stale trials of killed processes are
    failed first."""
    study = open_study(job["storage"], job["study_name"], job["settings"], job["objectives"], job["seed"],
                       job["population"])
    from .tune import fail_stale_trials
    fail_stale_trials(study, job["storage"])
    if workers == 1:
        run_worker(job)
    else:
        from .tune import run_workers
        run_workers(run_worker, [{**job, "worker": k, "progress": job["progress"] and k == 0}
                                 for k in range(workers)], "design worker")
    return study


# --------------------------------------------------------------------------
# reading the study back

def trial_table(study, space: DesignSpace, objectives) -> list[dict]:
    """One row per complete or pruned trial: number, state, worker, the
    design values, every metric, failures, feasibility, and whether it is on
    the Pareto front (feasible complete trials only)."""
    from optuna.trial import TrialState

    from .pareto import non_dominated
    rows = []
    for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)):
        complete = t.state == TrialState.COMPLETE
        r = {"trial": t.number, "state": "complete" if complete else "invalid",
             "worker": t.user_attrs.get("worker", "")}
        r.update({k: t.params.get(k, float("nan")) for k in space.keys})
        r.update({m: t.user_attrs.get(m, float("nan")) for m in METRICS})
        r["failures"] = int(t.user_attrs.get("failures", 0)) if complete else -1
        r["feasible"] = bool(complete and r["failures"] == 0)
        r["invalid_reason"] = t.user_attrs.get("invalid", "")
        r["controller_params"] = t.user_attrs.get("controller_params", {})
        rows.append(r)
    feas = [r for r in rows if r["feasible"]]
    if feas:
        mask = non_dominated(minimized([[r[o] for o in objectives] for r in feas], objectives))
        for r, on in zip(feas, mask):
            r["pareto"] = bool(on)
    for r in rows:
        r.setdefault("pareto", False)
    rows.sort(key=lambda r: r["trial"])
    return rows


def choose_designs(rows, keys, n: int = 3) -> list[dict]:
    """The ``n`` Pareto designs with the best mean return (the environment's
    scalarization of energy out and peak force), distinct values."""
    front = sorted((r for r in rows if r["pareto"]), key=lambda r: -r["return"])
    out, seen = [], set()
    for r in front:
        key = tuple(round(float(r[k]), 12) for k in keys)
        if key not in seen:
            seen.add(key)
            out.append(r)
        if len(out) == n:
            break
    return out


def front_points(rows, objectives) -> np.ndarray:
    """Minimization-form objective values of the feasible designs."""
    feas = [r for r in rows if r["feasible"]]
    return minimized([[r[o] for o in objectives] for r in feas], objectives).reshape(len(feas), len(objectives))
