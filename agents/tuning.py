"""Tuning of the baselines on a fixed sample of the ``train`` suite (SciPy).

Every parameter is tuned in log space on the *same* fixed sample of the
``train`` suite (default: 64 entries drawn without replacement from its 200
with ``numpy.random.default_rng(0)``; the indices are stored), maximizing the
mean return with :func:`agents.rollout.rollout` (one batched rollout per
parameter value; no noise, so the objective is deterministic):

* ``best-passive``: ``scipy.optimize.minimize_scalar(method="bounded")`` on
  ln d over the whole damper range [d_min, d_max]. The bounded method
  (Brent's, golden section plus parabolic steps) starts from its own golden
  points of the interval: it is not started from the sweep. It never
  evaluates the bounds themselves, so where it converges onto one the bound
  is evaluated and taken if better (``at_range_bound``, ``bound_check``). A separate dense
  sweep (41 log-spaced coefficients over the range, the same sample) is the
  check: the optimum must be at least as good as every sweep point; the
  sweep's maximum is never used as the result. Written to
  ``passive_sweep.csv`` / ``.png``.
* ``asymmetric-passive``: Nelder-Mead in (ln d_deflect, ln d_return) within
  the range's bounds, started from the symmetric point (best-passive,
  best-passive), with an initial simplex of steps ln 2: so it is at least as
  good as ``best-passive`` by construction.
* ``force-limit`` (force limit): ``minimize_scalar(method="bounded")`` on
  the log of the parameter over a wide documented range
  (:data:`LAW_BOUNDS`), plus a 9-point log scan of the same range recorded
  as a diagnostic (not used for the result).
* ``balance`` (gain, off state) and ``skyhook`` (c_sky, off state):
  bounded Nelder-Mead in log space from the documented start of
  :data:`LAW_BOUNDS` (gain 1 / c_sky 1e5 N s/m, off state at best-passive),
  initial steps ln 4.

``python -m terminal_entry.agents.tuning`` tunes everything (a few minutes on two cores) and
writes ``models/baselines/tuned.json`` (sample, seed, optimizer results, the
command), the sweep CSV and PNG; ``--only NAME`` re-tunes one law (the others
are kept). :func:`tune` does one law and returns its entry.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy import optimize

from terminal_entry.envs.scenarios import suite, suite_fingerprint

from . import TUNED_LAWS, TUNED_PATH
from .base import Plant
from .passive import AsymmetricPassive, Passive
from .rollout import rollout
from .semi_active import BalanceLogic, ForceLimit, Skyhook

__all__ = ["train_sample", "tune", "tune_all", "passive_sweep", "Objective", "LAW_BOUNDS",
           "DEFAULT_N", "DEFAULT_SEED", "main"]

DEFAULT_N = 64
DEFAULT_SEED = 0
SWEEP_POINTS = 41
OUT_DIR = TUNED_PATH.parent
# search space of the semi-active laws: (parameter, low, high, start) per
# parameter (log-uniform bounds, physical units); start "best-passive": the
# tuned best-passive coefficient (the off state starts where the passive
# optimum is, so the law starts from best-passive's behaviour while deflecting)
LAW_BOUNDS = {
    "balance": (("gain", 1e-2, 1e2, 1.0),                  # x the spring moment (1: Rakheja & Sankar)
                ("d_off", 1125.0, 180000.0, "best-passive")),  # N s/m; clipped to the damper range
    "force-limit": (("force_limit", 1e2, 1e6, None),),       # N at the damper
    "skyhook": (("c_sky", 1e2, 1e7, 1e5),                   # N s/m: damper force per m/s of sheave swing
                ("d_off", 1125.0, 180000.0, "best-passive")),
}
_CLASSES = {"balance": BalanceLogic, "force-limit": ForceLimit, "skyhook": Skyhook}
COMMAND = "python -m terminal_entry.agents.tuning --n-scenarios {n} --seed {seed}"


def train_sample(n: int = DEFAULT_N, seed: int = DEFAULT_SEED, params=None):
    """(indices, entries): ``n`` entries of the ``train`` suite drawn without
    replacement with ``default_rng(seed)`` (sorted indices); n >= 200 is the
    whole suite."""
    entries = suite("train", params)
    if n >= len(entries):
        idx = list(range(len(entries)))
    else:
        idx = sorted(int(i) for i in np.random.default_rng(seed).choice(len(entries), n, replace=False))
    return idx, [entries[i] for i in idx]


class Objective:
    """Mean return of a controller family on a fixed sample; records every call."""

    def __init__(self, entries, make, env_kwargs=None):
        self.entries = entries
        self.make = make
        self.env_kwargs = env_kwargs
        self.cache = {}
        self.calls = []          # (params tuple, mean return)

    def mean(self, *params) -> float:
        r = rollout(self.make(*params), self.entries, env_kwargs=self.env_kwargs, venv_cache=self.cache)
        m = r.mean
        self.calls.append((tuple(float(p) for p in params), m))
        return m

    def neg_log(self, x) -> float:
        """-mean return at exp(x) (x a scalar or a vector of logs)."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        return -self.mean(*np.exp(x))


