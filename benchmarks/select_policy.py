"""Choose the best trained policy on the validation suite, then compare it on
the test suite with best-passive and every classical semi-active law (paired
bootstrap 95 % intervals of the per-scenario return difference).

    python benchmarks/select_policy.py [--models models] [--workers 2] [--out benchmarks/results]

Every models/**/model.zip is evaluated on all 100 validation entries (the
evaluator of training/evaluate.py, deterministic actions); the one with the
highest mean return is the chosen policy. Only it meets the test suite here.
Writes policy_selection.md and policy_selection.json.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from terminal_entry.envs.physics.run import atomic_write_text
from terminal_entry.training.benchmark import model_files
from terminal_entry.training.evaluate import Evaluator, suite_entries
from terminal_entry.training.stats import bootstrap_ci, paired_difference_ci

LAWS = ("best-passive", "skyhook", "balance", "force-limit", "asymmetric-passive")


def _returns(ev, spec, entries):
    return np.array([r["return"] for r in ev.run(spec, entries)])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", default=None, help="models folder (default: the shipped models)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="benchmarks/results")
    a = ap.parse_args(argv)
    files = model_files(a.models)
    if not files:
        print(f"no model.zip under {a.models or 'the shipped models'}", file=sys.stderr)
        return 1
    val, test = suite_entries("validation"), suite_entries("test")
    with Evaluator(a.workers, progress=False) as ev:
        val_bp = _returns(ev, "best-passive", val).mean()
        paths = dict(files)
        scores = {label: float(_returns(ev, f"sb3:{p}", val).mean()) for label, p in files}
        chosen = max(scores, key=scores.get)
        pol = _returns(ev, f"sb3:{paths[chosen]}", test)
        rows = []
        for law in LAWS:
            ref = _returns(ev, law, test)
            d, lo, hi = paired_difference_ci(pol, ref)
            rows.append({"against": law, "mean_return": float(ref.mean()), "diff": d, "ci_low": lo, "ci_high": hi})
    m, lo, hi = bootstrap_ci(pol)
    res = {"validation_best_passive": float(val_bp), "validation": scores, "chosen": chosen,
           "test_return": {"mean": m, "ci_low": lo, "ci_high": hi}, "test_comparisons": rows}
    best_law = max((r for r in rows if r["against"] != "best-passive"), key=lambda r: r["mean_return"])
    lines = ["# Policy selection: the best trained policy on validation, on the test suite", "",
             "`python benchmarks/select_policy.py` (validation: 100 entries; test: 250; deterministic actions).", "",
             f"best-passive on validation: {val_bp:.4f}.", "",
             "| model | validation mean return | vs best-passive |", "|---|---:|---:|"]
    for k, v in sorted(scores.items(), key=lambda kv: -kv[1]):
        lines.append(f"| {k}{' (chosen)' if k == chosen else ''} | {v:.4f} | {v - val_bp:+.4f} |")
    lines += ["", f"Chosen: `{chosen}`; test mean return {m:.4f} [{lo:.4f}, {hi:.4f}].", "",
              "| against (test) | its mean return | policy - it [95 % CI] | interval above 0 |",
              "|---|---:|---:|---|"]
    for r in rows:
        lines.append(f"| {r['against']} | {r['mean_return']:.4f} | {r['diff']:+.4f} [{r['ci_low']:+.4f}, "
                     f"{r['ci_high']:+.4f}] | {'yes' if r['ci_low'] > 0 else 'no'} |")
    lines += ["", f"Best classical law on test: {best_law['against']}."]
    out = Path(a.out)
    atomic_write_text(out / "policy_selection.md", "\n".join(lines) + "\n")
    atomic_write_text(out / "policy_selection.json", json.dumps(res, indent=2) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
