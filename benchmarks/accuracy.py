"""Accuracy figures of the simulator against the shared test vectors
(../shared/vectors, else tests/vectors) and its energy ledger:

    python benchmarks/accuracy.py

Per vector: relative error of the peak F_N over the output rows and of
max |phi_T| and max phi_1 against the independent implementation's CSV; the
largest energy-ledger residual over the run as a fraction of the initial
vehicle energy, in compliant mode (the default step) and in rigid mode.
tests/test_vectors.py and the ledger tests assert bounds on the same figures.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from conftest import VECTOR_NAMES, VECTORS_DIR, vector_scenario  # noqa: E402

from terminal_entry.envs.physics.run import simulate  # noqa: E402


def main() -> int:
    print(f"vectors: {VECTORS_DIR}")
    print(f"{'vector':<32} {'peak F_N':>9} {'max|phi_T|':>11} {'max phi_1':>10} "
          f"{'ledger compliant':>17} {'ledger rigid':>13}")
    worst = np.zeros(5)
    for name in VECTOR_NAMES:
        ref = np.genfromtxt(VECTORS_DIR / f"{name}.csv", delimiter=",", names=True)
        res = simulate(vector_scenario(name))
        rig = simulate(vector_scenario(name, {"contact.model": "rigid"}))
        c = res.columns
        errs = [abs(c["F_N"].max() / ref["F_N"].max() - 1),
                abs(np.abs(c["phi_T"]).max() / np.abs(ref["phi_T"]).max() - 1),
                abs(c["phi_1"].max() / ref["phi_1"].max() - 1)]
        ledger = [r.summary["max_balance_residual"] / r.columns["E_vehicle"][0] for r in (res, rig)]
        row = errs + ledger
        worst = np.maximum(worst, row)
        print(f"{name:<32} {row[0]:9.1e} {row[1]:11.1e} {row[2]:10.1e} {row[3]:17.1e} {row[4]:13.1e}")
    print(f"{'worst':<32} {worst[0]:9.1e} {worst[1]:11.1e} {worst[2]:10.1e} {worst[3]:17.1e} {worst[4]:13.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