def _result_dict(res, **extra):
    out = {}
    for k in ("x", "fun", "nfev", "nit", "success", "status", "message"):
        if k in res:
            v = res[k]
            if isinstance(v, np.ndarray):
                v = v.tolist()
            elif isinstance(v, (np.floating, np.integer, np.bool_)):
                v = v.item()
            out[k] = v
    out.update(extra)
    return out


def passive_sweep(entries, plant: Plant, n_points: int = SWEEP_POINTS, env_kwargs=None):
    """(coefficients, mean returns) of Passive at ``n_points`` log-spaced
    coefficients over the damper range, on ``entries``."""
    obj = Objective(entries, Passive, env_kwargs)
    coefs = np.geomspace(plant.d_min, plant.d_max, n_points)
    return coefs, np.array([obj.mean(c) for c in coefs])


def tune_best_passive(entries, plant: Plant, env_kwargs=None, sweep_points: int = SWEEP_POINTS,
                      xatol: float = 1e-3):
    """The ``best-passive`` entry: bounded Brent on ln d over the whole range,
    then the dense sweep check. Returns (entry, (coefs, sweep returns))."""
    obj = Objective(entries, Passive, env_kwargs)
    lo, hi = math.log(plant.d_min), math.log(plant.d_max)
    t0 = time.perf_counter()
    res = optimize.minimize_scalar(obj.neg_log, bounds=(lo, hi), method="bounded",
                                   options={"xatol": xatol, "maxiter": 60})
    d_opt = float(math.exp(res.x))
    best = float(-res.fun)
    # bounded Brent returns the best point it evaluated, and never evaluates the
    # bounds themselves: when it converges onto a bound, the bound is the
    # candidate of the bound-constrained problem, so evaluate it exactly
    at_bound = "lower" if res.x - lo < 10 * xatol else ("upper" if hi - res.x < 10 * xatol else None)
    bound_check = None
    if at_bound:
        d_b = plant.d_min if at_bound == "lower" else plant.d_max
        m_b = obj.mean(d_b)
        bound_check = {"coefficient": d_b, "mean_return": m_b, "taken": bool(m_b > best)}
        if m_b > best:
            d_opt, best = float(d_b), float(m_b)
    t_opt = time.perf_counter() - t0
    coefs, sweep = passive_sweep(entries, plant, sweep_points, env_kwargs)
    i = int(np.argmax(sweep))
    entry = {
        "params": {"coefficient": d_opt},
        "mean_return": best,
        "optimizer": _result_dict(res, method="scipy.optimize.minimize_scalar(method='bounded')",
                                  variable="ln d [N s/m]", bounds=[lo, hi], xatol=xatol,
                                  start="the method's own golden-section points of [ln d_min, ln d_max] "
                                        "(not the sweep)",
                                  evaluations=[[p[0], m] for p, m in obj.calls], seconds=round(t_opt, 1),
                                  evaluations_are="[coefficient N s/m, mean return]"),
        "sweep": {"points": len(coefs), "spacing": "log", "file": "passive_sweep.csv",
                  "best_coefficient": float(coefs[i]), "best_return": float(sweep[i]),
                  "optimum_ge_every_point": bool(best >= float(sweep.max()) - 0.0),
                  "margin_over_sweep_best": float(best - sweep.max())},
        "at_range_bound": at_bound,
        "bound_check": bound_check,
    }
    return entry, (coefs, sweep)


