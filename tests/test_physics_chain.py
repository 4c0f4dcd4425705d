"""Free swing of the hanger chain against closed-form references (issue 2, item 2).

No contact (amplitude 1e-3 rad keeps the sheave within 0.4 mm of the rope
axis, far inside the 15 mm channel; asserted), no damping anywhere. The period
is measured on the integrated run (compliant kernel at its default step) from
the zero crossings of one angle, linearly interpolated, over several periods,
and compared with references computed here from the masses alone (not via
chain.py): the compound pendulum for one body, the roots of the 2x2
characteristic equation det(K - w^2 M) = 0 for two, and for three the
eigenvalues (SciPy) of M and K assembled from the geometry of the masses.
Each mode of the 2- and 3-body chains is excited on its own
(swing.angles = mode shape * 1e-3, rates 0).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eig

from terminal_entry.envs.physics.run import simulate

G = 9.81
AMP = 1e-3
TOL = 1e-3          # the contract: 0.1 %
TOL_REG = 5e-5      # what we measure (<= 1.4e-5); a regression bound

RIGID_BODIES = [{"masses": [{"mass": 150.0, "distance": 0.1, "inertia": 5.0},
                            {"mass": 100.0, "distance": 1.5, "inertia": 75.0},
                            {"mass": 250.0, "distance": 4.2, "inertia": 212.5}]}]
ARTICULATED_BODIES = [
    {"length": 3.0, "masses": [{"mass": 150.0, "distance": 0.1, "inertia": 5.0},
                               {"mass": 100.0, "distance": 1.5, "inertia": 75.0}]},
    {"masses": [{"mass": 400.0, "distance": 1.2, "inertia": 340.0}]},
]
DOUBLE_BODIES = [
    {"length": 1.5, "masses": [{"mass": 150.0, "distance": 0.1, "inertia": 5.0},
                               {"mass": 50.0, "distance": 0.75, "inertia": 10.0}]},
    {"length": 1.5, "masses": [{"mass": 50.0, "distance": 0.75, "inertia": 10.0}]},
    {"masses": [{"mass": 500.0, "distance": 1.2, "inertia": 425.0}]},
]
HANGER = {1: "rigid", 2: "articulated", 3: "double_articulated"}


def free_swing(base, bodies, joint_k, angles, t_sim, rope_k=0.0):
    """Run a contact-free, undamped swing for at least t_sim seconds; returns (t, phi)."""
    nb = len(bodies)
    length = base.length
    approach = 0.5
    speed = (base.data["trumpet"]["rail_length"] + length + approach) / t_sim
    s = base.replace({
        "vehicle.hanger": HANGER[nb],
        "vehicle.bodies": bodies,
        "vehicle.joints": [{"stiffness": k, "damping": 0.0} for k in joint_k],
        "vehicle.rope_torsion": {"stiffness": rope_k, "damping": 0.0},
        "speed": speed, "approach": approach,
        "swing": {"angles": list(angles), "rates": [0.0] * nb},
        "output.dt": 1e-3,
    })
    r = simulate(s)
    assert r.summary["peak_contact_force"] == 0.0
    assert np.all(r.columns["gap_left"] > 0.0) and np.all(r.columns["gap_right"] > 0.0)
    phi = np.array([r.columns[f"phi_{i + 1}"] for i in range(nb)])
    return r.columns["t"], phi


def measured_period(t, x):
    """Period from the linearly interpolated zero crossings of x(t)."""
    i = np.nonzero(np.signbit(x[:-1]) != np.signbit(x[1:]))[0]
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    assert len(tc) >= 5, "fewer than two periods"
    return 2.0 * (tc[-1] - tc[0]) / (len(tc) - 1)


# ---------------------------------------------------------------- references

def levers(bodies, k, m):
    """Lever of mass m of body k for each coordinate (at rest, the mass's
    horizontal displacement per unit phi_i)."""
    nb = len(bodies)
    return np.array([bodies[i]["length"] if i < k else (m["distance"] if i == k else 0.0)
                     for i in range(nb)])


def compound_period(masses, rope_k=0.0):
    J_O = sum(m["mass"] * m["distance"] ** 2 + m["inertia"] for m in masses)
    mgl = G * sum(m["mass"] * m["distance"] for m in masses)
    return 2.0 * math.pi * math.sqrt(J_O / (mgl + rope_k))


def double_pendulum_modes(bodies, k):
    """(omega_1, omega_2, shapes) from det(K - w^2 M) = 0 written out."""
    b1, b2 = bodies
    L = b1["length"]
    m2 = sum(m["mass"] for m in b2["masses"])
    s2 = sum(m["mass"] * m["distance"] for m in b2["masses"])
    M11 = sum(m["mass"] * m["distance"] ** 2 + m["inertia"] for m in b1["masses"]) + m2 * L ** 2
    M12 = L * s2
    M22 = sum(m["mass"] * m["distance"] ** 2 + m["inertia"] for m in b2["masses"])
    K11 = G * (sum(m["mass"] * m["distance"] for m in b1["masses"]) + m2 * L) + k
    K22 = G * s2 + k
    K12 = -k
    # (M11 M22 - M12^2) w^4 - (K11 M22 + K22 M11 - 2 K12 M12) w^2 + (K11 K22 - K12^2) = 0
    a = M11 * M22 - M12 ** 2
    b = -(K11 * M22 + K22 * M11 - 2.0 * K12 * M12)
    c = K11 * K22 - K12 ** 2
    disc = math.sqrt(b * b - 4.0 * a * c)
    w2 = sorted([(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)])
    shapes = []
    for x in w2:   # first row of (K - w^2 M) u = 0
        u = np.array([-(K12 - x * M12), K11 - x * M11])
        shapes.append(u / np.abs(u).max())
    return math.sqrt(w2[0]), math.sqrt(w2[1]), shapes


def chain_positions(bodies, phi):
    """(y, z) of every mass for absolute body angles phi."""
    out = []
    py = pz = 0.0
    for k, body in enumerate(bodies):
        for m in body["masses"]:
            out.append((py + m["distance"] * math.sin(phi[k]), pz - m["distance"] * math.cos(phi[k])))
        if k < len(bodies) - 1:
            py += body["length"] * math.sin(phi[k])
            pz -= body["length"] * math.cos(phi[k])
    return np.array(out)


def linearized_modes(bodies, joint_k):
    """Eigenfrequencies and shapes from M, K built by finite differences of the
    masses' positions (M = sum m J^T J + body inertias) and of the potential."""
    nb = len(bodies)
    masses = np.array([m["mass"] for b in bodies for m in b["masses"]])
    h = 1e-6
    Jy = np.zeros((len(masses), nb))
    for i in range(nb):
        e = np.zeros(nb)
        e[i] = h
        Jy[:, i] = (chain_positions(bodies, e)[:, 0] - chain_positions(bodies, -e)[:, 0]) / (2 * h)
    M = (Jy.T * masses) @ Jy + np.diag([sum(m["inertia"] for m in b["masses"]) for b in bodies])

    def V(phi):
        z = chain_positions(bodies, phi)[:, 1]
        springs = sum(0.5 * k * (phi[j + 1] - phi[j]) ** 2 for j, k in enumerate(joint_k))
        return G * float(masses @ z) + springs

    hk = 1e-4
    K = np.zeros((nb, nb))
    for i in range(nb):
        for j in range(nb):
            ei = np.zeros(nb)
            ej = np.zeros(nb)
            ei[i] = hk
            ej[j] = hk
            K[i, j] = (V(ei + ej) - V(ei - ej) - V(-ei + ej) + V(-ei - ej)) / (4 * hk * hk)
    w2, U = eig(K, M)
    order = np.argsort(w2.real)
    w = np.sqrt(w2.real[order])
    U = U.real[:, order]
    return w, [U[:, k] / np.abs(U[:, k]).max() for k in range(nb)]


