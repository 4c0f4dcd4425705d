"""Issue 12's criteria for the chosen policy, from benchmark runs' episodes.

Reads the per-episode CSVs a benchmark wrote (``DIR/episodes/<label>.csv``:
every controller on the same entries) for each suite given, and checks, for
``--policy`` (default ``learned``: the policy ``models/learned.json`` names):

1. a paired 95 % interval above 0 against ``best-passive``, against
   ``scheduled-passive`` and against the best classical law (of skyhook,
   balance, force-limit and asymmetric-passive the one with the highest mean
   return on that suite: the hardest of them to beat there);
2. at least 50 % of the oracle's headroom, ``sum(R - R_bp) / sum(R_oracle -
   R_bp)``, with its paired bootstrap interval;
3. in no group (line-speed thirds x carrier-mass halves x amplitude halves of
   the suite's range, ``training.groups``) a paired interval entirely below 0
   against best-passive, and in every group a 95th-percentile peak contact
   force no higher than best-passive's;

and reports the 95th-percentile and worst peak contact force and the worst
entry against best-passive beside them (a controller that lowers the mean
while raising the worst loads is not better). ``mpc`` and
``scheduled-passive`` are reported the same way for comparison.

    python benchmarks/envelope_verdict.py --suite test=benchmarks/results \
        --suite envelope=benchmarks/results/envelope --out benchmarks/results/verdict

Writes ``verdict.md`` and ``verdict.json``; exit status 0 whether or not the
criteria hold (the verdict is the report), 2 on a missing file or on
episodes of different entries. ``--suite NAME=ADDED:RUN`` judges a
controller evaluated after the run (its episodes in ``ADDED/episodes/``)
beside the run's (``benchmarks/held_out_addition.sh``).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from terminal_entry.envs.physics.run import atomic_write_text  # noqa: E402
from terminal_entry.training import groups as G  # noqa: E402
from terminal_entry.training.evaluate import column, read_episodes_csv, slug  # noqa: E402
from terminal_entry.training.stats import paired_difference_ci  # noqa: E402

from strong_baselines import headroom_ci  # noqa: E402

LAWS = ("skyhook", "balance", "force-limit", "asymmetric-passive")
REFERENCE, SCHEDULED, ORACLE = "best-passive", "scheduled-passive", "oracle"
HEADROOM_TARGET = 0.5


def read_episodes(folders, label: str) -> list[dict]:
    """``label``'s episodes from the first of ``folders`` (a folder or several,
    searched in order) that has ``episodes/<label>.csv``."""
    folders = [Path(folders)] if isinstance(folders, (str, Path)) else [Path(f) for f in folders]
    for folder in folders:
        path = folder / "episodes" / f"{slug(label)}.csv"
        if path.is_file():
            return sorted(read_episodes_csv(path), key=lambda r: r["suite_index"])
    raise FileNotFoundError(f"{folders[0] / 'episodes' / (slug(label) + '.csv')}: no episodes of {label!r} "
                            "(run the benchmark first)")


def benchmark_errors(folders) -> dict:
    """label -> why the benchmark could not run it (its ``benchmark.json``
    error), from the first of ``folders`` that lists the label."""
    out = {}
    for folder in reversed([Path(f) for f in folders]):     # the first folder's entry wins
        path = folder / "benchmark.json"
        if path.is_file():
            out.update({c.get("label"): c.get("error") for c in json.loads(path.read_text()).get("controllers", [])})
    return out


def _groups(rows: dict, label: str) -> list[dict]:
    """``label``'s groups against best-passive (``training.groups.versus_reference``)."""
    return G.versus_reference(rows[label], rows[REFERENCE], label, REFERENCE)


ENTRY_COLUMNS = ("suite_index", "seed", "speed", "carrier_mass", "swing.amplitude", "swing.phase")


def _entry_of(row) -> tuple:
    """What identifies an episode's entry (so episodes evaluated apart pair up)."""
    return tuple(row.get(k) for k in ENTRY_COLUMNS)