def tune_asymmetric(entries, plant: Plant, start: float, env_kwargs=None, maxfev: int = 60):
    """The ``asymmetric-passive`` entry: bounded Nelder-Mead in (ln d_deflect,
    ln d_return) from (ln start, ln start), initial steps ln 2."""
    obj = Objective(entries, AsymmetricPassive, env_kwargs)
    lo, hi = math.log(plant.d_min), math.log(plant.d_max)
    x0 = np.array([math.log(start)] * 2)
    step = math.log(2.0)
    simplex = np.array([x0, x0 + [step if x0[0] + step <= hi else -step, 0.0],
                        x0 + [0.0, step if x0[1] + step <= hi else -step]])
    res = optimize.minimize(obj.neg_log, x0, method="Nelder-Mead", bounds=[(lo, hi), (lo, hi)],
                            options={"initial_simplex": simplex, "xatol": 1e-2, "fatol": 1e-5,
                                     "maxfev": maxfev})
    k = int(np.argmax([m for _, m in obj.calls]))
    (dd, dr), m = obj.calls[k]          # the best point evaluated (NM's x is one of them)
    bounds_hit = [n for n, v in (("d_deflect", dd), ("d_return", dr))
                  if min(math.log(v) - lo, hi - math.log(v)) < 1e-2]
    return {
        "params": {"d_deflect": dd, "d_return": dr},
        "mean_return": m,
        "optimizer": _result_dict(res, method="scipy.optimize.minimize(method='Nelder-Mead', bounds)",
                                  variable="(ln d_deflect, ln d_return) [N s/m]", bounds=[[lo, hi]] * 2,
                                  start={"d_deflect": start, "d_return": start,
                                         "why": "the symmetric point at best-passive"},
                                  initial_step="ln 2 per coordinate",
                                  evaluations=[[list(p), mm] for p, mm in obj.calls]),
        "at_range_bound": bounds_hit or None,
    }


def tune_law(name: str, entries, env_kwargs=None, best_passive: float | None = None,
             scan_points: int = 9, xatol: float = 1e-2, maxfev: int = 60, diagnostics: bool = True):
    """One semi-active law's entry. One parameter: bounded Brent on its log
    over :data:`LAW_BOUNDS` plus a log scan of that range as a diagnostic;
    two: bounded Nelder-Mead in log space from the documented start (initial
    steps ln 4), so the result is at least as good as the start.
    ``diagnostics=False`` skips the scan and the original-law check (the
    design search re-tunes a law per candidate and needs only the result)."""
    spec = LAW_BOUNDS[name]
    cls = _CLASSES[name]
    names = [p[0] for p in spec]
    obj = Objective(entries, cls, env_kwargs)
    bounds = [(math.log(lo), math.log(hi)) for _, lo, hi, _ in spec]
    extra = {}
    if len(spec) == 1:
        (lo, hi), = bounds
        res = optimize.minimize_scalar(obj.neg_log, bounds=(lo, hi), method="bounded",
                                       options={"xatol": xatol, "maxiter": 50})
        xs = [float(res.x)]
        best = float(-res.fun)
        n_opt = len(obj.calls)
        if diagnostics:
            scan_x = np.geomspace(spec[0][1], spec[0][2], scan_points)
            scan = [obj.mean(v) for v in scan_x]
            extra["scan"] = {"values": scan_x.tolist(), "returns": scan,
                             "optimum_ge_every_point": bool(best >= max(scan)),
                             "note": "diagnostic only: the result is the optimizer's"}
        method = "scipy.optimize.minimize_scalar(method='bounded')"
        start = "the method's own golden-section points"
    else:
        x0 = []
        start = {}
        for (pn, lo, hi, st) in spec:
            v = best_passive if st == "best-passive" else st
            if v is None:
                raise ValueError(f"tune {name}: the start of {pn} needs the best-passive coefficient")
            start[pn] = float(v)
            x0.append(math.log(v))
        x0 = np.array(x0)
        step = math.log(4.0)
        simplex = [x0]
        for i, (lo, hi) in enumerate(bounds):
            e = np.zeros(len(x0))
            e[i] = step if x0[i] + step <= hi else -step
            simplex.append(x0 + e)
        res = optimize.minimize(obj.neg_log, x0, method="Nelder-Mead", bounds=bounds,
                                options={"initial_simplex": np.array(simplex), "xatol": 1e-2,
                                         "fatol": 1e-5, "maxfev": maxfev})
        n_opt = len(obj.calls)
        k = int(np.argmax([m for _, m in obj.calls]))
        p_best, best = obj.calls[k]
        xs = [math.log(v) for v in p_best]
        method = "scipy.optimize.minimize(method='Nelder-Mead', bounds)"
        start = {**start, "initial_step": "ln 4 per coordinate"}
        # diagnostic: the original law (off state d_min), its first parameter tuned alone
        if diagnostics:
            pn0, lo0, hi0, _ = spec[0]
            orig = Objective(entries, lambda v: cls(v), env_kwargs)
            r0 = optimize.minimize_scalar(orig.neg_log, bounds=(math.log(lo0), math.log(hi0)),
                                          method="bounded", options={"xatol": xatol, "maxiter": 30})
            extra["original_law"] = {
                "note": "diagnostic: d_off = d_min as in the source, only " + pn0 + " tuned "
                        "(bounded Brent on its log); not used",
                "params": {pn0: float(math.exp(r0.x)), "d_off": None}, "mean_return": float(-r0.fun),
                "nfev": int(r0.nfev)}
    params = {n_: float(math.exp(x)) for n_, x in zip(names, xs)}
    hit = [n_ for n_, x, (lo, hi) in zip(names, xs, bounds) if min(x - lo, hi - x) < 10 * xatol]
    return {
        "params": params,
        "mean_return": float(best),
        "optimizer": _result_dict(res, method=method, variable=[f"ln {n_}" for n_ in names],
                                  bounds=[list(b) for b in bounds], start=start,
                                  evaluations=[[list(p), m] for p, m in obj.calls[:n_opt]]),
        **extra,
        "at_range_bound": hit or None,
    }