# -------------------------------------------------------------------- tests

@pytest.mark.parametrize("rope_k", [0.0, 3000.0])
def test_rigid_hanger_compound_pendulum(v1, rope_k):
    T_ref = compound_period(RIGID_BODIES[0]["masses"], rope_k)
    t, phi = free_swing(v1, RIGID_BODIES, [], [AMP], 4.5 * T_ref, rope_k=rope_k)
    T = measured_period(t, phi[0])
    err = abs(T / T_ref - 1.0)
    print(f"period {T:.6f} s, reference {T_ref:.6f} s, error {err:.2e}")
    assert err < TOL, (T, T_ref)
    assert err < TOL_REG, (T, T_ref, err)


@pytest.mark.parametrize("carrier_inertia", [340.0, 0.0])   # rigid-body / point-mass carrier
@pytest.mark.parametrize("joint_k", [2000.0, 0.0])
@pytest.mark.parametrize("mode", [0, 1])
def test_double_pendulum_eigenfrequencies(v1, mode, joint_k, carrier_inertia):
    bodies = [dict(b) for b in ARTICULATED_BODIES]
    bodies[1] = {"masses": [dict(bodies[1]["masses"][0], inertia=carrier_inertia)]}
    w1, w2, shapes = double_pendulum_modes(bodies, joint_k)
    w = (w1, w2)[mode]
    T_ref = 2.0 * math.pi / w
    u = shapes[mode]
    t, phi = free_swing(v1, bodies, [joint_k], AMP * u, max(4.5 * T_ref, 2.0))
    T = measured_period(t, phi[int(np.abs(u).argmax())])
    err = abs(T / T_ref - 1.0)
    print(f"period {T:.6f} s, reference {T_ref:.6f} s, error {err:.2e}")
    assert err < TOL, (mode, T, T_ref)
    assert err < TOL_REG, (mode, T, T_ref, err)


@pytest.mark.parametrize("mode", [0, 1, 2])
def test_three_body_linearized_eigenvalues(v1, mode):
    joint_k = [3000.0, 2000.0]
    w, shapes = linearized_modes(DOUBLE_BODIES, joint_k)
    T_ref = 2.0 * math.pi / w[mode]
    u = shapes[mode]
    t, phi = free_swing(v1, DOUBLE_BODIES, joint_k, AMP * u, max(4.5 * T_ref, 2.0))
    T = measured_period(t, phi[int(np.abs(u).argmax())])
    err = abs(T / T_ref - 1.0)
    print(f"period {T:.6f} s, reference {T_ref:.6f} s, error {err:.2e}")
    assert err < TOL, (mode, T, T_ref)
    assert err < TOL_REG, (mode, T, T_ref, err)


def test_modal_swing_matches_independent_linearization(v1):
    """chain.linear_modes (used for swing.amplitude/phase) agrees with the
    finite-difference linearization above, frequencies and shapes."""
    from terminal_entry.envs.physics.chain import linear_modes
    veh = dict(v1.data["vehicle"], bodies=DOUBLE_BODIES,
               joints=[{"stiffness": 3000.0, "damping": 0.0}, {"stiffness": 2000.0, "damping": 0.0}])
    omega, U = linear_modes(veh)
    w, shapes = linearized_modes(DOUBLE_BODIES, [3000.0, 2000.0])
    np.testing.assert_allclose(omega, w, rtol=1e-6)
    for k in range(3):
        u = U[:, k] / np.abs(U[:, k]).max()
        s = shapes[k] * np.sign(shapes[k] @ u)
        np.testing.assert_allclose(u, s, atol=1e-6)
