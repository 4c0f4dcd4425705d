"""Passenger loads: the carrier's and the passenger point's accelerations
(docs/model.md, sections 2 and 9), against the closed form of a free
pendulum, in both contact models; the CSV contract; the comfort term."""
from __future__ import annotations

import math

import numpy as np
import pytest

from terminal_entry.envs import core as C
from terminal_entry.envs.physics.chain import G
from terminal_entry.envs.physics.run import COLUMNS, EXTRA_COLUMNS, LOAD_COLUMNS, simulate

L = 4.0           # the point carrier's distance below the rope axis [m]
PHI0 = 0.2        # amplitude [rad], started at the extreme (phase 0)
D_P, E_P = 3.2, 0.6   # passenger point: along the body and across it [m]

PENDULUM = {
    "vehicle": {"hanger": "rigid", "bodies": [{"masses": [{"mass": 500.0, "distance": L, "inertia": 0.0}]}],
                "joints": [], "passenger": {"distance": D_P, "offset": E_P}},
    "approach": 50.0, "speed": 3.0,
    "swing": {"amplitude": PHI0, "phase": 0.0},
    "numerics": {"max_step": 1e-3, "contact_step": 1e-3},
}


def pendulum_closed_form(phi):
    """A point-mass pendulum: phi'' = -(g/L) sin phi and, from its energy,
    phi'^2 = 2 (g/L)(cos phi - cos phi0); the accelerations of points at
    distance l along the rod and offset e across it follow by differentiation."""
    dd = -G / L * np.sin(phi)
    w2 = 2.0 * G / L * (np.cos(phi) - math.cos(PHI0))
    c, s = np.cos(phi), np.sin(phi)

    def point(l, e):
        return (l * (c * dd - s * w2) - e * (s * dd + c * w2),
                l * (s * dd + c * w2) + e * (c * dd - s * w2))
    return point(L, 0.0), point(D_P, E_P)


@pytest.mark.parametrize("model", ["compliant", "rigid"])
def test_free_swing_accelerations_match_the_pendulum(model):
    r = simulate({**PENDULUM, "contact": {"model": model}})
    c = r.columns
    free = c["x"] < -r.scenario.length - 0.01         # before the mouth: no contact
    assert free.sum() > 1000 and np.all(c["F_N"][free] == 0.0)
    (ay, az), (pay, paz) = pendulum_closed_form(c["phi_1"][free])
    for ours, theirs in ((c["a_y"], ay), (c["a_z"], az), (c["a_y_passenger"], pay),
                         (c["a_z_passenger"], paz)):
        err = np.abs(ours[free] - theirs).max()
        assert err <= 1e-6 * G, err
    # the swing reaches both extremes in the free flight: lateral load g sin phi0 there
    assert np.abs(c["a_y"][free]).max() == pytest.approx(G * math.sin(PHI0) * math.cos(PHI0), rel=1e-4)
    # the summary maxima are over every step, at least the rows'
    s = r.summary
    assert s["max_lateral_acceleration"] >= np.abs(c["a_y"]).max() * (1 - 1e-12)
    assert s["max_vertical_acceleration_passenger"] >= np.abs(c["a_z_passenger"]).max() * (1 - 1e-12)
    assert s["max_lateral_acceleration_g"] == s["max_lateral_acceleration"] / G
    assert s["max_acceleration_passenger"] >= np.hypot(c["a_y_passenger"], c["a_z_passenger"]).max() * (1 - 1e-12)


def test_passenger_point_defaults_to_the_carrier_centre():
    c = simulate(None).columns
    np.testing.assert_array_equal(c["a_y"], c["a_y_passenger"])
    np.testing.assert_array_equal(c["a_z"], c["a_z_passenger"])


def test_entry_loads_exceed_the_free_swing():
    """A hard entry (6 m/s, the rigid rod) loads the carrier far above its
    free swing: the figure the comfort term exists for."""
    free = G * math.sin(PHI0) * math.cos(PHI0)     # the free swing's largest lateral load
    for speed in (3.0, 6.0):
        assert simulate(None, {"speed": speed}).summary["max_lateral_acceleration"] > 3.0 * free