def _best_passive_start(entries, plant, kw):
    """The tuned best-passive coefficient of the file, or a fresh one."""
    try:
        from . import tuned_params
        return tuned_params("best-passive")["coefficient"]
    except (FileNotFoundError, ValueError):
        return tune_best_passive(entries, plant, kw, sweep_points=3)[0]["params"]["coefficient"]


def tune(name: str, n_scenarios: int = DEFAULT_N, seed: int = DEFAULT_SEED, *, env_kwargs=None,
         start: float | None = None, sweep_points: int = SWEEP_POINTS):
    """Re-tune one law on ``n_scenarios`` train entries (seed ``seed``);
    returns its tuned-file entry (for ``best-passive`` also the sweep:
    ``entry["_sweep"] = (coefs, returns)``). ``asymmetric-passive`` starts
    from ``start`` (default: the tuned ``best-passive`` of the file, or a
    fresh one)."""
    if name not in TUNED_LAWS:
        raise ValueError(f"tune: unknown law {name!r}; tunable: {', '.join(TUNED_LAWS)}")
    from terminal_entry.envs.core import EnvCore
    kw = dict(env_kwargs or {})
    plant = Plant.from_core(EnvCore(**{**kw, "distribution": None}))
    idx, entries = train_sample(n_scenarios, seed, kw.get("params"))
    t0 = time.perf_counter()
    if name == "best-passive":
        entry, sweep = tune_best_passive(entries, plant, kw, sweep_points)
        entry["_sweep"] = sweep
    elif name == "asymmetric-passive":
        if start is None:
            start = _best_passive_start(entries, plant, kw)
        entry = tune_asymmetric(entries, plant, start, kw)
    else:
        if start is None and any(p[3] == "best-passive" for p in LAW_BOUNDS[name]):
            start = _best_passive_start(entries, plant, kw)
        entry = tune_law(name, entries, kw, best_passive=start)
    entry["seconds"] = round(time.perf_counter() - t0, 1)
    entry["sample"] = {"n": len(entries), "seed": seed}
    return entry


