"""Step limits of the compliant integrator (step.py), from the scenario's rates.

The user sets upper bounds (``numerics.max_step``, ``numerics.contact_step``)
and the event tolerance; the scenario's own fast modes lower them:

* trumpet-touched steps: the tyre's contact mode (the tyre between the
  trumpet's effective mass at its mouth, I_T / length^2, its smallest, and the
  vehicle's at the sheave, 1 / (a^2 (M^-1)_11), in series) and its damping;
  the damper's rate is applied per step (it depends on the command);
* every step: the hanger chain's fastest linearized rates (joint and rope
  dampers and springs against the chain's inertia);
* steps with the sheave on the fixed rail: the tyre against the vehicle
  alone, resolved finely enough that the peak force sampled at the step
  ends is the peak.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .chain import chain_constants, rope_compliant, rope_lateral, rope_stiffness_range, stiffness_matrix

TYRE_LIMIT = 1.0        # h * omega of the trumpet's contact mode
TYRE_DAMPING_LIMIT = 1.0  # h * c / m of the tyre damping against the trumpet
RAIL_LIMIT = 0.1        # h * omega of the tyre on the rail (peak sampling)
CHAIN_LIMIT = 0.5       # h * (fastest chain rate)
MAX_STEPS = 20_000_000  # a run with more steps is refused before it starts


@njit(cache=True)
def _chain_rates(M, D, K):
    """(fastest rate of M^-1 D, of sqrt(M^-1 K), (M^-1)_11) for M symmetric
    positive definite and D, K symmetric: the eigenvalues of L^-1 X L^-T."""
    Li = np.linalg.inv(np.linalg.cholesky(M))
    rd = np.abs(np.linalg.eigvalsh(Li @ D @ Li.T)).max()
    rk = np.abs(np.linalg.eigvalsh(Li @ K @ Li.T)).max()
    return rd, math.sqrt(rk), (Li[:, 0] ** 2).sum()


def chain_rates(vehicle: dict, constants=None, rope=None):
    """(fastest linearized rate of the hanger chain [1/s], (M^-1)_11 at rest).
    ``rope``: (k, c, M_ext) of a compliant rope (rope_lateral's); the grip's
    displacement then joins the chain (its mode is usually the fastest), and
    the second figure is the sheave's inverse mass J M_ext^-1 J^T with
    J = (1, a) on (u, phi_1), not divided by a^2 (the sheave moves with the
    grip even at a = 0)."""
    C, I, Gm = chain_constants(vehicle) if constants is None else constants
    nb = len(I)
    D = np.zeros((nb, nb))
    for j, jt in enumerate(vehicle["joints"]):
        D[j:j + 2, j:j + 2] += jt["damping"] * np.array([[1.0, -1.0], [-1.0, 1.0]])
    D[0, 0] += vehicle["rope_torsion"]["damping"]
    K = stiffness_matrix(vehicle, Gm)
    if rope is None:
        rd, rk, minv11 = _chain_rates(C + np.diag(I), D, K)
        return max(rd, rk), minv11
    k, c, M = rope
    De = np.zeros_like(M)
    Ke = np.zeros_like(M)
    De[0, 0], Ke[0, 0] = c, k
    De[1:, 1:], Ke[1:, 1:] = D, K
    rd, rk, _ = _chain_rates(M, De, Ke)
    J = np.zeros(nb + 1)
    J[0], J[1] = 1.0, vehicle["sheave"]["distance"]
    return max(rd, rk), float(J @ np.linalg.inv(M) @ J)


def contact_masses(data: dict, minv11: float) -> tuple[float, float]:
    """(m_trumpet at the mouth, m_vehicle at the sheave) [kg]; ``minv11`` as
    chain_rates gives it (with a compliant rope, the sheave's inverse mass)."""
    a = data["vehicle"]["sheave"]["distance"]
    t = data["trumpet"]
    m_trumpet = t["inertia"] / t["profile"]["stations"][-1] ** 2
    if rope_compliant(data):
        return m_trumpet, 1.0 / minv11
    m_vehicle = 1.0 / (a * a * minv11) if a != 0.0 else math.inf
    return m_trumpet, m_vehicle


def step_bounds(data: dict, constants=None) -> dict:
    """Every bound on the two kinds of step, by what sets it: name -> (h, kind).
    ``constants``: chain_constants of the vehicle, if already at hand."""
    num = data["numerics"]
    c = data["contact"]
    rope = rope_lateral(data, constants)
    if rope is not None:        # the stiffest the rope gets over the run sets the rate
        k_hi = rope_stiffness_range(data)[1]
        rope = (k_hi, rope[1] * math.sqrt(k_hi / rope[0]), rope[2])
    rate, minv11 = chain_rates(data["vehicle"], constants, rope)
    m_tr, m_veh = contact_masses(data, minv11)
    m_c = 1.0 / (1.0 / m_tr + 1.0 / m_veh)
    out = {"numerics.max_step": (num["max_step"], "free"),
           "numerics.contact_step": (num["contact_step"], "contact"),
           "the hanger chain's fastest rate": (CHAIN_LIMIT / rate, "free"),
           "the tyre's contact mode": (TYRE_LIMIT / math.sqrt(c["stiffness"] / m_c), "contact")}
    if c["damping"] > 0.0:
        out["the tyre's damping"] = (TYRE_DAMPING_LIMIT * m_c / c["damping"], "contact")
    if math.isfinite(m_veh):
        out["the tyre on the rail"] = (RAIL_LIMIT / math.sqrt(c["stiffness"] / m_veh), "rail")
        if c["damping"] > 0.0:
            out["the tyre's damping on the rail"] = (TYRE_DAMPING_LIMIT * m_veh / c["damping"], "rail")
    return out


def step_limits(data: dict, constants=None) -> tuple[float, float, float]:
    """(h_free, h_rail, h_contact): the largest steps with no contact, with the
    sheave on the rail only, and with the sheave on the trumpet (each no
    longer than the one before)."""
    b = step_bounds(data, constants).values()
    h_free = min(h for h, kind in b if kind == "free")
    h_rail = min([h_free] + [h for h, kind in b if kind == "rail"])
    return h_free, h_rail, min([h_rail] + [h for h, kind in b if kind == "contact"])


def max_wall_slope(stations, w_left, w_right, shape: str) -> float:
    """Largest |w'| of either wall (bounds the rate at which the gap closes)."""
    from .profile import segment_coefficients
    st = np.asarray(stations, float)
    best = 0.0
    for w in (w_left, w_right):
        coef = segment_coefficients(shape, st, w)
        for j in range(len(st) - 1):
            u = np.linspace(0.0, st[j + 1] - st[j], 33)
            b, cc, d = coef[j, 1], coef[j, 2], coef[j, 3]
            best = max(best, float(np.abs(b + u * (2.0 * cc + 3.0 * u * d)).max()))
    return best