def test_csv_appends_the_load_columns():
    r = simulate(None)
    header = r.csv_bytes().decode().splitlines()[0].split(",")
    assert header == list(COLUMNS + EXTRA_COLUMNS + LOAD_COLUMNS)
    assert header[-len(LOAD_COLUMNS):] == list(LOAD_COLUMNS)
    # the rigid rod: the grip never moves
    assert np.all(r.columns["u_grip"] == 0.0) and np.all(r.columns["du_grip"] == 0.0)


def test_locked_hanger_keeps_the_passenger_point():
    from terminal_entry.envs.physics.chain import locked_hanger
    from terminal_entry.envs.physics.params import load_scenario
    s = load_scenario(None, {"vehicle.passenger.distance": 1.0, "vehicle.passenger.offset": 0.5})
    v = locked_hanger(s.data["vehicle"])
    assert v["passenger"] == {"distance": 3.0 + 1.0, "offset": 0.5}


def test_passenger_keys_are_validated():
    from terminal_entry.envs.physics.params import ScenarioError, load_scenario
    with pytest.raises(ScenarioError, match=r"^vehicle\.passenger\.offset: missing"):
        load_scenario(None, {"vehicle.passenger.distance": 1.0})
    with pytest.raises(ScenarioError, match=r"^vehicle\.passenger\.offset: must be in"):
        load_scenario(None, {"vehicle.passenger.distance": 1.0, "vehicle.passenger.offset": 50.0})


def run_episode(env, seed=3):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    infos, total, done = [], 0.0, False
    while not done:
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 1))
        total += r
        infos.append(info)
        done = term or trunc
    return total, infos


def test_comfort_term_of_reward_and_objective():
    from terminal_entry.envs.terminal_entry import TerminalEntryEnv
    w = {"energy": 1.0, "peak": 1.0, "comfort": 2.0}
    total, infos = run_episode(TerminalEntryEnv(reward_weights=w))
    s = infos[-1]["summary"]
    assert s["max_acceleration_passenger"] > 0.0
    assert total == pytest.approx(s["objective"], rel=1e-9)
    comfort = sum(i["reward_comfort"] for i in infos)
    assert comfort == pytest.approx(-2.0 * s["max_acceleration_passenger"] / G, rel=1e-9)
    assert all(i["acceleration_peak_rise"] >= 0.0 for i in infos)
    for i in infos:
        assert i["reward_comfort"] == pytest.approx(-2.0 * i["acceleration_peak_rise"] / G, rel=1e-12, abs=1e-15)
    # the same episode without the term: the other terms unchanged, the return higher by it
    total0, infos0 = run_episode(TerminalEntryEnv())
    assert [i["reward_peak"] for i in infos0] == [i["reward_peak"] for i in infos]
    assert total0 == pytest.approx(total - comfort, rel=1e-9)
    assert all(i["reward_comfort"] == 0.0 for i in infos0)
    # info carries the carrier's accelerations at each step's end
    assert max(abs(i["carrier_acceleration_lateral"]) for i in infos) <= s["max_lateral_acceleration"] * (1 + 1e-12)


def test_a_zero_comfort_weight_is_todays_reward():
    core = C.EnvCore(reward_weights={"comfort": 0.0})
    assert core.weights == C.DEFAULT_WEIGHTS
    with pytest.raises(ValueError, match=r"reward_weights\.comfort: must be >= 0"):
        C.EnvCore(reward_weights={"comfort": -1.0})
    with pytest.raises(ValueError, match="known: energy, peak, comfort"):
        C.EnvCore(reward_weights={"jerk": 1.0})


def test_vector_env_carries_the_loads():
    """The vector environment's step info has the same load keys, and its
    comfort term is the single environment's, row for row."""
    from terminal_entry.envs.terminal_entry import TerminalEntryEnv
    from terminal_entry.envs.vector import TerminalEntryVectorEnv
    w = {"comfort": 1.5}
    venv = TerminalEntryVectorEnv(num_envs=2, distribution=None, reward_weights=w)
    single = TerminalEntryEnv(distribution=None, reward_weights=w)
    venv.reset(seed=0)
    single.reset(seed=0)
    for _ in range(120):
        _, r, _, _, info = venv.step(np.zeros((2, 1)))
        _, r1, _, _, i1 = single.step(np.zeros(1))
        for key in ("reward_comfort", "acceleration_peak_rise", "carrier_acceleration_lateral",
                    "carrier_acceleration_vertical"):
            assert info[key][0] == i1[key] == info[key][1], key
        assert r[0] == pytest.approx(r1, rel=1e-6)
