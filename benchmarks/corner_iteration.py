"""Plan-value policies against the shipped one on validation and on corner entries (issue 12).

    python benchmarks/corner_iteration.py --spec plans:runs/plan_values/corner/iter_5 --spec ...

Every SPEC, the shipped policy (``learned``), the bounded plan search and
best-passive run on the 100 ``validation`` entries, on the 80 train-class
corner entries of ``benchmarks/results/bare_settings/train_corners.yaml``
and on the 80 validation-class ones of ``validation_corners.yaml`` beside it
(no held-out entry anywhere; the train-class corners share their phase
class with the corner pool, so a pool policy's gain there may be partly
in-sample: the validation-class corners are the check). Per suite: mean return, the paired difference to best-passive and to
``learned`` with 95 % bootstrap intervals, the worst entry against
best-passive, the p95 / largest peak contact force; on the corners also the
mean gain over best-passive in each large-swing corner (speed 1 or 7 m/s x
the empty or full carrier; the small-swing corners gain 0 under every
policy). Printed and written to ``--out`` (comparison.json and .md).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from load_knowledge import versus_reference  # noqa: E402  (the same folder)
from terminal_entry.envs.physics.run import atomic_write_text  # noqa: E402
from terminal_entry.envs.scenarios import distribution  # noqa: E402
from terminal_entry.training import evaluate as E  # noqa: E402
from terminal_entry.training.stats import paired_difference_ci  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CORNERS = "benchmarks/results/bare_settings/train_corners.yaml"
VALIDATION_CORNERS = "benchmarks/results/bare_settings/validation_corners.yaml"
SUITES = (("validation", "validation"), ("train_corners", CORNERS), ("validation_corners", VALIDATION_CORNERS))
SEARCH = "plans:models/plan_values/TerminalEntry-v0_1/best,search=16,coarse=2,etd=1,delay=2,budget=1200"
BASE = "learned"
MASS = "vehicle.bodies.1.masses.0.mass"


def corner_groups(rows, gain) -> dict:
    """Mean gain over best-passive per large-swing corner ('7 m/s, 1200 kg': mean, entries)."""
    speed, mass, amp = (E.column(rows, k) for k in ("speed", MASS, "swing.amplitude"))
    out = {}
    for v in (1.0, 7.0):
        for m in distribution("envelope").carrier_range(400.0):
            sel = (speed == v) & (mass == m) & (amp > 0.05)
            if sel.any():
                out[f"{v:g} m/s, {m:g} kg"] = [float(gain[sel].mean()), int(sel.sum())]
    return out


def compare(specs, workers: int, episodes: int | None = None) -> dict:
    out = {}
    with E.Evaluator(workers) as ev:                 # one pool of workers for every run
        for suite, where in SUITES:
            entries = E.suite_entries(where if where == "validation" else str(ROOT / where), episodes)
            bp = ev.run("best-passive", entries, seed=0)
            ref = E.column(bp, "return")
            res = {s: ev.run(s, entries, seed=0) for s in specs}
            base = E.column(res[BASE], "return")
            rows = {}
            for s, r in res.items():
                ret, peak = E.column(r, "return"), E.column(r, "peak_contact_force")
                row = versus_reference(ret, peak, ref)
                row["vs_learned"] = None if s == BASE else list(paired_difference_ci(ret, base))
                if suite.endswith("corners"):
                    row["corners"] = corner_groups(r, ret - ref)
                rows[s] = row
            out[suite] = {"entries": len(ref),
                          "best_passive_p95_kN": float(np.percentile(E.column(bp, "peak_contact_force"), 95) / 1e3),
                          "rows": rows}
    return out


def markdown(result: dict) -> str:
    lines = []
    for suite, r in result.items():
        name = dict(SUITES)[suite]
        lines += [f"## {name} ({r['entries']} entries; best-passive's p95 {r['best_passive_p95_kN']:.1f} kN)", "",
                  "| spec | mean return | vs best-passive | vs learned | worst vs best-passive | p95 / max peak [kN] |"
                  + (" large-swing corners: mean gain (entries) |" if suite.endswith("corners") else ""),
                  "|---|---:|---:|---:|---:|---:|" + ("---|" if suite.endswith("corners") else "")]
        for s, x in r["rows"].items():
            d = x["vs_best_passive"]
            v = "" if x["vs_learned"] is None else "{:+.4f} [{:+.4f}, {:+.4f}]".format(*x["vs_learned"])
            line = (f"| `{s}` | {x['mean_return']:.4f} | {d[0]:+.4f} [{d[1]:+.4f}, {d[2]:+.4f}] | {v} | "
                    f"{x['worst_vs_best_passive']:+.3f} | {x['p95_peak_kN']:.1f} / {x['max_peak_kN']:.1f} |")
            if suite.endswith("corners"):
                line += " " + "; ".join(f"{k}: {g:+.4f} ({n})" for k, (g, n) in x["corners"].items()) + " |"
            lines.append(line)
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spec", action="append", default=[], help="a controller spec to compare (repeatable)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--episodes", type=int, default=None, help="the first N entries of each suite (default all)")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "corner_iteration")
    a = ap.parse_args(argv)
    specs = list(dict.fromkeys([BASE, *a.spec, SEARCH]))         # each once, learned first
    result = compare(specs, a.workers, a.episodes)
    a.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(a.out / "comparison.json", json.dumps(result, indent=2) + "\n")
    text = markdown(result)
    atomic_write_text(a.out / "comparison.md", "# Plan-value policies on validation and corner entries\n\n"
                      "`python benchmarks/corner_iteration.py" + "".join(f" --spec {s}" for s in a.spec) + "`\n\n"
                      + text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
