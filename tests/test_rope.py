"""The rope's lateral give (docs/model.md, sections 2 and 6): the grip's
displacement on a taut rope of stiffness T (1/a + 1/b). Its modes against the
closed form of a pendulum on a spring-held support, its rigid-rod limit, the
energy ledger with it, and its validation."""
from __future__ import annotations

import math

import numpy as np
import pytest

from terminal_entry.envs.physics import layout as Lo
from terminal_entry.envs.physics.chain import G, rope_modes, rope_stiffness
from terminal_entry.envs.physics.pack import initial_state, pack
from terminal_entry.envs.physics.params import ScenarioError, load_scenario
from terminal_entry.envs.physics.run import simulate
from terminal_entry.envs.physics.step import advance, new_work

M_GRIP, M_CAR, L = 200.0, 600.0, 4.0
ROPE = {"model": "compliant", "tension": 1.0e5, "support_before": 50.0, "support_after": 10.0,
        "damping_ratio": 0.0}
K_ROPE = 1.0e5 * (1 / 50.0 + 1 / 10.0)
TWO_MASSES = {
    "vehicle": {"hanger": "rigid", "joints": [],
                "bodies": [{"masses": [{"mass": M_GRIP, "distance": 0.0, "inertia": 0.0},
                                       {"mass": M_CAR, "distance": L, "inertia": 0.0}]}]},
    "rope": ROPE, "approach": 50.0, "speed": 3.0, "swing": {"amplitude": 1e-4, "phase": 0.0},
}
REALISTIC = {"rope.model": "compliant", "rope.tension": 2.0e5, "rope.support_before": 30.0,
             "rope.support_after": 5.0, "rope.damping_ratio": 0.05}


def closed_form_modes():
    """A point pendulum (m at L) hung from a grip of mass m_g held by a
    spring k: det(K - w^2 M) = 0 with M = [[m_g + m, m L], [m L, m L^2]],
    K = diag(k, m g L) gives m_g L w^4 - (k L + (m_g + m) g) w^2 + k g = 0.
    Returns [(omega, phi per unit u)] low then high."""
    b = K_ROPE * L + (M_GRIP + M_CAR) * G
    disc = math.sqrt(b * b - 4.0 * M_GRIP * L * K_ROPE * G)
    out = []
    for w2 in ((b - disc) / (2 * M_GRIP * L), (b + disc) / (2 * M_GRIP * L)):
        out.append((math.sqrt(w2), (K_ROPE - w2 * (M_GRIP + M_CAR)) / (w2 * M_CAR * L)))
    return out


def test_rope_stiffness_is_the_taut_string():
    assert rope_stiffness(ROPE) == pytest.approx(K_ROPE, rel=1e-15)


def test_modes_match_the_closed_form():
    omega, U = rope_modes(load_scenario(TWO_MASSES).data)
    for j, (w, phi_per_u) in enumerate(closed_form_modes()):
        assert omega[j] == pytest.approx(w, rel=1e-12)
        assert U[1, j] / U[0, j] == pytest.approx(phi_per_u, rel=1e-10)
    # the rope lengthens the swing's period against the rigid rod's sqrt(L/g)
    assert omega[0] < math.sqrt(G / L)


@pytest.mark.parametrize("mode", [0, 1])
def test_grip_on_rope_frequency_in_the_integrator(mode):
    """Started on one closed-form mode with a tiny amplitude, the grip
    oscillates as u0 cos(omega t) in free flight (before the trumpet)."""
    s = load_scenario(TWO_MASSES)
    p = pack(s)
    w, phi_per_u = closed_form_modes()[mode]
    u0 = 1e-5
    y = np.zeros(Lo.S_SIZE)
    y[Lo.S_U] = u0
    y[Lo.S_PHI] = phi_per_u * u0
    work, stats, last = new_work(), np.zeros(Lo.R_SIZE), np.zeros(Lo.S_SIZE + 1)
    t, d = 0.0, p[Lo.P_D]
    worst = 0.0
    t_free = s.data["approach"] / s.data["speed"] - 0.5
    for t_stop in np.linspace(0.25, t_free, 40):
        status, t, _ = advance(p, t, y, d, d, 0.0, t_stop, stats, work, last)
        assert status == Lo.OK and stats[Lo.R_PEAK] == 0.0
        worst = max(worst, abs(y[Lo.S_U] / u0 - math.cos(w * t)))
        assert y[Lo.S_PHI] / u0 == pytest.approx(phi_per_u * math.cos(w * t), abs=1e-4 * abs(phi_per_u))
    assert worst < 1e-4, worst


