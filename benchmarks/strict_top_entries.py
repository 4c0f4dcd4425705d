"""What knowing which entries set a group's p95 is worth to a policy (issue 12).

    python benchmarks/strict_top_entries.py [--policy SPEC] [--strict SPEC ...] [--top 1 2 3]
                                            [--suite validation] [--workers 2] [--out DIR]

Issue 12's group criterion asks that in every group (speed thirds x carrier
halves x amplitude halves) the 95th-percentile peak contact force be no
higher than best-passive's. With up to 21 entries, a group's p95 lies
between its two highest peaks, so only those entries decide it. A policy
that is strict (a peak margin below 0) on those entries, and acts as
before on the rest, would keep its gains elsewhere. Whether that pays is
the question before building a predictor of such entries.

This answers it with a *privileged* flag: each group's ``--top`` entries by
best-passive's peak, read off the reference episodes, which no controller
knows. The composite takes the ``--strict`` run's episode on flagged
entries and the ``--policy`` run's elsewhere. A per-entry choice between
two memoryless settings of one policy is itself a controller, so the
composite's returns and peaks are exactly that controller's. It bounds
what any per-entry flag of this kind can buy.

Prints and writes (``strict_top.md``, ``strict_top.json`` in ``--out``)
one row per strict setting and ``--top``: the paired difference to
best-passive [95 % CI], the flagged entries, and the groups whose p95 peak
is higher (by how much) or whose interval is below 0
(``training.groups.versus_reference``). Validation or a suite file only:
the held-out suites are refused.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from load_knowledge import refuse_held_out, versus_reference  # noqa: E402  (the same folder)
from terminal_entry.envs.physics.run import atomic_write_text  # noqa: E402
from terminal_entry.training import evaluate as E  # noqa: E402
from terminal_entry.training import groups as G  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
POLICY = "plans:models/plan_values_union2/TerminalEntry-v0_1/best"    # learned of the sixth final run
STRICT = tuple(f"plans:models/plan_values_union2/TerminalEntry-v0_1/best,peak_margin={m}" for m in (-100, -300, -1000))


def top_of_groups(reference_rows, top: int) -> np.ndarray:
    """Whether each entry is among its group's ``top`` entries by the reference's peak contact force."""
    peak = E.column(reference_rows, "peak_contact_force")
    gi = G.group_index(reference_rows, G.group_edges(reference_rows))
    flag = np.zeros(len(peak), dtype=bool)
    for g in set(gi):
        members = np.array([i for i, x in enumerate(gi) if x == g])
        flag[members[np.argsort(-peak[members], kind="stable")[:top]]] = True
    return flag


def composite(policy_rows, strict_rows, flag) -> list[dict]:
    """The strict run's episode where ``flag`` is set, the policy's elsewhere (the same entries, in order)."""
    for p, s in zip(policy_rows, strict_rows, strict=True):
        if (p["suite_index"], p["seed"]) != (s["suite_index"], s["seed"]):
            raise ValueError(f"the runs' entries differ at suite index {p['suite_index']}")
    return [dict(s if f else p) for p, s, f in zip(policy_rows, strict_rows, flag)]


def judge(rows, reference_rows, label: str) -> dict:
    """``load_knowledge.versus_reference``'s figures against the reference and
    the groups that fail issue 12's group criteria (by how much, N)."""
    groups = G.versus_reference(rows, reference_rows, label)
    return {"controller": label, **versus_reference(E.column(rows, "return"), E.column(rows, "peak_contact_force"),
                                                    E.column(reference_rows, "return")),
            "groups_higher_p95": [g["peak_p95"] - g["peak_p95_bp"] for g in groups if not g["peak_ok"]],
            "groups_below_0": sum(not g["not_below_0"] for g in groups)}


def markdown(rows, meta) -> str:
    lines = ["# Strict on the entries that set a group's p95 (privileged flag)", "",
             f"`{meta['command']}`. Suite `{meta['suite']}` ({meta['entries']} entries). Policy `{meta['policy']}`; "
             "on each group's top entries by best-passive's peak the strict setting's episode instead "
             "(module doc of `benchmarks/strict_top_entries.py`).", "",
             "| controller | flagged | vs best-passive [95 % CI] | p95 peak [kN] | groups with a higher p95 (by, N) "
             "| groups below 0 |", "|---|---:|---:|---:|---|---:|"]
    for x in rows:
        by = ", ".join(f"{v:.3g}" for v in x["groups_higher_p95"]) or "none"
        d, lo, hi = x["vs_best_passive"]
        lines.append(f"| {x['controller']} | {x['flagged']} | {d:+.4f} [{lo:+.4f}, {hi:+.4f}] | "
                     f"{x['p95_peak_kN']:.1f} | {len(x['groups_higher_p95'])} ({by}) | {x['groups_below_0']} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default=POLICY)
    ap.add_argument("--strict", action="append", help=f"a strict setting (repeatable; default {', '.join(STRICT)})")
    ap.add_argument("--top", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--suite", default="validation")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "strict_top"))
    a = ap.parse_args(argv)
    refuse_held_out(ap, a.suite, "a probe")
    if min(a.top) < 1:
        ap.error("--top: at least 1 entry per group")
    strict = a.strict or list(STRICT)
    try:
        with E.Evaluator(a.workers, False) as ev:
            base = E.evaluate(a.policy, a.suite, evaluator=ev)
            runs = {s: E.evaluate(s, a.suite, evaluator=ev, compare=False)["rows"] for s in strict}
    except ValueError as e:                  # a bad spec or suite (AgentError, ScenarioError)
        print(f"strict_top_entries: {e}", file=sys.stderr)
        return 2
    ref = base["reference_rows"]
    rows = [{**judge(base["rows"], ref, a.policy), "flagged": 0}]
    for s, srows in runs.items():
        rows.append({**judge(srows, ref, s), "flagged": len(ref)})
        for k in a.top:
            flag = top_of_groups(ref, k)
            rows.append({**judge(composite(base["rows"], srows, flag), ref, f"{s} on each group's top {k}"),
                         "flagged": int(flag.sum())})
    meta = {"command": "python benchmarks/strict_top_entries.py " + " ".join(argv if argv is not None else sys.argv[1:]),
            "suite": a.suite, "entries": len(ref), "policy": a.policy, "strict": strict, "top": a.top}
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "strict_top.json", json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")
    text = markdown(rows, meta)
    atomic_write_text(out / "strict_top.md", text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
