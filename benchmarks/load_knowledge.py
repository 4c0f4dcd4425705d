"""What knowing the carrier's load is worth to ``mpc`` (issue 12's diagnosis).

``mpc`` observes the vehicle's state and the line speed but not the carrier
mass: its model carries the middle of the load range and its load check
demands a plan pass under the empty and the full carrier too. This runs, on
the same entries, beside ``best-passive``:

* ``mpc`` as shipped (the nominal load, checked across the range);
* ``mpc:mass=auto`` (its online load estimate from one-step prediction
  errors, checked across the range);
* ``mpc`` told each entry's true carrier mass (``mass=M``, its inertia
  scaled with it as the distribution scales it) and checked under that
  load alone (``carrier=M-0.5/M+0.5``): not a causal controller, the bound
  on what a perfect load estimate could give this planner;

and prints each one's paired difference to ``best-passive`` [95 % CI], its
worst entry, its 95th-percentile and largest peak contact force, and the
known-load variant against the shipped one (paired). Entries run one per
task over ``--workers`` processes (the known-load spec differs per entry).

    python benchmarks/load_knowledge.py --suite validation --workers 2 --out runs/load_knowledge

Writes ``load_knowledge.json`` and each variant's ``episodes/<label>.csv``.
Run it on ``validation`` (or a suite file): a diagnosis must not look at
the held-out suites.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from terminal_entry.envs.scenarios import held_out, is_suite  # noqa: E402
from terminal_entry.training import evaluate as E  # noqa: E402
from terminal_entry.training.stats import paired_difference_ci  # noqa: E402

KNOWN = "mpc, load known"
LABELS = ("best-passive", "mpc", "mpc:mass=auto", KNOWN)


def with_settings(spec: str, settings: str) -> str:
    """``spec`` (``mpc`` or ``mpc:...``) with ``settings`` added (later keys win)."""
    return f"{spec},{settings}" if ":" in spec else f"{spec}:{settings}"


def known_spec(spec: str, mass: float) -> str:
    """``spec`` told the carrier ``mass`` [kg] and checked under it alone."""
    return with_settings(spec, f"mass={mass!r},carrier={mass - 0.5!r}/{mass + 0.5!r}")


def _one(spec, index, entry):
    return E.run_block(spec, {}, [index], [entry], [E.episode_seed(0, index)])[0]


def run_variant(pool, spec, entries, masses=None):
    """Per-entry rows of ``spec`` (with ``masses``: told each entry's mass, :func:`known_spec`)."""
    futures = [pool.submit(_one, spec if masses is None else known_spec(spec, masses[i]), i, e)
               for i, e in enumerate(entries)]
    return [f.result() for f in futures]


def refuse_held_out(ap, suite: str, what: str = "a diagnosis") -> None:
    """Exit 2 through ``ap`` if ``suite`` names a held-out suite: these
    benchmarks run on validation or a suite file, never on test or the grid."""
    if not E.is_suite_file(suite) and is_suite(suite) and held_out(suite):
        ap.error(f"--suite {suite}: {what} runs on validation or a suite file, not on a held-out suite")


def versus_reference(ret, peak, ref) -> dict:
    """One controller's returns ``ret`` and peak contact forces ``peak`` [N]
    against best-passive's returns ``ref`` on the same entries: its mean, the
    paired difference [95 % CI], its worst entry and its p95 / largest peak [kN]."""
    m, lo, hi = paired_difference_ci(ret, ref)
    return {"mean_return": float(ret.mean()), "vs_best_passive": [m, lo, hi],
            "worst_vs_best_passive": float((ret - ref).min()),
            "p95_peak_kN": float(np.percentile(peak, 95) / 1e3), "max_peak_kN": float(peak.max() / 1e3)}


def report(rows: dict) -> dict:
    ref = E.column(rows["best-passive"], "return")
    out = {label: versus_reference(E.column(r, "return"), E.column(r, "peak_contact_force"), ref)
           for label, r in rows.items()}
    k, s = E.column(rows[KNOWN], "return"), E.column(rows["mpc"], "return")
    out["known_vs_mpc"] = list(paired_difference_ci(k, s))
    a = E.column(rows["mpc:mass=auto"], "return")
    out["auto_vs_mpc"] = list(paired_difference_ci(a, s))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--suite", default="validation")
    ap.add_argument("--episodes", type=int, default=None)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--mpc", default="mpc", help="the mpc spec the variants start from (default: mpc, its defaults)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    refuse_held_out(ap, a.suite)
    out = Path(a.out)
    (out / "episodes").mkdir(parents=True, exist_ok=True)
    entries = E.suite_entries(a.suite, a.episodes)
    rows = {}
    with ProcessPoolExecutor(a.workers) as pool:
        rows["best-passive"] = run_variant(pool, "best-passive", entries)
        rows["mpc"] = run_variant(pool, a.mpc, entries)
        rows["mpc:mass=auto"] = run_variant(pool, with_settings(a.mpc, "mass=auto"), entries)
        rows[KNOWN] = run_variant(pool, a.mpc, entries, [r["carrier_mass"] for r in rows["best-passive"]])
    for label, r in rows.items():
        (out / "episodes" / f"{E.slug(label)}.csv").write_text(E.episodes_csv(r))
    rep = {"suite": a.suite, "episodes": len(entries), "mpc": a.mpc, **report(rows)}
    (out / "load_knowledge.json").write_text(json.dumps(rep, indent=2) + "\n")
    print(f"{a.suite}, {len(entries)} entries, {a.mpc}; difference to best-passive [95 % CI], worst entry, p95 / max peak")
    for label in LABELS:
        v = rep[label]
        m, lo, hi = v["vs_best_passive"]
        print(f"  {label:>16}: {m:+.4f} [{lo:+.4f}, {hi:+.4f}]  worst {v['worst_vs_best_passive']:+.4f}  "
              f"{v['p95_peak_kN']:.1f} / {v['max_peak_kN']:.1f} kN")
    for key, name in (("known_vs_mpc", "load known - mpc"), ("auto_vs_mpc", "mass=auto - mpc")):
        m, lo, hi = rep[key]
        print(f"  {name}: {m:+.4f} [{lo:+.4f}, {hi:+.4f}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