def test_a_modal_swing_starts_on_the_coupled_mode():
    s = load_scenario(TWO_MASSES, {"swing.amplitude": 0.1, "swing.phase": 0.5})
    y = initial_state(s)
    (w, phi_per_u), _ = closed_form_modes()
    assert y[Lo.S_PHI] == pytest.approx(0.1 * math.cos(0.5), rel=1e-12)
    assert y[Lo.S_PHI] / y[Lo.S_U] == pytest.approx(phi_per_u, rel=1e-10)
    assert y[Lo.S_DPHI] == pytest.approx(-0.1 * w * math.sin(0.5), rel=1e-10)


@pytest.mark.parametrize("speed", [3.0, 6.0])
def test_very_stiff_rope_is_the_rigid_rod(speed):
    """k = 2e8 N/m (T = 1e7 N between supports 0.1 m either side), 200 times
    the tyre: peak F_N and max |phi_T| within 1 % of the rigid rod."""
    over = {"speed": speed, "contact.stiffness": 1.0e6}
    rod = simulate(None, over).summary
    stiff = simulate(None, {**over, "rope.model": "compliant", "rope.tension": 1.0e7,
                            "rope.support_before": 0.1, "rope.support_after": 0.1,
                            "rope.damping_ratio": 0.05}).summary
    for key in ("peak_contact_force", "max_trumpet_angle", "peak_contact_force_trumpet"):
        assert stiff[key] == pytest.approx(rod[key], rel=0.01), key


def test_the_rigid_limit_converges_as_one_over_k():
    """With the reference tyre the rope is in series with it: the peak's
    deviation from the rigid rod falls about as 1/k."""
    rod = simulate(None).summary["peak_contact_force"]
    dev = []
    for T in (2.5e6, 1.0e7):
        s = simulate(None, {"rope.model": "compliant", "rope.tension": T, "rope.support_before": 0.1,
                            "rope.support_after": 0.1, "rope.damping_ratio": 0.05}).summary
        dev.append(abs(s["peak_contact_force"] / rod - 1.0))
    assert dev[1] < 0.02
    assert 2.5 < dev[0] / dev[1] < 6.0


@pytest.mark.parametrize("over", [{}, {"speed": 6.0}, {"speed": 1.0}, {"contact.model": "compliant",
                                                                        "trumpet.profile.shape": "spline",
                                                                        "vehicle.sheave.radius": 0.01}])
def test_ledger_closes_with_the_rope(over):
    r = simulate(None, {**REALISTIC, **over})
    e0 = r.columns["E_vehicle"][0]
    assert np.abs(r.columns["u_grip"]).max() > 1e-3          # the grip did give
    assert r.summary["max_balance_residual"] <= 2e-4 * e0     # test_physics_compliant's regression bound
    assert np.all(np.diff(r.columns["W_joints"]) >= 0.0)      # the rope's damper books a loss


def test_ledger_is_exact_without_dissipation():
    """Every damper off (rope, joint, tyre, trumpet): what the rope drive
    puts in is what the stored energies gain."""
    r = simulate(None, {**REALISTIC, "rope.damping_ratio": 0.0, "vehicle.joints.0.damping": 0.0,
                        "contact.damping": 0.0, "trumpet.damper.min": 0.0, "trumpet.damper.coefficient": 0.0})
    c = r.columns
    assert c["W_joints"][-1] == 0.0 and abs(c["W_damper"][-1]) <= 1e-12 * c["E_vehicle"][0]
    assert r.summary["max_balance_residual"] <= 1.5e-6 * c["E_vehicle"][0]


