"""Convergence of the compliant integrator over the whole damper range.

Each entry (the first ``--train`` entries of the ``train`` suite, then the four
parameter sets as they are) is run under each damper program: constant
coefficients of 1125, 4950, 45 000 and 180 000 N s/m (the reference set's
range and passive setting at its 3.0 m lever; the passive coefficient
set to the same value, so the damper is constant from t = 0), and
``--random`` seeded random command sequences (piecewise constant over the
whole action range, held 1 to 20 control steps) through the environment's
actuator lag. Every run goes through the environment's own kernel
(``envs.core.row_step``, 10 ms control steps), once at the default numerics
and once with every step and the event tolerance divided by 16
(``numerics.step_scale``): the same code at a 16x finer step is the
converged solution.

Printed, and bounded (exit status 1 if a bound fails):
  * peak contact force, relative error            <= 0.5 %
  * max |phi_T|, relative error                    <= 1 %
  * final vehicle energy (E_vehicle + E_contact), relative error <= 0.5 %
  * energy-ledger residual at the default numerics, largest over the control
    steps, over the initial vehicle energy         <= 1e-4
with the worst case of each and the integrator's cost (steps per entry).

Usage: python benchmarks/convergence.py [--train 20] [--random 3] [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from terminal_entry.envs import core as C
from terminal_entry.envs import scenarios as S
from terminal_entry.envs.physics import layout as Lo
from terminal_entry.envs.physics.chain import vehicle_energy
from terminal_entry.envs.physics.contact import compliant_sample
from terminal_entry.envs.physics.ledger import balance
from terminal_entry.envs.physics.params import NUMERICS_DEFAULTS, load_scenario

DAMPERS = (1125.0, 4950.0, 45000.0, 180000.0)
REFINE = 16.0
BOUNDS = {"peak": 5e-3, "phi_T": 1e-2, "energy": 5e-3, "ledger": 1e-4}


def refined(factor: float) -> dict:
    """Overrides dividing every step the integrator takes and the event
    tolerance by ``factor`` (numerics.step_scale, numerics.event_tol)."""
    return {"numerics.step_scale": NUMERICS_DEFAULTS["step_scale"] / factor,
            "numerics.event_tol": NUMERICS_DEFAULTS["event_tol"] / factor}


def entries(n_train: int) -> list[tuple[str, object]]:
    """(label, Scenario): train-suite entries on the reference set, then the sets."""
    out = []
    for i, ov in enumerate(S.suite("train")[:n_train]):
        out.append((f"train[{i}]", S.build_scenario(ov)))
    for name in S.available_parameter_sets():
        out.append((name, load_scenario(name)))
    return out


def programs(n_random: int, seed: int = 0):
    """(label, constant damper or None, action function of the step index)."""
    out = [(f"d={d:g}", d, None) for d in DAMPERS]
    for k in range(n_random):
        rng = np.random.default_rng(seed + k)
        acts, hold = [], 0
        for _ in range(5000):      # longer than any entry (1 m/s: ~500 steps)
            if hold == 0:
                a, hold = float(rng.uniform(-1.0, 1.0)), int(rng.integers(1, 21))
            acts.append(a)
            hold -= 1
        out.append((f"random[{k}]", None, np.array(acts)))
    return out


def run(core: C.EnvCore, s, actions) -> dict:
    """One entry through the environment's kernel: summary figures, the largest
    ledger residual over the control steps, and the step count."""
    p, y0, aux = core.entry(s)
    row = np.zeros(C.ROW_SIZE)
    v = C.row_views(row)
    v["p"][:], v["y"][:], v["aux"][:] = p, y0, aux
    C.row_reset(row)
    y, stats = v["y"], v["stats"]
    cs = np.zeros(Lo.C_SIZE)
    compliant_sample(p, 0.0, y, cs)
    e0 = float(vehicle_energy(p, y) + cs[Lo.C_ECON])
    b0 = float(balance(p, y, cs[Lo.C_ECON]))
    worst, k = 0.0, 0
    while True:
        code = C.row_step(row, float(actions[k]))
        compliant_sample(p, v["ctl"][C.K_T], y, cs)
        worst = max(worst, abs(float(balance(p, y, cs[Lo.C_ECON])) - b0))
        k += 1
        if code != C.CODE_RUNNING:
            break
    if code != C.CODE_RAIL_END:
        raise RuntimeError(f"entry ended with {C.STATUS_NAMES[code]}")
    return {"peak": float(stats[Lo.R_PEAK]), "phi_T": float(stats[Lo.R_MAX_PHIT]),
            "energy": float(vehicle_energy(p, y) + cs[Lo.C_ECON]), "e0": e0,
            "ledger": worst / e0, "steps": int(stats[Lo.R_STEPS]), "events": int(stats[Lo.R_EVENTS])}


def compare(n_train: int, n_random: int, progress=None) -> dict:
    """Every (entry, program) at the default and the 16x finer numerics."""
    core = C.EnvCore(distribution=None)
    rows = []
    for label, s in entries(n_train):
        for plabel, d, acts in programs(n_random):
            sc = s if d is None else s.replace({"trumpet.damper.coefficient": d})
            if acts is None:
                p0 = core.entry(sc)[0]
                acts = np.full(5000, C.damper_to_action(d, p0[Lo.P_DMIN], p0[Lo.P_DMAX]))
            a = run(core, sc, acts)
            b = run(core, sc.replace(refined(REFINE)), acts)
            rows.append({"entry": label, "program": plabel,
                         "peak": abs(a["peak"] / b["peak"] - 1.0) if b["peak"] > 0 else abs(a["peak"]),
                         "phi_T": abs(a["phi_T"] / b["phi_T"] - 1.0) if b["phi_T"] > 0 else abs(a["phi_T"]),
                         "energy": abs(a["energy"] / b["energy"] - 1.0),
                         "ledger": a["ledger"], "steps": a["steps"], "steps_fine": b["steps"],
                         "events": a["events"]})
            if progress:
                progress(rows[-1])
    return {"rows": rows, "worst": {k: max(rows, key=lambda r: r[k]) for k in BOUNDS}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--train", type=int, default=20, help="train-suite entries (default 20)")
    ap.add_argument("--random", type=int, default=3, help="random command sequences (default 3)")
    ap.add_argument("--json", help="write every row and the worst cases here")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    res = compare(args.train, args.random)
    wall = time.perf_counter() - t0
    rows = res["rows"]
    print(f"{len(rows)} runs ({args.train} train entries + the parameter sets, {len(DAMPERS)} constant "
          f"dampers + {args.random} random programs), default numerics against x{REFINE:g} finer; {wall:.0f} s")
    ok = True
    for k, bound in BOUNDS.items():
        w = res["worst"][k]
        good = w[k] <= bound
        ok &= good
        print(f"  worst {k:7s} {w[k]:.2e}  (bound {bound:.0e}, {'ok' if good else 'FAILS'})  at {w['entry']}, {w['program']}")
    steps = np.array([r["steps"] for r in rows])
    print(f"  steps per entry at the default numerics: median {np.median(steps):.0f}, max {steps.max()}; "
          f"x{REFINE:g}: median {np.median([r['steps_fine'] for r in rows]):.0f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
