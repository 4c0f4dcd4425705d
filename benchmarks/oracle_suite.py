"""The oracle on a whole suite: how much its optimization adds over its best
warm start (issue 4, "what it must show" 1).

For every scenario of the suite (or its first ``--n``) the oracle
(``agents.oracle.optimize_schedule``) starts from the constant schedules and
the baseline controllers' realized schedules (those ``agents.make_agent`` can
build: the tuned ones need ``models/baselines/tuned.json``) and optimizes the
damping schedule. Writes to ``--out``:

* ``oracle_<suite>.csv``: one row per scenario: its keys, the window of
  optimized steps, every warm start's return, the best warm start, the oracle's
  return, the gain (absolute and in % of |best warm return|), the damper's
  authority (best minus worst constant schedule), rollouts, environment steps,
  iterations and wall time;
* ``oracle_<suite>.json``: the summary: the share of scenarios with a gain
  above 0.5 % (the criterion: at least half), quantiles of the gain, means,
  scenario classes (no trumpet contact, no authority), rollouts/s, settings,
  the command;
* ``oracle_<suite>_gain.png``: histogram of the gain (%).

The results do not depend on ``--workers`` (each scenario is optimized on its
own, deterministically, with a budget counted in environment steps, not in
seconds). Schedules go to the oracle's cache (``models/oracle_cache/``) so
that the evaluator's ``oracle`` agent replays them without re-optimizing.

    python benchmarks/oracle_suite.py --suite test [--n N] [--workers K] \\
        [--budget STEPS] [--method slp|lbfgs] [--global-steps STEPS] [--warm SPECS] \\
        --out benchmarks/results/oracle/
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from terminal_entry.agents import oracle as O  # noqa: E402
from terminal_entry.envs import core as C  # noqa: E402
from terminal_entry.envs import scenarios as S  # noqa: E402

THRESHOLD_PCT = 0.5

_CORE = None


def _core():
    global _CORE
    if _CORE is None:
        _CORE = C.EnvCore(distribution=None)
    return _CORE


def _work(job):
    i, entry, controllers, settings = job
    res = O.optimize_schedule(_core(), entry, settings, controllers)
    return i, res.to_json()


def run_suite(suite: str = "test", n: int | None = None, workers: int = 1,
              settings: O.OracleSettings | None = None, cache_dir=O.DEFAULT_CACHE_DIR,
              fresh: bool = False, progress: bool = True):
    """Optimize every scenario; returns (entries, results as dicts, controllers
    available, wall time)."""
    settings = settings or O.OracleSettings()
    entries = S.suite(suite)
    if n is not None:
        entries = entries[:n]
    core = _core()
    t0 = time.perf_counter()
    ctrl = {}
    # with workers the controllers' schedules are computed per scenario in the
    # workers (mpc costs seconds per entry); here, in one batch
    for spec in settings.warm_specs if workers == 1 else ():
        s = O.controller_schedules(spec, entries, core)
        if s is not None:
            ctrl[spec] = s
    oracle = O.OracleController(core, settings, cache_dir=cache_dir) if cache_dir is not None else None
    results = [None] * len(entries)
    jobs = []
    for i, e in enumerate(entries):
        if oracle is not None and not fresh:
            r = oracle.load_cached(e)
            if r is not None:
                results[i] = r.to_json()
                continue
        jobs.append((i, e, {k: v[i] for k, v in ctrl.items()} if workers == 1 else None, settings))
    bar = None
    if progress:
        try:
            from tqdm import tqdm
            bar = tqdm(total=len(jobs), desc=f"oracle {suite}", unit="scenario", file=sys.stderr)
        except ImportError:
            pass

    def done(i, rj):
        results[i] = rj
        if oracle is not None:
            oracle.store(entries[i], O.OracleResult.from_json(rj))
        if bar is not None:
            bar.update(1)

    if workers > 1 and len(jobs) > 1:
        import multiprocessing as mp
        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as ex:
            for i, rj in ex.map(_work, jobs, chunksize=1):
                done(i, rj)
    else:
        for job in jobs:
            done(*_work(job))
    if bar is not None:
        bar.close()
    used = sorted({k for r in results for k in r["warm_starts"] if k in settings.warm_specs})
    return entries, results, used, time.perf_counter() - t0


def summarize(entries, results, controllers, wall, settings, suite, command):
    gain = np.array([r["ret"] - r["best_warm_return"] for r in results])
    ref = np.array([abs(r["best_warm_return"]) for r in results])
    pct = 100.0 * gain / np.maximum(ref, 1e-12)
    no_contact = np.array([r["window"][0] < 0 for r in results])
    consts = [[v for k, v in r["warm_starts"].items() if k.startswith("constant:")] for r in results]
    authority = np.array([max(c) - min(c) for c in consts])
    low_auth = authority < THRESHOLD_PCT / 100.0 * ref
    rollouts = int(sum(r["rollouts"] for r in results))
    steps = int(sum(r["env_steps"] for r in results))
    cpu = float(sum(r["wall_s"] for r in results))
    best_names = {}
    for r in results:
        best_names[r["best_warm"]] = best_names.get(r["best_warm"], 0) + 1
    q = [0, 10, 25, 50, 75, 90, 100]
    share = float(np.mean(pct > THRESHOLD_PCT))
    return {
        "suite": suite, "suite_fingerprint": S.suite_fingerprint(suite), "n_scenarios": len(results),
        "criterion": f"gain > {THRESHOLD_PCT} % of |best warm return| on at least half of the scenarios",
        "share_gain_above_threshold": share, "criterion_met": bool(share >= 0.5),
        "gain_pct_quantiles": {f"q{k}": float(np.percentile(pct, k)) for k in q},
        "gain_abs_quantiles": {f"q{k}": float(np.percentile(gain, k)) for k in q},
        "mean_gain_pct": float(pct.mean()), "mean_gain_abs": float(gain.mean()),
        "mean_oracle_return": float(np.mean([r["ret"] for r in results])),
        "mean_best_warm_return": float(np.mean([r["best_warm_return"] for r in results])),
        "best_warm_start_counts": best_names,
        "n_no_trumpet_contact": int(no_contact.sum()),
        "n_low_authority": int(low_auth.sum()),
        "share_gain_above_threshold_where_authority": float(np.mean(pct[~low_auth] > THRESHOLD_PCT))
        if (~low_auth).any() else None,
        "min_gain_abs": float(gain.min()),
        "rollouts": rollouts, "env_steps": steps,
        "rollouts_per_scenario_mean": rollouts / len(results),
        "optimizer_seconds_sum": cpu, "wall_s": wall,
        "seconds_per_scenario_mean": cpu / len(results),
        "rollouts_per_s": rollouts / max(cpu, 1e-9), "env_steps_per_s": steps / max(cpu, 1e-9),
        "warm_start_controllers": controllers,
        "settings": settings.key(), "command": command,
        "notes": "gain = oracle return - best warm-start return; % of |best warm-start return|. "
                 "rollouts count every simulated row (most start mid-episode from a snapshot); "
                 "env_steps counts control steps. Times are per process (sum over workers).",
    }


def write_outputs(out, suite, entries, results, summary):
    suite = suite.replace("/", "-")          # envelope/test -> oracle_envelope-test.csv
    os.makedirs(out, exist_ok=True)
    keys = []
    for e in entries:
        for k in e:
            if k not in keys:
                keys.append(k)
    warm_names = []
    for r in results:
        for k in r["warm_starts"]:
            if k not in warm_names:
                warm_names.append(k)
    path = os.path.join(out, f"oracle_{suite}.csv")
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["index"] + keys + ["n_steps", "window_first", "window_last"]
                   + [f"warm:{k}" for k in warm_names]
                   + ["best_warm", "best_warm_return", "oracle_return", "gain", "gain_pct",
                      "authority", "rollouts", "env_steps", "iterations", "wall_s"])
        for i, (e, r) in enumerate(zip(entries, results)):
            consts = [v for k, v in r["warm_starts"].items() if k.startswith("constant:")]
            g = r["ret"] - r["best_warm_return"]
            w.writerow([i] + [e.get(k, "") for k in keys] + [r["n_steps"], r["window"][0], r["window"][1]]
                       + [f"{r['warm_starts'].get(k, float('nan')):.10g}" for k in warm_names]
                       + [r["best_warm"], f"{r['best_warm_return']:.12g}", f"{r['ret']:.12g}", f"{g:.6g}",
                          f"{100 * g / max(abs(r['best_warm_return']), 1e-12):.6g}",
                          f"{max(consts) - min(consts):.6g}", r["rollouts"], r["env_steps"],
                          r["iterations"], f"{r['wall_s']:.3f}"])
    with open(os.path.join(out, f"oracle_{suite}.json"), "w") as fh:
        json.dump(summary, fh, indent=2)
    _histogram(os.path.join(out, f"oracle_{suite}_gain.png"), results, summary)


def _histogram(path, results, summary):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pct = np.array([100 * (r["ret"] - r["best_warm_return"]) / max(abs(r["best_warm_return"]), 1e-12)
                    for r in results])
    fig, ax = plt.subplots(figsize=(7, 4))
    hi = max(1.0, float(np.ceil(pct.max())))
    bins = np.concatenate([[-1e-9, THRESHOLD_PCT], np.linspace(1.0, hi, max(2, int(hi)))]) \
        if hi > 1.0 else np.linspace(0, 1, 11)
    ax.hist(pct, bins=np.unique(bins), color="#4477aa", edgecolor="white")
    ax.axvline(THRESHOLD_PCT, color="#cc3311", ls="--", label=f"{THRESHOLD_PCT} % threshold")
    ax.set_xlabel("oracle gain over its best warm start [% of |return|]")
    ax.set_ylabel("scenarios")
    ax.set_title(f"oracle on '{summary['suite']}' ({summary['n_scenarios']} scenarios): "
                 f"{100 * summary['share_gain_above_threshold']:.0f} % above {THRESHOLD_PCT} %, "
                 f"median {summary['gain_pct_quantiles']['q50']:.2f} %", fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--suite", default="test", choices=S.suite_names(qualified=True))
    ap.add_argument("--n", type=int, default=None, help="first N scenarios of the suite (default: all)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--budget", type=int, default=O.OracleSettings.budget_steps,
                    help="environment control steps per scenario for the optimization")
    ap.add_argument("--method", default="slp", choices=("slp", "lbfgs"))
    ap.add_argument("--global-steps", type=int, default=O.OracleSettings.global_steps,
                    help="environment steps per scenario of the global bang-bang search (0: off)")
    ap.add_argument("--warm", default=",".join(O.WARM_SPECS),
                    help="controllers whose realized schedules are warm starts (comma-separated; '' none)")
    ap.add_argument("--out", default="benchmarks/results/oracle/")
    ap.add_argument("--cache", default=str(O.DEFAULT_CACHE_DIR),
                    help="oracle cache directory ('none': no cache)")
    ap.add_argument("--fresh", action="store_true", help="re-optimize scenarios found in the cache")
    args = ap.parse_args(argv)
    if args.n is not None and args.n < 1:
        ap.error("--n must be >= 1")
    if args.workers < 1:
        ap.error("--workers must be >= 1")
    settings = O.OracleSettings(method=args.method, budget_steps=args.budget,
                                global_switches=O.OracleSettings.global_switches if args.global_steps > 0 else 0,
                                global_steps=max(0, args.global_steps),
                                warm_specs=tuple(w.strip() for w in args.warm.split(",") if w.strip()))
    cache = None if args.cache.lower() == "none" else args.cache
    entries, results, ctrl, wall = run_suite(args.suite, args.n, args.workers, settings, cache, args.fresh)
    command = "python benchmarks/oracle_suite.py " + " ".join(argv if argv is not None else sys.argv[1:])
    summary = summarize(entries, results, ctrl, wall, settings, args.suite, command)
    write_outputs(args.out, args.suite, entries, results, summary)
    q = summary["gain_pct_quantiles"]
    print(f"oracle on {args.suite!r}, {len(results)} scenarios: gain > {THRESHOLD_PCT} % on "
          f"{100 * summary['share_gain_above_threshold']:.1f} % (criterion "
          f"{'met' if summary['criterion_met'] else 'NOT met'}); gain % quantiles "
          + ", ".join(f"{k} {v:.2f}" for k, v in q.items())
          + f"; no trumpet contact {summary['n_no_trumpet_contact']}, low authority "
          f"{summary['n_low_authority']}; {summary['rollouts_per_s']:.0f} rollouts/s, "
          f"{summary['seconds_per_scenario_mean']:.2f} s/scenario, wall {wall:.0f} s; "
          f"warm-start controllers: {', '.join(ctrl) or 'none'}")
    return 0 if summary["criterion_met"] else 1


if __name__ == "__main__":
    sys.exit(main())