def test_rope_keys_are_validated():
    with pytest.raises(ScenarioError, match=r"^rope\.tension: missing"):
        load_scenario(None, {"rope.model": "compliant"})
    with pytest.raises(ScenarioError, match=r"^rope\.support_after: must be in \[0\.1, 5000\] m"):
        load_scenario(None, {**REALISTIC, "rope.support_after": 0.0})
    with pytest.raises(ScenarioError, match=r"^rope\.model: the rigid contact model"):
        load_scenario(None, {**REALISTIC, "contact.model": "rigid"})
    with pytest.raises(ScenarioError, match=r"^rope\.model: unknown value"):
        load_scenario(None, {"rope.model": "elastic"})
    # the rigid rod's keys may be given and do nothing
    a = simulate(None, {"rope.model": "rigid"}).summary
    assert a["peak_contact_force"] == simulate(None).summary["peak_contact_force"]


def test_environment_runs_with_the_rope():
    from terminal_entry.envs.terminal_entry import TerminalEntryEnv
    params = {"rope": {k.split(".")[1]: v for k, v in REALISTIC.items()}}
    env = TerminalEntryEnv(params=params)
    obs, _ = env.reset(seed=0)
    done, total = False, 0.0
    while not done:
        obs, r, term, trunc, info = env.step(np.zeros(1))
        total += r
        done = term or trunc
    s = info["summary"]
    assert total == pytest.approx(s["objective"], rel=1e-9)
    assert env.scenario.data["rope"]["model"] == "compliant"


GRIP = {**REALISTIC, "rope.stiffness_at": "grip", "rope.support_after": 4.74}


def test_stiffness_following_the_grip_rises_toward_the_station():
    """Supports fixed in space: k = T (1/(a + s) + 1/(b - s)) with the grip s
    past the mouth; the rope is soft at the mouth and stiff at the rail's end,
    so the entry is harder than with k held at its mouth value."""
    from terminal_entry.envs.physics.chain import rope_k, rope_stiffness_range
    s = load_scenario(None, GRIP)
    p = pack(s)
    rope = s.data["rope"]
    t_mouth = s.data["approach"] / s.data["speed"]
    k_mouth = rope_k(p, t_mouth)[0]
    assert k_mouth == pytest.approx(rope_stiffness(rope), rel=1e-12)
    k_end = rope_k(p, s.t_end)[0]
    assert k_end == pytest.approx(2e5 * (1 / (30.0 + 4.24) + 1 / 0.5), rel=1e-12)
    lo, hi = rope_stiffness_range(s.data)
    assert lo <= k_mouth < hi == pytest.approx(k_end, rel=1e-12)
    # dk/dt is the derivative of k along the run
    h = 1e-6
    kdot = rope_k(p, t_mouth)[1]
    assert kdot == pytest.approx((rope_k(p, t_mouth + h)[0] - rope_k(p, t_mouth - h)[0]) / (2 * h), rel=1e-6)
    held = simulate(None, {**GRIP, "rope.stiffness_at": "mouth"}).summary
    moving = simulate(s)
    assert moving.summary["peak_contact_force"] > held["peak_contact_force"]
    # the ledger books the rope drive's work on the stiffening spring
    assert moving.summary["max_balance_residual"] <= 2e-4 * moving.columns["E_vehicle"][0]


def test_supports_fixed_in_space_must_enclose_the_run():
    with pytest.raises(ScenarioError, match=r"^rope\.support_after: 4\.2 m: the station's rope sheave"):
        load_scenario(None, {**GRIP, "rope.support_after": 4.2})
    with pytest.raises(ScenarioError, match=r"^rope\.support_before: 0\.5 m: the tower"):
        load_scenario(None, {**GRIP, "rope.support_before": 0.5})
    with pytest.raises(ScenarioError, match=r"^rope\.stiffness_at: unknown value"):
        load_scenario(None, {**GRIP, "rope.stiffness_at": "tower"})