def judge(rows: dict, label: str) -> dict:
    """The criteria for controller ``label`` on one suite (``rows``: label -> episodes)."""
    ref = rows[REFERENCE]
    idx = [_entry_of(r) for r in ref]
    for lab, rs in rows.items():
        if [_entry_of(r) for r in rs] != idx:
            raise ValueError(f"{lab}: not the same entries as {REFERENCE}")
    r = column(rows[label], "return")
    r_bp = column(ref, "return")
    peak, peak_bp = column(rows[label], "peak_contact_force"), column(ref, "peak_contact_force")
    best_law = max(LAWS, key=lambda k: column(rows[k], "return").mean())
    against = {}
    for other in (REFERENCE, SCHEDULED, best_law):
        d, lo, hi = paired_difference_ci(r, column(rows[other], "return"))
        against[other] = {"diff": d, "ci_low": lo, "ci_high": hi, "above_0": bool(lo > 0)}
    share = headroom_ci(r, r_bp, column(rows[ORACLE], "return"))
    groups = _groups(rows, label)
    worst = int(np.argmin(r - r_bp))
    out = {"controller": label, "entries": len(r), "mean_return": float(r.mean()),
           "best_passive_mean_return": float(r_bp.mean()), "best_classical_law": best_law, "against": against,
           "headroom_share": {"share": share[0], "ci_low": share[1], "ci_high": share[2]},
           "peak_p95": float(np.percentile(peak, 95)), "peak_p95_bp": float(np.percentile(peak_bp, 95)),
           "peak_max": float(peak.max()), "peak_max_bp": float(peak_bp.max()),
           "worst_entry": {"suite_index": int(rows[label][worst]["suite_index"]), "diff": float((r - r_bp)[worst])},
           "groups": groups}
    out["criteria"] = {
        "interval_above_0_vs_best_passive": against[REFERENCE]["above_0"],
        "interval_above_0_vs_scheduled_passive": against[SCHEDULED]["above_0"],
        "interval_above_0_vs_best_classical_law": against[best_law]["above_0"],
        "headroom_at_least_50pct": bool(share[0] >= HEADROOM_TARGET),
        "no_group_interval_below_0": all(x["not_below_0"] for x in groups),
        "every_group_p95_peak_not_higher": all(x["peak_ok"] for x in groups),
    }
    out["all_met"] = all(out["criteria"].values())
    return out


def paired(rows: dict, label: str, other: str) -> dict:
    """``label``'s paired difference in return to ``other`` on one suite
    (``rows`` already checked to be the same entries), and on how many
    entries the two returns agree to 1e-9 (the same actions, up to float rounding in the plans' rollouts)."""
    r, o = column(rows[label], "return"), column(rows[other], "return")
    d, lo, hi = paired_difference_ci(r, o)
    same = int(np.sum(np.abs(r - o) <= 1e-9))
    return {"diff": d, "ci_low": lo, "ci_high": hi, "equal_entries": same, "entries": len(r)}


def _f(v, fmt="{:+.4f}"):
    return "n/a" if v is None or not math.isfinite(v) else fmt.format(v)


