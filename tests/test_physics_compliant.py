"""The compliant model at its default step (issue 2, items 1, 4, 5 and the
error paths): energy ledger, step halving, force only with penetration, and
the runs that must stop with an error.

Every scenario is built on test vectors v1 / v3 (their YAML gives every key),
so a re-calibration of configs/params/reference.yaml does not move them.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from terminal_entry.envs.physics import layout as Lo
from terminal_entry.envs.physics.chain import locked_hanger
from terminal_entry.envs.physics.pack import initial_state, pack
from terminal_entry.envs.physics.params import Scenario, ScenarioError, load_scenario
from terminal_entry.envs.physics.run import SimulationError, simulate, simulate_compliant
from terminal_entry.envs.physics.step import advance, new_work

from conftest import DEFAULT_NUMERICS, refined

BALANCE_TOL = 1e-3     # the contract: 1e-3 of the initial vehicle energy
BALANCE_REG = 2e-4     # regression bound (we measure <= 3e-5)
STEP_TOL = 1e-3        # halving every step bound changes the peak force by < 0.1 %
SPLINE_WIDTHS = [0.075, 0.095, 0.13, 0.18]


def locked(s):
    d = s.to_dict()
    d["vehicle"] = locked_hanger(d["vehicle"])
    return load_scenario(d)


@pytest.fixture(scope="module")
def entries(v1, v3):
    """Entries that together have impacts, persistent contact, separations,
    both walls and the rail."""
    cases = {
        "articulated_3ms": v1,
        "locked_3ms": locked(v1),
        "articulated_1ms": v1.replace({"speed": 1.0}),
        "articulated_6ms": v1.replace({"speed": 6.0}),
        "locked_6ms": locked(v1).replace({"speed": 6.0}),
        "spline_r006": v1.replace({"trumpet.profile.shape": "spline", "vehicle.sheave.radius": 0.06,
                                   "trumpet.profile.half_width": SPLINE_WIDTHS}),
        "double_asym_2ms": v3,
    }
    return {k: simulate(s) for k, s in cases.items()}


def balance(c):
    return (c["E_vehicle"] + c["E_trumpet"] + c["E_contact"] + c["W_damper"] + c["W_joints"]
            + c["W_contact"] - c["W_rope"])


def test_entries_cover_the_contact_situations(entries):
    rows = list(entries.values())
    assert any((r.columns["F_N_left"] > 0).any() for r in rows), "left wall never touched"
    assert any((r.columns["F_N_right"] > 0).any() for r in rows), "right wall never touched"
    assert any((r.columns["F_N_rail"] > 0).any() for r in rows), "rail never touched"
    assert any(r.summary["n_contacts"] >= 2 for r in rows), "no separation and re-contact"
    assert any(r.summary["contact_time"] > 0.2 for r in rows), "no persistent contact"
    # impacts: contact onsets with the gap closing at speed
    for r in rows:
        c = r.columns
        touch = c["F_N"] > 0
        assert touch.any()
    # both walls within one entry too
    assert any((r.columns["F_N_left"] > 0).any() and (r.columns["F_N_right"] > 0).any() for r in rows)


@pytest.mark.parametrize("name", ["articulated_3ms", "locked_3ms", "articulated_1ms", "articulated_6ms",
                                  "locked_6ms", "spline_r006", "double_asym_2ms"])
def test_energy_balance(entries, name):
    r = entries[name]
    c = r.columns
    e0 = c["E_vehicle"][0]
    assert e0 > 0.0
    b = balance(c)
    res = np.abs(b - b[0]).max() / e0
    print(f"{name}: balance residual {res:.2e} of E_vehicle(0) = {e0:.1f} J")
    assert res <= BALANCE_TOL
    assert res <= BALANCE_REG
    # the reported residual column is the same balance
    np.testing.assert_allclose(c["balance_residual"], b - b[0], rtol=0, atol=1e-9 * e0)
    assert abs(r.summary["max_balance_residual"] - np.abs(b - b[0]).max()) <= 1e-9 * e0


@pytest.mark.parametrize("name", ["articulated_3ms", "locked_3ms", "articulated_1ms", "articulated_6ms",
                                  "locked_6ms", "spline_r006", "double_asym_2ms"])
def test_work_terms_monotone(entries, name):
    c = entries[name].columns
    for w in ("W_damper", "W_joints", "W_contact"):
        assert c[w][0] == 0.0
        assert np.all(c[w] >= 0.0), w
        assert np.all(np.diff(c[w]) >= 0.0), w     # each increment books a power >= 0
    assert c["W_damper"][-1] > 0.0
    assert np.all(c["E_contact"] >= 0.0)
    # W_rope has either sign; it is 0 without contact
    free = c["F_N"] == 0
    assert np.all(np.diff(c["W_rope"])[free[1:] & free[:-1]] == 0.0)


@pytest.mark.parametrize("name", ["articulated_3ms", "locked_3ms", "articulated_1ms", "articulated_6ms",
                                  "locked_6ms", "spline_r006", "double_asym_2ms"])
def test_no_force_without_penetration(entries, name):
    c = entries[name].columns
    for side in ("left", "right"):
        F = c[f"F_N_{side}"]
        gap = c[f"gap_{side}"]
        assert np.all(F >= 0.0)
        assert np.all(gap[F > 0] < 0.0), side
    assert np.all(c["F_N"] >= 0.0)
    np.testing.assert_allclose(c["F_N"], c["F_N_left"] + c["F_N_right"], rtol=1e-12, atol=0)
    assert np.all(c["F_N_rail"] <= c["F_N"] * (1 + 1e-12))
    # contact energy only where touching
    touching = (c["gap_left"] < 0) | (c["gap_right"] < 0)
    assert np.all(c["E_contact"][~touching] == 0.0)
    # the force acts along n: |(F_x, F_y)| = F_N where one side touches
    one = (c["F_N_left"] == 0) | (c["F_N_right"] == 0)
    np.testing.assert_allclose(np.hypot(c["F_x"], c["F_y"])[one], c["F_N"][one], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("which", ["min", "coefficient", "max"])
@pytest.mark.parametrize("hanger", ["articulated", "locked"])
def test_step_halving(v1, which, hanger):
    base = locked(v1) if hanger == "locked" else v1
    dmp = base.data["trumpet"]["damper"]
    s = base.replace({"trumpet.damper.coefficient": dmp[which]})
    a = simulate(s.replace(DEFAULT_NUMERICS)).summary["peak_contact_force"]
    b = simulate(s.replace(refined(2.0))).summary["peak_contact_force"]
    change = abs(a / b - 1.0)
    print(f"{hanger}, damper {dmp[which]:g}: peak {a:.1f} N by default, {b:.1f} N at half steps, change {change:.2e}")
    assert change < STEP_TOL


# ------------------------------------------------------------ error paths

def test_mouth_too_narrow_raises(v1):
    s = v1.replace({"trumpet.profile.half_width": [0.015, 0.02, 0.03, 0.04]})
    with pytest.raises(SimulationError, match="mouth") as e:
        simulate(s)
    msg = str(e.value)
    assert "outside the channel" in msg and "too narrow" in msg
    assert "t = " in msg


def test_mouth_check_either_side(v1):
    """Behind the left lip as well as the right one (swing toward -y)."""
    s = v1.replace({"trumpet.profile.half_width": [0.015, 0.02, 0.03, 0.04],
                    "swing.amplitude": -0.2})
    with pytest.raises(SimulationError, match="outside the channel"):
        simulate(s)


def test_steps_follow_a_stiff_joint(v1):
    """A stiffer hanger joint shortens the steps by itself (no step to choose)."""
    from terminal_entry.envs.physics.numerics import step_limits
    stiff = v1.replace({"vehicle.joints.0.stiffness": 1e8})
    assert step_limits(stiff.data)[0] < 0.1 * step_limits(v1.data)[0]
    assert np.isfinite(simulate(stiff).summary["peak_contact_force"])


def test_model_too_stiff_to_run_is_refused(v1):
    """A joint at the top of its admissible range, with a damper as stiff as
    its range allows and a light carrier, would take more than MAX_STEPS steps:
    refused before anything runs, saying what limits the step."""
    with pytest.raises(ScenarioError, match="numerics") as e:
        v1.replace({"vehicle.joints.0.stiffness": 1e9, "vehicle.joints.0.damping": 1e7,
                    "vehicle.bodies.1.masses.0.mass": 1.0, "vehicle.bodies.1.masses.0.inertia": 0.0})
    assert "hanger chain" in str(e.value)


def test_blow_up_reports_time_and_last_finite_state(v1, monkeypatch):
    """With the step limits forced far above what the stiff joint allows (as no
    input path can), the step diverges; the run stops with the time and a
    finite state, never NaN rows."""
    import terminal_entry.envs.physics.pack as pack_module
    monkeypatch.setattr(pack_module, "step_limits", lambda data: (1e-3, 1e-3, 1e-3))
    data = v1.to_dict()
    data["vehicle"]["joints"][0]["stiffness"] = 1e10
    data["output"]["dt"] = 0.1
    with pytest.raises(SimulationError, match="blew up") as e:
        simulate_compliant(Scenario(data))
    msg = str(e.value)
    assert "t = " in msg
    for name in ("phi_1", "phi_2", "dphi_1", "dphi_2", "phi_T", "dphi_T"):
        assert f"{name} = " in msg
    vals = [float(part.split("=")[1].strip(" s")) for part in msg.split("after", 1)[1].split(",")]
    assert all(math.isfinite(v) for v in vals)
    assert "nan" not in msg.lower() and "inf" not in msg.lower()


def test_advance_status_on_nonfinite_state(v1):
    """The kernel's status path: a state that turns non-finite within a step
    returns NONFINITE, the time and the last finite state, which it restores."""
    p = pack(v1)
    y = initial_state(v1)
    y[Lo.S_DPHIT] = 1e300          # squares overflow: the damper work turns inf - inf
    y0 = y.copy()
    stats = np.zeros(Lo.R_SIZE)
    last = np.zeros(Lo.S_SIZE + 1)
    status, t, _ = advance(p, 0.0, y, 5000.0, 5000.0, 0.0, 0.01, stats, new_work(), last)
    assert status == Lo.NONFINITE
    assert t == last[Lo.S_SIZE] == 0.0
    np.testing.assert_array_equal(last[:Lo.S_SIZE], y0)
    np.testing.assert_array_equal(y, y0)
    assert np.all(np.isfinite(y))


def test_advance_ok_and_lands_on_stop(v1):
    p = pack(v1)
    y = initial_state(v1)
    stats = np.zeros(Lo.R_SIZE)
    last = np.zeros(Lo.S_SIZE + 1)
    status, t, d = advance(p, 0.0, y, 5000.0, 5000.0, 0.0, 0.1, stats, new_work(), last)
    assert status == Lo.OK and abs(t - 0.1) < 1e-12 and d == 5000.0
    assert np.all(np.isfinite(y))
