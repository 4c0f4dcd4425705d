"""Choose the shipped policy on the validation suite (and nothing else).

    python benchmarks/select_policy.py [--models models] [--workers 2] [--out benchmarks/results] [--write-learned]

Every trained model of models/ (each models/**/model.zip, SB3 or ES, and
each plan-value folder, models/**/plan_values.npz) is run on all 100 entries of the default
distribution's ``validation`` suite (the evaluator of training/evaluate.py,
deterministic actions), beside best-passive on the same entries. The chosen
policy is the one with the highest mean return among those that meet issue
12's load criteria on validation: a 95th-percentile peak contact force no
higher than best-passive's over the suite and in each of its groups
(``training.groups``: speed thirds x carrier halves x amplitude halves, as
the verdict bins the held-out suites), and no group's paired interval
below 0. A policy that buys return with load is not eligible. If none
meets them all, the best among those whose suite-wide p95 is no higher
(the rule up to the sixth final run), flagged; if none of those either,
the highest mean return, flagged. ``--write-learned`` points ``models/learned.json`` at
it. Writes policy_selection.md and policy_selection.json. The held-out
suites are run afterwards, once, by ``benchmarks/final_policies.sh``, which
calls this first.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from terminal_entry.envs.physics.run import atomic_write_text
from terminal_entry.envs.scenarios import DEFAULT_DISTRIBUTION_NAME
from terminal_entry.training import groups as G
from terminal_entry.training.benchmark import model_files, model_folder, shown_path
from terminal_entry.training.evaluate import Evaluator, suite_entries
from terminal_entry.training.stats import paired_difference_ci

REFERENCE = "best-passive"
SUITE = "validation"


def _run(ev, spec, entries):
    rows = ev.run(spec, entries)
    return np.array([r["return"] for r in rows]), np.array([r["peak_contact_force"] for r in rows]), rows


def meets(v: dict, ref_p95: float) -> bool:
    """Whether a policy's validation score meets the rule's load criteria (module doc)."""
    return v["peak_p95"] <= ref_p95 and not v["groups_higher_p95"] and not v["groups_below_0"]


def choose(scores: dict, ref_p95: float) -> tuple[str, bool]:
    """(label, eligible): the best mean return among the policies that meet
    the load criteria (:func:`meets`); else among those whose suite-wide p95
    is no higher than ``ref_p95``; else overall (both not eligible)."""
    ok = {k: v for k, v in scores.items() if meets(v, ref_p95)}
    pool = ok or {k: v for k, v in scores.items() if v["peak_p95"] <= ref_p95} or scores
    return max(pool, key=lambda k: pool[k]["mean_return"]), bool(ok)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", default=None, help="models folder (default: the shipped models)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--write-learned", action="store_true", help="point models/learned.json at the chosen policy")
    a = ap.parse_args(argv)
    files = model_files(a.models)
    if not files:
        print(f"no model.zip or plan_values.npz under {a.models or 'the shipped models'}", file=sys.stderr)
        return 1
    val = suite_entries(SUITE)
    with Evaluator(a.workers, progress=False) as ev:
        r_bp, p_bp, rows_bp = _run(ev, REFERENCE, val)
        scores = {}
        for label, spec in files:
            r, pk, rows = _run(ev, spec, val)
            d, lo, hi = paired_difference_ci(r, r_bp)
            groups = G.versus_reference(rows, rows_bp)
            scores[label] = {"mean_return": float(r.mean()), "diff": d, "ci_low": lo, "ci_high": hi,
                             "peak_p95": float(np.percentile(pk, 95)), "spec": shown_path(spec),
                             "path": shown_path(str(model_folder(spec))),
                             "groups_higher_p95": sum(not g["peak_ok"] for g in groups),
                             "groups_below_0": sum(not g["not_below_0"] for g in groups), "groups": len(groups)}
    ref_p95 = float(np.percentile(p_bp, 95))
    chosen, eligible = choose(scores, ref_p95)
    res = {"suite": SUITE, "distribution": DEFAULT_DISTRIBUTION_NAME, "entries": len(val),
           "validation_best_passive": float(r_bp.mean()), "validation_best_passive_peak_p95": ref_p95,
           "validation": {k: v["mean_return"] for k, v in scores.items()}, "scores": scores,
           "chosen": chosen, "eligible": eligible,
           "rule": "highest validation mean return among the policies whose p95 peak contact force is "
                   "no higher than best-passive's over the suite and in every group, with no group's paired "
                   "interval below 0"}
    lines = ["# Policy selection: the shipped policy, chosen on validation", "",
             f"`python benchmarks/select_policy.py` ({SUITE}: {len(val)} entries of the `{DEFAULT_DISTRIBUTION_NAME}` "
             "distribution; deterministic actions; paired bootstrap 95 % intervals). Rule: " + res["rule"] + ".", "",
             f"best-passive on validation: {r_bp.mean():.4f}, p95 peak contact force {ref_p95 / 1e3:.1f} kN.", "",
             "Groups: line-speed thirds x carrier halves x swing halves of the suite's range (`training/groups.py`), "
             "as issue 12's verdict bins the held-out suites; on 100 entries a group holds 4 to 12, so its p95 "
             "is about its largest peak. Part of the rule since the seventh final run.", "",
             "| model | validation mean return | vs best-passive [95 % CI] | p95 peak F [kN] | groups with a higher "
             "p95 / below 0 | eligible |",
             "|---|---:|---:|---:|---:|---|"]
    for k, v in sorted(scores.items(), key=lambda kv: -kv[1]["mean_return"]):
        lines.append(f"| {k}{' (**chosen**)' if k == chosen else ''} | {v['mean_return']:.4f} | {v['diff']:+.4f} "
                     f"[{v['ci_low']:+.4f}, {v['ci_high']:+.4f}] | {v['peak_p95'] / 1e3:.1f} | "
                     f"{v['groups_higher_p95']} / {v['groups_below_0']} of {v['groups']} | "
                     f"{'yes' if meets(v, ref_p95) else 'no'} |")
    lines += ["", f"Chosen: `{chosen}`" + ("" if eligible else " (no policy met the load criteria: the best "
                                                                 "with a suite-wide p95 no higher, else overall)")
              + ". Its held-out figures: `benchmarks/results/benchmark.md` (test) and "
              "`benchmarks/results/envelope/benchmark.md` (the envelope grid), from `benchmarks/final_policies.sh`."]
    out = Path(a.out)
    atomic_write_text(out / "policy_selection.md", "\n".join(lines) + "\n")
    atomic_write_text(out / "policy_selection.json", json.dumps(res, indent=2) + "\n")
    if a.write_learned:
        from terminal_entry.agents import LEARNED_PATH, MODELS_DIR
        rel = model_folder(dict(files)[chosen]).resolve().relative_to(MODELS_DIR.resolve())
        learned = {"model": rel.as_posix(), "chosen_on": SUITE,
                   "chosen_by": "benchmarks/select_policy.py: " + res["rule"] + " on the "
                                f"{len(val)} validation entries (benchmarks/results/policy_selection.json)",
                   "validation_mean_return": scores[chosen]["mean_return"],
                   "validation_best_passive": float(r_bp.mean()), "distribution": DEFAULT_DISTRIBUTION_NAME}
        atomic_write_text(LEARNED_PATH, json.dumps(learned, indent=2) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