def markdown(rep: dict) -> str:
    lines = ["# Issue 12's criteria on the held-out suites", "",
             f"`{rep['command']}`. Policy: `{rep['policy']}`"
             + (f" (`models/learned.json`: `{rep['learned_model']}`)" if rep.get("learned_model") else "") + ".",
             "Paired bootstrap 95 % intervals over the suite's entries (`training/stats.py`).", ""]
    for suite, res in rep["suites"].items():
        lines += [f"## `{suite}` ({next(iter(res.values()))['entries']} entries)", "",
                  "| controller | vs best-passive | vs scheduled-passive | vs best law | headroom [95 % CI] | "
                  "p95 / max peak F [kN] (best-passive) | worst entry vs best-passive | groups below 0 | "
                  "groups with a higher p95 peak | all criteria |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
        for lab, j in res.items():
            a, h = j["against"], j["headroom_share"]
            law = j["best_classical_law"]
            cells = [f"{_f(a[k]['diff'])} [{_f(a[k]['ci_low'])}, {_f(a[k]['ci_high'])}]"
                     if k in a else "" for k in (REFERENCE, SCHEDULED, law)]
            if lab == SCHEDULED:
                cells[1] = "n/a"
            lines.append(
                f"| {lab} | {cells[0]} | {cells[1]} | {cells[2]} ({law}) | {_f(100 * h['share'], '{:.0f}')} % "
                f"[{_f(100 * h['ci_low'], '{:.0f}')}, {_f(100 * h['ci_high'], '{:.0f}')}] | "
                f"{j['peak_p95'] / 1e3:.1f} / {j['peak_max'] / 1e3:.1f} ({j['peak_p95_bp'] / 1e3:.1f} / "
                f"{j['peak_max_bp'] / 1e3:.1f}) | {j['worst_entry']['diff']:+.4f} | "
                f"{sum(not g['not_below_0'] for g in j['groups'])} of {len(j['groups'])} | "
                f"{sum(not g['peak_ok'] for g in j['groups'])} of {len(j['groups'])} | "
                f"{'met' if j['all_met'] else 'not met'} |")
        for lab, why in rep.get("not_judged", {}).get(suite, {}).items():
            lines += ["", f"Not judged: `{lab}`, which the benchmark could not run ({why})."]
        j = res[rep["policy"]]
        lines += ["", f"`{rep['policy']}` criterion by criterion: "
                  + "; ".join(f"{k.replace('_', ' ')}: {'yes' if v else 'no'}" for k, v in j["criteria"].items())
                  + ".", "", f"`{rep['policy']}` by group against best-passive:", "",
                  "| speed | carrier mass | amplitude | entries | diff. [95 % CI] | p95 peak F [kN] (best-passive) |",
                  "|---|---|---|---:|---:|---:|"]
        for g in j["groups"]:
            lines.append(f"| {g['speed_range']} | {g['mass_range']} | {g['amplitude_range']} | {g['entries']} | "
                         f"{_f(g['diff'])} [{_f(g['ci_low'])}, {_f(g['ci_high'])}] | {g['peak_p95'] / 1e3:.1f} "
                         f"({g['peak_p95_bp'] / 1e3:.1f}) |")
        for other, x in rep.get("paired", {}).get(suite, {}).items():
            lines += ["", f"`{rep['policy']}` against `{other}`, paired: {_f(x['diff'])} [{_f(x['ci_low'])}, "
                      f"{_f(x['ci_high'])}] (the same return, to 1e-9, on {x['equal_entries']} of {x['entries']} entries)."]
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", action="append", required=True, metavar="NAME=DIR[:DIR...]",
                    help="a benchmark output folder and the suite it ran (repeatable); more folders joined by ':' "
                         "are searched in order for each controller's episodes (a controller evaluated "
                         "after the benchmark, on the same entries)")
    ap.add_argument("--policy", default="learned")
    ap.add_argument("--compare", default="shield:learned,mpc,scheduled-passive", help="also judged (comma-separated labels)")
    ap.add_argument("--paired", action="append", default=[], metavar="LABEL",
                    help="also the policy's paired difference to this controller's episodes (repeatable; one "
                         "label each, so its settings may hold commas: mpc:mass=auto,loads=auto)")
    ap.add_argument("--out", default="benchmarks/results/verdict")
    a = ap.parse_args(argv)
    labels = [a.policy] + [x for x in a.compare.split(",") if x and x != a.policy]
    rep = {"command": "python benchmarks/envelope_verdict.py " + " ".join(argv if argv is not None else sys.argv[1:]),
           "policy": a.policy, "suites": {}}
    learned = Path(__file__).resolve().parents[1] / "models" / "learned.json"
    if a.policy == "learned" and learned.is_file():
        rep["learned_model"] = json.loads(learned.read_text())["model"]
    for item in a.suite:
        name, sep, folder = item.partition("=")
        if not sep:
            print(f"--suite: expected NAME=DIR, got {item!r}", file=sys.stderr)
            return 2
        folders = folder.split(":")
        # a compared controller the benchmark could not run is named with its reason, not judged
        errors = benchmark_errors(folders)
        gone = {lab: errors[lab] for lab in labels[1:] if lab not in a.paired and errors.get(lab)}
        if gone:
            rep.setdefault("not_judged", {})[name] = gone
        try:
            rows = {lab: read_episodes(folders, lab)
                    for lab in {*labels, *a.paired, REFERENCE, SCHEDULED, ORACLE, *LAWS} - set(gone)}
        except FileNotFoundError as e:
            print(f"--suite {name}: {e}", file=sys.stderr)
            return 2
        try:
            rep["suites"][name] = {lab: judge(rows, lab) for lab in labels if lab not in gone}
            if a.paired:
                rep.setdefault("paired", {})[name] = {other: paired(rows, a.policy, other) for other in a.paired}
        except ValueError as e:                    # episodes of other entries
            print(f"--suite {name}: {e}", file=sys.stderr)
            return 2
    out = Path(a.out)
    atomic_write_text(out / "verdict.json", json.dumps(rep, indent=1) + "\n")
    text = markdown(rep)
    atomic_write_text(out / "verdict.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
