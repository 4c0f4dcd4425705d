"""Resets from pre-packed scenarios, and the free trumpet's exact flow.

``EnvCore.prepare`` packs what the distributions and the suites vary (line
speed, swing, carrier mass and inertia) into the base's arrays without
building a Scenario: it must give the general path's arrays bit for bit.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from terminal_entry.envs import core as C
from terminal_entry.envs import scenarios as S
from terminal_entry.envs.physics import layout as Lo
from terminal_entry.envs.physics.step import trumpet_flow


@pytest.mark.parametrize("source", ["draw", "train", "test", "gondola", "envelope-draw", "envelope",
                                    "envelope/test"])
def test_fast_path_equals_the_general_path(source):
    core = C.EnvCore(params="gondola" if source == "gondola" else None,
                     distribution="envelope" if source == "envelope-draw" else "default")
    rng = np.random.default_rng(7)
    entries = S.suite(source) if S.is_suite(source) else None
    for i in range(25):
        drawn = core.draw(rng) if entries is None else entries[(i * 7) % len(entries)]
        p, y0, aux, s = core.prepare(drawn, None)
        assert s is None, "a plain draw takes the fast path"
        ref = core.entry(core.scenario(drawn, None))
        for a, b in zip((p, y0, aux), ref):
            np.testing.assert_array_equal(a, b)


def test_options_take_the_general_path_and_the_scenario_is_built_on_demand():
    core = C.EnvCore()
    drawn = core.draw(np.random.default_rng(0))
    assert core.prepare(drawn, {"speed": 4.0})[3] is not None
    from terminal_entry.envs.terminal_entry import TerminalEntryEnv
    env = TerminalEntryEnv()
    env.reset(seed=3)
    assert env.scenario.data["speed"] == env.overrides["speed"]


@pytest.mark.parametrize("d", [0.0, 500.0, 2200.0, 20000.0, 80000.0])
def test_free_trumpet_flow_is_exact(d):
    """Against a fine RK4 of I phi'' + d x_d^2 phi' + K phi = 0, under-, near-
    critically and overdamped; the damper removes what the flow loses."""
    p = np.zeros(Lo.P_SIZE)
    p[Lo.P_IT], p[Lo.P_KT], p[Lo.P_XD2] = 275.0, 9000.0 * 4.5 ** 2, 4.5 ** 2
    phi0, w0, h = 0.01, -0.3, 0.01
    phi, w = trumpet_flow(p, phi0, w0, d, h)
    c, K, I = d * p[Lo.P_XD2], p[Lo.P_KT], p[Lo.P_IT]
    f = lambda x: np.array([x[1], -(K * x[0] + c * x[1]) / I])
    x, n = np.array([phi0, w0]), 20000
    dt = h / n
    for _ in range(n):
        k1 = f(x); k2 = f(x + 0.5 * dt * k1); k3 = f(x + 0.5 * dt * k2); k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert phi == pytest.approx(x[0], rel=1e-9, abs=1e-15)
    assert w == pytest.approx(x[1], rel=1e-9, abs=1e-15)


def test_near_critical_flow_is_continuous():
    """The series branch (s h < 1e-4) meets the exact branches: the flow just
    either side of the switch, on the over- and the underdamped side."""
    p = np.zeros(Lo.P_SIZE)
    p[Lo.P_IT], p[Lo.P_XD2], p[Lo.P_KT] = 300.0, 1.0, 1e4
    h, I, K = 1e-3, p[Lo.P_IT], p[Lo.P_KT]
    for sign in (1.0, -1.0):                  # disc = mu^2 - K/I = +-(1e-4 / h)^2 at the switch
        mu = -math.sqrt(K / I + sign * (1e-4 / h) ** 2)
        d_switch = -2.0 * I * mu / p[Lo.P_XD2]
        a, b = (trumpet_flow(p, 0.01, 0.1, d_switch * (1.0 + e), h) for e in (-1e-12, 1e-12))
        assert a[0] == pytest.approx(b[0], rel=1e-9) and a[1] == pytest.approx(b[1], rel=1e-9)