def _write_sweep(out_dir: Path, coefs, sweep, entry):
    with open(out_dir / "passive_sweep.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["coefficient_Ns_per_m", "action", "mean_return"])
        pl = Plant.reference("full")
        from .base import damper_actions
        for c, r in zip(coefs, sweep):
            w.writerow([f"{c:.6g}", f"{float(damper_actions(c, pl.d_min, pl.d_max)):.6f}", f"{r:.9f}"])
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except Exception:                       # pragma: no cover
        return
    d_opt = entry["params"]["coefficient"]
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=120)
    ax.semilogx(coefs, sweep, "o-", ms=3, lw=1, label=f"sweep ({len(coefs)} log-spaced)")
    ax.plot([d_opt], [entry["mean_return"]], "r*", ms=14,
            label=f"optimum (bounded Brent): {d_opt:.0f} N s/m, {entry['mean_return']:.4f}")
    ev = np.array(entry["optimizer"]["evaluations"])
    ax.plot(ev[:, 0], ev[:, 1], "x", color="0.4", ms=5, label="optimizer evaluations")
    ax.set_xlabel("damper coefficient d [N s/m]")
    ax.set_ylabel("mean return (objective)")
    ax.set_title(f"Passive damper on {entry['sample']['n']} train scenarios (seed {entry['sample']['seed']})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(out_dir / "passive_sweep.png")
    plt.close(fig)


def _suite_means(tuned: dict, env_kwargs=None) -> dict:
    """Mean return of each tuned law (and the nominal passive) on the whole train suite."""
    from . import make_agent
    from terminal_entry.envs.core import EnvCore
    plant = Plant.from_core(EnvCore(**{**(env_kwargs or {}), "distribution": None}))
    entries = suite("train", (env_kwargs or {}).get("params"))
    out = {}
    cache = {}
    specs = [f"passive:{plant.d_nominal:g}"] + [n for n in TUNED_LAWS if n in tuned]
    for spec in specs:
        name = spec.split(":")[0]
        if name in TUNED_LAWS:
            cls, names = TUNED_LAWS[name]
            ctrl = cls(**tuned[name]["params"])
        else:
            ctrl = make_agent(spec, plant)
        r = rollout(ctrl, entries, env_kwargs=env_kwargs, venv_cache=cache)
        out[spec] = {"mean": r.mean, "std": float(np.std(r.returns)), "n": len(entries)}
    return out


def tune_all(n_scenarios: int = DEFAULT_N, seed: int = DEFAULT_SEED, out_dir=None, only=None,
             env_kwargs=None, sweep_points: int = SWEEP_POINTS, log=print) -> dict:
    """Tune the laws (``only``: a list of names; the file's other entries are
    kept) and write ``tuned.json`` (+ the sweep CSV/PNG when ``best-passive`` is
    tuned) into ``out_dir`` (default ``models/baselines``)."""
    out_dir = Path(out_dir) if out_dir is not None else OUT_DIR
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "tuned.json"
    data = json.loads(path.read_text()) if path.is_file() else {}
    names = list(only) if only else list(TUNED_LAWS)
    for n in names:
        if n not in TUNED_LAWS:
            raise ValueError(f"unknown law {n!r}; tunable: {', '.join(TUNED_LAWS)}")
    controllers = dict(data.get("controllers", {})) if only else {}
    idx, _ = train_sample(n_scenarios, seed, (env_kwargs or {}).get("params"))
    for name in TUNED_LAWS:
        if name not in names:
            continue
        log(f"tuning {name} ...")
        start = None
        if name != "best-passive" and "best-passive" in controllers:
            start = controllers["best-passive"]["params"]["coefficient"]
        entry = tune(name, n_scenarios, seed, env_kwargs=env_kwargs, start=start, sweep_points=sweep_points)
        sweep = entry.pop("_sweep", None)
        if sweep is not None:
            _write_sweep(out_dir, *sweep, entry)
        controllers[name] = entry
        log(f"  {name}: {entry['params']}  mean return {entry['mean_return']:.5f}  "
            f"({entry['optimizer'].get('nfev', '?')} optimizer evaluations, {entry['seconds']} s)")
    cmd = COMMAND.format(n=n_scenarios, seed=seed)
    if str(out_dir.resolve()) != str(OUT_DIR.resolve()):
        cmd += f" --out {out_dir}"
    data = {
        "format": 1,
        "description": "baseline controller parameters tuned on a fixed sample of the train suite "
                       "(agents/tuning.py); make_agent loads them",
        "command": cmd,
        "sample": {"suite": "train", "fingerprint": suite_fingerprint("train", (env_kwargs or {}).get("params")),
                   "n": len(idx), "seed": seed,
                   "draw": "numpy.random.default_rng(seed).choice(200, n, replace=False), sorted",
                   "indices": idx},
        "env": {"id": "TerminalEntry-v0", **{k: v for k, v in (env_kwargs or {}).items()},
                "note": "defaults of TerminalEntry-v0 unless given"},
        "objective": "mean episode return (= w_E energy removed / E_ref - w_F peak / F_ref) on the sample",
        "controllers": controllers,
    }
    log("mean returns on the whole train suite ...")
    data["train_suite_mean_return"] = _suite_means(controllers, env_kwargs)
    for k, v in data["train_suite_mean_return"].items():
        log(f"  {k:>22s}: {v['mean']:.5f}")
    path.write_text(json.dumps(data, indent=1) + "\n")
    log(f"wrote {path}")
    return data


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m terminal_entry.agents.tuning", description=__doc__.split("\n")[0])
    ap.add_argument("--n-scenarios", type=int, default=DEFAULT_N, help="train entries in the sample (64)")
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED, help="seed of the sample draw (0)")
    ap.add_argument("--out", default=None, help="output folder (models/baselines)")
    ap.add_argument("--only", action="append", default=None, metavar="NAME",
                    help=f"tune only this law (repeatable): {', '.join(TUNED_LAWS)}")
    ap.add_argument("--sweep-points", type=int, default=SWEEP_POINTS)
    a = ap.parse_args(argv)
    try:
        tune_all(a.n_scenarios, a.seed, a.out, a.only, sweep_points=a.sweep_points)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
