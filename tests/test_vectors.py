"""The test vectors (tests/vectors): each scenario reproduces its CSV,
computed by an independent tight-tolerance implementation of the model.

Contract (vectors/README.md): peak F_N within 2 %, its time within 20 ms,
max |phi_T| and max phi_1 within 2 %. We match far tighter, so each figure
also has a regression bound a little above what we measure (in brackets):
  peak F_N over output rows vs theirs            5e-4  (<= 8e-5)
  max |phi_T|, max phi_1                        1e-3  (<= 3e-4)
  time of the row peak                          one output step (0)
  every column, row by row, / its largest |value|  2e-3  (<= 8e-4)
Our summary peak is taken over every integration step (docs/model.md),
theirs over 2 ms rows, so only the contract bound applies to it.
"""
from __future__ import annotations

import numpy as np
import pytest

from terminal_entry.envs.physics.run import simulate

from conftest import VECTOR_NAMES, VECTORS_DIR, vector_scenario

CONTRACT = 0.02
PEAK_REG = 5e-4
ANGLE_REG = 1e-3
ROW_REG = 2e-3
# columns compared row by row (d is constant; balance_residual is each
# implementation's own numerical error)
SKIP = {"d", "balance_residual"}


@pytest.fixture(scope="module", params=VECTOR_NAMES)
def pair(request):
    name = request.param
    ref = np.genfromtxt(VECTORS_DIR / f"{name}.csv", delimiter=",", names=True)
    res = simulate(vector_scenario(name))
    return name, ref, res


def test_rows_align(pair):
    _, ref, res = pair
    assert len(res) == len(ref)
    np.testing.assert_allclose(res.columns["t"], ref["t"], rtol=0, atol=1e-12)


def test_peak_contact_force(pair):
    name, ref, res = pair
    ref_peak = ref["F_N"].max()
    assert ref_peak > 0.0
    peak = res.summary["peak_contact_force"]
    assert abs(peak / ref_peak - 1.0) < CONTRACT, (name, peak, ref_peak)
    row_peak = res.columns["F_N"].max()
    assert peak >= row_peak
    assert abs(row_peak / ref_peak - 1.0) < PEAK_REG, (name, row_peak, ref_peak)


def test_time_of_peak(pair):
    name, ref, res = pair
    t_ref = ref["t"][np.argmax(ref["F_N"])]
    assert abs(res.summary["time_of_peak"] - t_ref) < 0.020, name
    dt = res.scenario.data["output"]["dt"]
    t_row = res.columns["t"][np.argmax(res.columns["F_N"])]
    assert abs(t_row - t_ref) <= dt + 1e-9, name


def test_trumpet_deflection_and_twist(pair):
    name, ref, res = pair
    c = res.columns
    for ours, theirs, what in ((np.abs(c["phi_T"]).max(), np.abs(ref["phi_T"]).max(), "max |phi_T|"),
                               (res.summary["max_trumpet_angle"], np.abs(ref["phi_T"]).max(), "summary max |phi_T|"),
                               (c["phi_1"].max(), ref["phi_1"].max(), "max phi_1")):
        err = abs(ours / theirs - 1.0)
        assert err < CONTRACT, (name, what, ours, theirs)
        assert err < ANGLE_REG, (name, what, ours, theirs, err)


def test_trajectory_row_by_row(pair):
    name, ref, res = pair
    worst = {}
    for col in ref.dtype.names:
        if col in SKIP or col not in res.columns or np.all(np.isnan(ref[col])):
            continue
        theirs = ref[col]
        ours = res.columns[col]
        scale = np.abs(theirs).max()
        dev = np.abs(ours - theirs).max()
        if scale == 0.0:           # e.g. a wall never touched: exactly 0 here too
            assert dev == 0.0, (name, col, dev)
            continue
        worst[col] = dev / scale
    bad = {k: v for k, v in worst.items() if v >= ROW_REG}
    assert not bad, (name, bad)
    # every output column (docs/model.md) that the hanger has was compared
    nb = res.scenario.nbodies
    expected = {"phi_1", "dphi_1", "phi_T", "dphi_T", "F_N", "F_x", "F_y", "E_vehicle",
                "E_trumpet", "E_contact", "W_damper", "W_contact", "W_rope"}
    expected |= {f"{v}_{i}" for i in range(2, nb + 1) for v in ("phi", "dphi")}
    assert expected <= set(worst) | {"W_joints"}
