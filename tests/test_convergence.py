"""The compliant integrator converges over the whole damper range (the small
version of benchmarks/convergence.py, which runs 20 train entries): at the
default numerics against the same code with every step bound and the event
tolerance divided by 16, peak contact force within 0.5 %, max |phi_T| within
1 %, final vehicle energy within 0.5 %, and the energy ledger closing to
1e-4 of the initial vehicle energy, on train entries and the four parameter
sets, at constant dampers from 500 to 80 000 N s/m and under random commands
through the actuator lag."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import convergence  # noqa: E402
sys.path.pop(0)


@pytest.fixture(scope="module")
def result():
    return convergence.compare(n_train=2, n_random=1)


@pytest.mark.parametrize("figure", sorted(convergence.BOUNDS))
def test_within_bound(result, figure):
    w = result["worst"][figure]
    assert w[figure] <= convergence.BOUNDS[figure], (figure, w)


def test_covers_the_damper_range_and_every_set(result):
    rows = result["rows"]
    programs = {r["program"] for r in rows}
    assert {"d=1125", "d=180000", "random[0]"} <= programs
    assert {"reference", "chair", "gondola", "gondola_double"} <= {r["entry"] for r in rows}


def test_finer_run_is_finer(result):
    """The reference solution really is a finer integration."""
    for r in result["rows"]:
        assert r["steps_fine"] >= 8 * r["steps"], r


def test_stiff_damper_vector_v4():
    """v4 (v1 with the damper at 80 kN s/m, the top of the range): within
    0.5 % on the peak and 1 % on max |phi_T| of the independent
    implementation at the default numerics (test_vectors.py checks it row by
    row too)."""
    import numpy as np
    from conftest import VECTORS_DIR, vector_scenario
    from terminal_entry.envs.physics.run import simulate
    name = "v4_articulated_400kg_3ms_d80k"
    ref = np.genfromtxt(VECTORS_DIR / f"{name}.csv", delimiter=",", names=True)
    res = simulate(vector_scenario(name))
    assert abs(res.columns["F_N"].max() / ref["F_N"].max() - 1.0) < 5e-3
    assert abs(np.abs(res.columns["phi_T"]).max() / np.abs(ref["phi_T"]).max() - 1.0) < 1e-2
