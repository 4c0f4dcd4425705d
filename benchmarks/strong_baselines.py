"""The figures of issue 11 (strong baselines) on one suite.

Runs best-passive, scheduled-passive, mpc (its model's carrier mass the
nominal one, and, with ``--wrong-load``, at the ends of the load range) and
the oracle on the suite's first N entries with the evaluator (blocks over
``--workers`` processes; numbers independent of the count), then reports:

* each controller's paired difference to best-passive with its 95 %
  interval, and its share of the oracle's headroom,
  ``sum(R - R_bp) / sum(R_oracle - R_bp)``, with a paired bootstrap interval
  (entries resampled jointly);
* mpc's worst entry against best-passive, beside the width of its
  difference interval (issue 11: never worse by more than that width);
* mpc's cost: model steps and wall time per control step and per episode,
  real-time factor (simulated seconds / wall seconds), measured in this
  process on ``--cost-entries`` entries;
* the oracle against every other controller on every entry (it must be at
  least each), and its mean against an older oracle's stored episodes
  (``--old-oracle``, default the committed benchmark's
  ``benchmarks/results/episodes/oracle.csv``).

Writes ``strong_baselines.json`` and ``strong_baselines.md`` and each
controller's ``episodes/<label>.csv`` to ``--out``.

    python benchmarks/strong_baselines.py --suite test --workers 2 --out benchmarks/results/strong
    python benchmarks/strong_baselines.py --suite validation --episodes 8 --no-oracle --out runs/strong_val
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from terminal_entry.training import evaluate as E  # noqa: E402
from terminal_entry.training.stats import N_BOOT, SEED, paired_difference_ci  # noqa: E402

OLD_ORACLE = Path(__file__).resolve().parent / "results" / "episodes" / "oracle.csv"


def headroom_ci(r, r_ref, r_or, n_boot=N_BOOT, seed=SEED):
    """(share, low, high) of sum(r - r_ref) / sum(r_or - r_ref), paired bootstrap."""
    d, h = np.asarray(r) - r_ref, np.asarray(r_or) - r_ref
    rng = np.random.Generator(np.random.PCG64(seed))
    idx = rng.integers(0, len(d), size=(n_boot, len(d)))
    hs = h[idx].sum(axis=1)
    ok = hs > 0
    shares = d[idx].sum(axis=1)[ok] / hs[ok]
    lo, hi = np.quantile(shares, [0.025, 0.975]) if ok.any() else (np.nan, np.nan)
    return float(d.sum() / h.sum()) if h.sum() > 0 else float("nan"), float(lo), float(hi)


def mpc_cost(spec, entries):
    """Per-control-step and per-episode cost of ``spec`` on ``entries`` (this process)."""
    from controller_cost import timed_rollout
    from terminal_entry.agents import make_agent
    ctrl = make_agent(spec, E.make_env())
    timed_rollout(ctrl, entries[:1])                    # compile
    for k in ctrl.stats:
        ctrl.stats[k] = 0 * ctrl.stats[k]
    res, wall, sim = timed_rollout(ctrl, entries)
    steps = int(res.steps.sum())
    st = ctrl.stats
    return {"entries": len(entries), "control_steps": steps, "simulated_s": sim, "wall_s": wall,
            "model_steps_per_control_step": st["model_steps"] / steps,
            "model_steps_per_episode": st["model_steps"] / len(entries),
            "replans_per_episode": st["replans"] / len(entries),
            "wall_ms_per_control_step": 1e3 * wall / steps, "wall_s_per_episode": wall / len(entries),
            "us_per_model_step": 1e6 * st["plan_seconds"] / max(1, st["model_steps"]),
            "real_time_factor": sim / wall}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--suite", default="test")
    ap.add_argument("--episodes", type=int, default=None)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--mpc", default="mpc", help="the mpc spec (default: mpc, its defaults)")
    ap.add_argument("--wrong-load", default="",
                    help="model loads (factors of the set's carrier mass: 1 the empty carrier, 2 the full one; "
                         "e.g. 1,2; not among the oracle's warm starts, so the oracle need not dominate them) for mpc runs "
                         "with a wrong model (default: none)")
    ap.add_argument("--no-oracle", action="store_true")
    ap.add_argument("--old-oracle", default=str(OLD_ORACLE))
    ap.add_argument("--cost-entries", type=int, default=2)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    out = Path(args.out)
    entries = E.suite_entries(args.suite, args.episodes)
    specs = {"best-passive": "best-passive", "scheduled-passive": "scheduled-passive", "mpc": args.mpc}
    from terminal_entry.envs.scenarios import build_scenario, carrier_key, value_at
    base = build_scenario({})                       # the environment's default parameter set
    m0 = float(value_at(base.data, carrier_key(base)))
    for f in (x.strip() for x in args.wrong_load.split(",") if x.strip()):
        specs[f"mpc (model mass {float(f) * m0:.0f} kg)"] = f"{args.mpc}{',' if ':' in args.mpc else ':'}load={f}"
    if not args.no_oracle:
        specs["oracle"] = "oracle"
    rows = {}
    with E.Evaluator(args.workers, progress=True) as ev:
        for label, spec in specs.items():
            t0 = time.perf_counter()
            rows[label] = ev.run(spec, entries, env_kwargs={}, desc=label)
            print(f"{label}: {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    r = {k: E.column(v, "return") for k, v in rows.items()}
    bp = r["best-passive"]
    report = {"suite": args.suite, "episodes": len(entries), "specs": specs, "controllers": {}}
    for label, v in r.items():
        d, lo, hi = paired_difference_ci(v, bp)
        c = {"mean_return": float(v.mean()), "diff_best_passive": [d, lo, hi],
             "worst_entry_diff": float((v - bp).min()), "diff_ci_width": hi - lo,
             "better_entries": int((v > bp + 1e-12).sum()), "worse_entries": int((v < bp - 1e-12).sum()),
             "peak_force_mean": float(E.column(rows[label], "peak_contact_force").mean()),
             "peak_force_p95": float(np.percentile(E.column(rows[label], "peak_contact_force"), 95))}
        if "oracle" in r:
            c["headroom_share"] = headroom_ci(v, bp, r["oracle"])
        report["controllers"][label] = c
    if "oracle" in r:
        o = r["oracle"]
        report["oracle_below"] = {k: [int(i) for i in np.flatnonzero(v > o + 1e-9 * np.maximum(1, abs(v)))]
                                  for k, v in r.items() if k != "oracle"}
        old = Path(args.old_oracle)
        if old.is_file():
            with open(old, newline="") as f:
                prev = {int(x["suite_index"]): x for x in csv.DictReader(f)}
            same = all(e["suite_index"] in prev and all(prev[e["suite_index"]].get(k) is not None and
                                                        float(prev[e["suite_index"]][k]) == float(v)
                                                        for k, v in entry.items() if k != "params")
                       for e, entry in zip(rows["oracle"], entries))     # the same scenarios
            if same:
                p = np.array([float(prev[e["suite_index"]]["return"]) for e in rows["oracle"]])
                report["oracle_vs_old"] = {"file": str(old), "old_mean": float(p.mean()), "new_mean": float(o.mean()),
                                           "moved": list(paired_difference_ci(o, p)),
                                           "note": "the old file's physics may differ (integrator)"}
    if args.cost_entries > 0:
        report["mpc_cost"] = mpc_cost(args.mpc, entries[:args.cost_entries])
    from terminal_entry.envs.physics.run import atomic_write_text
    for label, v in rows.items():
        atomic_write_text(out / "episodes" / f"{E.slug(label)}.csv", E.episodes_csv(v))
    atomic_write_text(out / "strong_baselines.json", E._json_text(report))
    atomic_write_text(out / "strong_baselines.md", markdown(report))
    print(markdown(report))
    return 0


def markdown(rep) -> str:
    lines = [f"# Strong baselines on `{rep['suite']}` ({rep['episodes']} entries)", "",
             "| controller | mean return | diff. to best-passive [95 % CI] | worst entry | better / worse entries | "
             "peak F mean / p95 [kN] | headroom captured [95 % CI] |", "|---|---:|---:|---:|---:|---:|---:|"]
    for k, c in rep["controllers"].items():
        d = c["diff_best_passive"]
        h = c.get("headroom_share")
        hs = f"{100 * h[0]:.0f} % [{100 * h[1]:.0f}, {100 * h[2]:.0f}]" if h else "n/a"
        lines.append(f"| {k} | {c['mean_return']:.4f} | {d[0]:+.4f} [{d[1]:+.4f}, {d[2]:+.4f}] | "
                     f"{c['worst_entry_diff']:+.4f} | {c['better_entries']} / {c['worse_entries']} | "
                     f"{c['peak_force_mean'] / 1e3:.1f} / {c['peak_force_p95'] / 1e3:.1f} | {hs} |")
    if "mpc_cost" in rep:
        m = rep["mpc_cost"]
        lines += ["", f"mpc cost ({m['entries']} entries, one process): {m['model_steps_per_control_step']:.0f} "
                      f"model steps and {m['wall_ms_per_control_step']:.1f} ms per control step "
                      f"({m['us_per_model_step']:.0f} us per model step), {m['wall_s_per_episode']:.1f} s per "
                      f"episode, real-time factor {m['real_time_factor']:.3f}."]
    if "oracle_below" in rep:
        bad = {k: v for k, v in rep["oracle_below"].items() if v}
        lines += ["", "Oracle at least every controller on every entry: " +
                  ("yes" if not bad else f"NO: {bad}")]
    if "oracle_vs_old" in rep:
        o = rep["oracle_vs_old"]
        lines.append(f"Oracle mean {o['new_mean']:.4f} vs the old {o['old_mean']:.4f}: moved "
                     f"{o['moved'][0]:+.4f} [{o['moved'][1]:+.4f}, {o['moved'][2]:+.4f}] ({o['note']}).")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
