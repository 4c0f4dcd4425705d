"""The hanger chain: 1 to 3 bodies in the y-z plane (docs/model.md, section 2).

Lagrange's equations for a chain of massless rods carrying point masses with
rotary inertia, written once for any number of bodies:
    M(phi) ddphi = Q(phi, dphi) + Q_contact
    M_ij = cos(phi_i - phi_j) C_ij + delta_ij I_i,  C_ij = sum_m m a_i a_j
    Q_i  = -sum_j C_ij sin(phi_i - phi_j) dphi_j^2 - sin(phi_i) G_i + torques
with a_i a mass's lever for coordinate i. The constant parts (C, I, G) are
assembled in Python once per scenario; the compiled kernel evaluates M and Q
and solves the 1x1 / 2x2 / 3x3 system in closed form.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.linalg import eigh

from .layout import (P_B, P_C, P_CAR_A, P_GM, P_IDIAG, P_JC, P_JK, P_MTOT, P_NB, P_PAS_A,
                     P_PAS_E, P_RLAT_CC, P_RLAT_K, P_RLAT_ON, P_RLAT_T, P_RLAT_XA, P_RLAT_XB,
                     P_ROPE_C, P_ROPE_K, P_SPEED, P_X0, S_DPHI, S_DU, S_PHI, S_U)

G = 9.81


def _levers(bodies, k, m):
    nb = len(bodies)
    return np.array([bodies[i]["length"] if i < k else (m["distance"] if i == k else 0.0)
                     for i in range(nb)])


def chain_constants(vehicle: dict):
    """(C, I, Gm): coupling matrix, per-body inertia sums, g * sum(m a_i)."""
    C, I, Gm, a = carrier_free_constants(vehicle)
    return with_carrier(C, I, Gm, a, vehicle["bodies"][-1]["masses"][-1])


def carrier_free_constants(vehicle: dict):
    """(C, I, Gm) of every mass but the carrier (the last mass of the last
    body), and the carrier's lever vector a: with_carrier adds it, in the
    order chain_constants sums, so a new carrier mass costs no loop."""
    bodies = vehicle["bodies"]
    nb = len(bodies)
    C = np.zeros((nb, nb))
    I = np.zeros(nb)
    Gm = np.zeros(nb)
    for k, body in enumerate(bodies):
        for j, m in enumerate(body["masses"]):
            if k == nb - 1 and j == len(body["masses"]) - 1:
                break
            a = _levers(bodies, k, m)
            C += m["mass"] * np.outer(a, a)
            Gm += G * m["mass"] * a
            I[k] += m["inertia"]
    return C, I, Gm, _levers(bodies, nb - 1, bodies[-1]["masses"][-1])


def with_carrier(C, I, Gm, a, carrier: dict):
    """chain_constants' (C, I, Gm) from carrier_free_constants' parts."""
    I = I.copy()
    I[-1] += carrier["inertia"]
    return C + carrier["mass"] * np.outer(a, a), I, Gm + G * carrier["mass"] * a


def stiffness_matrix(vehicle: dict, Gm: np.ndarray) -> np.ndarray:
    """Linearized stiffness about the hanging rest: gravity, joint and rope springs."""
    K = np.diag(Gm.astype(float))
    for j, jt in enumerate(vehicle["joints"]):
        k = jt["stiffness"]
        K[j, j] += k
        K[j + 1, j + 1] += k
        K[j, j + 1] -= k
        K[j + 1, j] -= k
    K[0, 0] += vehicle["rope_torsion"]["stiffness"]
    return K


def linear_modes(vehicle: dict, constants=None):
    """Undamped modes about the hanging rest: (omega ascending, shapes as columns,
    each normalised so the last body's component is 1 where it is non-zero).
    ``constants``: chain_constants(vehicle), if already at hand."""
    C, I, Gm = chain_constants(vehicle) if constants is None else constants
    M0 = C + np.diag(I)
    K = stiffness_matrix(vehicle, Gm)
    w2, U = eigh(K, M0)
    for k in range(U.shape[1]):
        last = U[-1, k]
        U[:, k] /= last if abs(last) > 1e-12 * np.abs(U[:, k]).max() else U[np.abs(U[:, k]).argmax(), k]
    return np.sqrt(np.maximum(w2, 0.0)), U


def initial_swing(vehicle: dict, swing: dict):
    """phi(0), dphi(0) from explicit angles/rates or amplitude/phase of the lowest mode."""
    if "angles" in swing:
        return np.array(swing["angles"], float), np.array(swing["rates"], float)
    omega, U = linear_modes(vehicle)
    return modal_swing(float(omega[0]), U[:, 0], swing["amplitude"], swing["phase"])


def modal_swing(omega1: float, u, amplitude: float, phase: float):
    """phi(0), dphi(0) of a swing of the lowest mode (shape u, angular frequency omega1)."""
    return amplitude * math.cos(phase) * u, -amplitude * omega1 * math.sin(phase) * u


def locked_hanger(vehicle: dict) -> dict:
    """The same vehicle with every hanger joint locked: one rigid body carrying
    all masses at the same places (same distances from the rope axis, same
    inertias), hanging straight. Rope torsion and sheave are kept."""
    bodies = vehicle["bodies"]
    masses, offset = [], 0.0
    for k, body in enumerate(bodies):
        for m in body["masses"]:
            masses.append({"mass": m["mass"], "distance": offset + m["distance"],
                           "inertia": m.get("inertia", 0.0)})
        if k < len(bodies) - 1:
            offset += body["length"]
    out = {key: v for key, v in vehicle.items() if key not in ("bodies", "joints", "hanger")}
    out.update(hanger="rigid", bodies=[{"masses": masses}], joints=[])
    if "passenger" in vehicle:      # the same point, now measured from the rope axis
        out["passenger"] = {**vehicle["passenger"], "distance": offset + vehicle["passenger"]["distance"]}
    return out


def passenger_point(vehicle: dict) -> tuple[float, float]:
    """(distance along the last body from its pivot, offset across it) of the
    passenger point; without ``vehicle.passenger``, the carrier's centre."""
    pas = vehicle.get("passenger")
    if pas is None:
        return float(vehicle["bodies"][-1]["masses"][-1]["distance"]), 0.0
    return float(pas["distance"]), float(pas["offset"])


def pack_points(p: np.ndarray, vehicle: dict) -> None:
    """The levers of the carrier's centre and of the passenger point (a point
    on the last body at the distance given), as _levers gives a mass's."""
    bodies = vehicle["bodies"]
    nb = len(bodies)
    carrier = bodies[-1]["masses"][-1]
    p[P_CAR_A:P_CAR_A + nb] = _levers(bodies, nb - 1, carrier)
    dist, off = passenger_point(vehicle)
    p[P_PAS_A:P_PAS_A + nb] = _levers(bodies, nb - 1, {"distance": dist})
    p[P_PAS_E] = off


def rope_stiffness(rope: dict) -> float:
    """The rope's lateral stiffness at the grip, T (1/a + 1/b): a taut rope of
    tension T between supports a behind and b ahead, pulled sideways at the grip."""
    return rope["tension"] * (1.0 / rope["support_before"] + 1.0 / rope["support_after"])


def rope_compliant(data: dict) -> bool:
    return data.get("rope", {}).get("model", "rigid") == "compliant"


def vehicle_mass(vehicle: dict) -> float:
    return float(sum(m["mass"] for b in vehicle["bodies"] for m in b["masses"]))


def rope_follows_grip(rope: dict) -> bool:
    return rope.get("stiffness_at", "mouth") == "grip"


def rope_stiffness_at(rope: dict, shift: float) -> float:
    """k with the grip ``shift`` metres past the mouth (along travel): the
    supports are fixed in space, so a grows and b shrinks by the shift."""
    return rope["tension"] * (1.0 / (rope["support_before"] + shift) + 1.0 / (rope["support_after"] - shift))


def rope_lateral(data: dict, constants=None, shift=None):
    """(k, c, M_ext) of the lateral rope compliance, or None for the rigid
    rod; k at the mouth, or where rope.stiffness_at is ``grip`` at ``shift``
    metres past the mouth (default: the run's start, -approach).
    c = 2 zeta sqrt(k m_grip) with m_grip = 1 / (M_ext^-1)_uu, the vehicle's
    effective mass at the grip (what the rope carries in a quick sideways
    push, the hanger pivoting beneath it)."""
    if not rope_compliant(data):
        return None
    veh = data["vehicle"]
    C, I, Gm = chain_constants(veh) if constants is None else constants
    nb = len(I)
    M = np.zeros((nb + 1, nb + 1))
    B = np.array([sum(m["mass"] * _levers(veh["bodies"], k, m)[i]
                      for k, b in enumerate(veh["bodies"]) for m in b["masses"]) for i in range(nb)])
    M[0, 0] = vehicle_mass(veh)
    M[0, 1:] = B
    M[1:, 0] = B
    M[1:, 1:] = C + np.diag(I)
    rope = data["rope"]
    if rope_follows_grip(rope):
        k = rope_stiffness_at(rope, -data["approach"] if shift is None else shift)
    else:
        k = rope_stiffness(rope)
    m_grip = 1.0 / np.linalg.inv(M)[0, 0]
    c = 2.0 * rope["damping_ratio"] * math.sqrt(k * m_grip)
    return k, c, M


def rope_stiffness_range(data: dict) -> tuple[float, float]:
    """(lowest, highest) k over the run (k is convex in the grip's position:
    its extremes over an interval are at the ends or at its minimum)."""
    rope = data["rope"]
    if not rope_follows_grip(rope):
        k = rope_stiffness(rope)
        return k, k
    length = data["trumpet"]["profile"]["stations"][-1]
    lo_s, hi_s = -data["approach"], length + data["trumpet"]["rail_length"]
    a, b = rope["support_before"], rope["support_after"]
    s_min = min(max((b - a) / 2.0, lo_s), hi_s)     # equal distances: the softest point
    ks = [rope_stiffness_at(rope, x) for x in (lo_s, hi_s, s_min)]
    return min(ks), max(ks)


def rope_modes(data: dict):
    """Undamped modes about the hanging rest with the grip's displacement as
    the first coordinate: (omega ascending, shapes as columns [u, phi_1..]),
    each normalised so the last body's component is 1."""
    veh = data["vehicle"]
    k, _, M = rope_lateral(data)
    C, I, Gm = chain_constants(veh)
    K = np.zeros_like(M)
    K[0, 0] = k
    K[1:, 1:] = stiffness_matrix(veh, Gm)
    w2, U = eigh(K, M)
    for j in range(U.shape[1]):
        last = U[-1, j]
        U[:, j] /= last if abs(last) > 1e-12 * np.abs(U[:, j]).max() else U[np.abs(U[:, j]).argmax(), j]
    return np.sqrt(np.maximum(w2, 0.0)), U


def lowest_mode(data: dict):
    """(omega_1, shape of phi, shape of u) of the swing a modal ``swing``
    starts on: the chain's lowest mode, or with a compliant rope the coupled
    one (its u entry is the grip's share of the swing)."""
    if rope_compliant(data):
        omega, U = rope_modes(data)
        return float(omega[0]), U[1:, 0], float(U[0, 0])
    omega, U = linear_modes(data["vehicle"])
    return float(omega[0]), U[:, 0], 0.0


def pack_rope(p: np.ndarray, data: dict, mouth_x: float, constants=None) -> None:
    """The rope's lateral stiffness (or its tension and supports), damping and
    the u-rows of the mass matrix; left 0 (the rigid rod) unless rope.model is
    compliant. ``mouth_x``: the grip's x at the trumpet mouth."""
    r = rope_lateral(data, constants)
    if r is None:
        return
    k, c, M = r
    nb = M.shape[0] - 1
    rope = data["rope"]
    p[P_RLAT_ON] = 1.0
    p[P_RLAT_CC] = c / math.sqrt(k)
    if rope_follows_grip(rope):
        p[P_RLAT_T] = rope["tension"]
        p[P_RLAT_XA] = mouth_x - rope["support_before"]
        p[P_RLAT_XB] = mouth_x + rope["support_after"]
    else:
        p[P_RLAT_K] = k
    p[P_MTOT] = M[0, 0]
    p[P_B:P_B + nb] = M[0, 1:]


def pack_chain(p: np.ndarray, vehicle: dict, constants=None) -> None:
    C, I, Gm = chain_constants(vehicle) if constants is None else constants
    nb = len(I)
    p[P_NB] = nb
    Cp = np.zeros((3, 3))
    Cp[:nb, :nb] = C
    p[P_C:P_C + 9] = Cp.ravel()
    p[P_IDIAG:P_IDIAG + nb] = I
    p[P_GM:P_GM + nb] = Gm
    for j, jt in enumerate(vehicle["joints"]):
        p[P_JK + j] = jt["stiffness"]
        p[P_JC + j] = jt["damping"]
    p[P_ROPE_K] = vehicle["rope_torsion"]["stiffness"]
    p[P_ROPE_C] = vehicle["rope_torsion"]["damping"]


# --------------------------------------------------------------------------
# compiled kernels

@njit(cache=True, error_model="numpy")
def mass_and_forces(p, y, M, Q):
    """M(phi) and Q(phi, dphi) without contact (centripetal coupling, gravity,
    joint and rope torques) in one pass, each sine and cosine of an angle
    difference computed once (cos / sin of phi_j - phi_i taken as +cos / -sin
    of phi_i - phi_j, exact in IEEE arithmetic).
    Returns the power dissipated by the joint and rope-torsion dampers."""
    nb = int(p[P_NB])
    c01 = s01 = c02 = s02 = c12 = s12 = 0.0
    if nb >= 2:
        c01 = math.cos(y[S_PHI] - y[S_PHI + 1])
        s01 = math.sin(y[S_PHI] - y[S_PHI + 1])
    if nb >= 3:
        c02 = math.cos(y[S_PHI] - y[S_PHI + 2])
        s02 = math.sin(y[S_PHI] - y[S_PHI + 2])
        c12 = math.cos(y[S_PHI + 1] - y[S_PHI + 2])
        s12 = math.sin(y[S_PHI + 1] - y[S_PHI + 2])
    # row-major (i, j): cos and sin of phi_i - phi_j (tuples: no allocation)
    CD = (1.0, c01, c02, c01, 1.0, c12, c02, c12, 1.0)
    SD = (0.0, s01, s02, -s01, 0.0, s12, -s02, -s12, 0.0)
    for i in range(nb):
        for j in range(nb):
            M[i, j] = CD[3 * i + j] * p[P_C + 3 * i + j]
        M[i, i] += p[P_IDIAG + i]
    for i in range(nb):
        qi = -math.sin(y[S_PHI + i]) * p[P_GM + i]
        for j in range(nb):
            if j != i:
                qi -= p[P_C + 3 * i + j] * SD[3 * i + j] * y[S_DPHI + j] ** 2
        Q[i] = qi
    loss = 0.0
    for j in range(nb - 1):
        rel = y[S_PHI + j + 1] - y[S_PHI + j]
        drel = y[S_DPHI + j + 1] - y[S_DPHI + j]
        tau = p[P_JK + j] * rel + p[P_JC + j] * drel
        Q[j] += tau
        Q[j + 1] -= tau
        loss += p[P_JC + j] * drel * drel
    Q[0] -= p[P_ROPE_K] * y[S_PHI] + p[P_ROPE_C] * y[S_DPHI]
    loss += p[P_ROPE_C] * y[S_DPHI] ** 2
    return loss


@njit(cache=True, error_model="numpy")
def solve_small(nb, M, b, x):
    """x = M^-1 b for a symmetric positive definite M of size 1, 2 or 3."""
    if nb == 1:
        x[0] = b[0] / M[0, 0]
    elif nb == 2:
        det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
        x[0] = (M[1, 1] * b[0] - M[0, 1] * b[1]) / det
        x[1] = (M[0, 0] * b[1] - M[1, 0] * b[0]) / det
    else:
        a, bb, c = M[0, 0], M[0, 1], M[0, 2]
        d, e, f = M[1, 1], M[1, 2], M[2, 2]
        A = d * f - e * e
        B = c * e - bb * f
        Cc = bb * e - c * d
        det = a * A + bb * B + c * Cc
        D = a * f - c * c
        E = bb * c - a * e
        F = a * d - bb * bb
        x[0] = (A * b[0] + B * b[1] + Cc * b[2]) / det
        x[1] = (B * b[0] + D * b[1] + E * b[2]) / det
        x[2] = (Cc * b[0] + E * b[1] + F * b[2]) / det


@njit(cache=True, error_model="numpy")
def rope_k(p, t):
    """(k, dk/dt, c) of the compliant rope at time t: constant, or where the
    supports are fixed in space k = T (1/(X - x_a) + 1/(x_b - X)) at the
    grip's X, stiffening toward the station's sheave."""
    T = p[P_RLAT_T]
    if T == 0.0:
        k = p[P_RLAT_K]
        return k, 0.0, p[P_RLAT_CC] * math.sqrt(k)
    X = p[P_X0] + p[P_SPEED] * t
    da = X - p[P_RLAT_XA]
    db = p[P_RLAT_XB] - X
    k = T * (1.0 / da + 1.0 / db)
    kdot = T * p[P_SPEED] * (1.0 / (db * db) - 1.0 / (da * da))
    return k, kdot, p[P_RLAT_CC] * math.sqrt(k)


@njit(cache=True, error_model="numpy")
def accelerations(p, t, y, q1, fy, M, Q, acc):
    """The chain's accelerations into acc[0:nb] under the generalized contact
    force q1 on phi_1 and, with a compliant rope, the lateral contact force fy
    on the grip. Returns (joint and rope damper power, u'').

    With the rope the grip's displacement u joins the coordinates:
        m u'' + sum_i B_i cos(phi_i) phi_i'' = sum_i B_i sin(phi_i) phi_i'^2 - k u - c u' + fy
        M phi'' + b u'' = Q,   b_i = B_i cos(phi_i)
    solved by eliminating u'' (two solves with the chain's M, no 4x4 system)."""
    nb = int(p[P_NB])
    loss = mass_and_forces(p, y, M, Q)
    Q[0] += q1
    if p[P_RLAT_ON] == 0.0:     # the rigid rod: exactly the chain of old
        solve_small(nb, M, Q, acc)
        return loss, 0.0
    k, _, c = rope_k(p, t)
    q0, qa, qb = Q[0], Q[1], Q[2]
    qu = fy - k * y[S_U] - c * y[S_DU]
    for i in range(nb):
        bi = p[P_B + i]
        qu += bi * math.sin(y[S_PHI + i]) * y[S_DPHI + i] ** 2
        Q[i] = bi * math.cos(y[S_PHI + i])
    solve_small(nb, M, Q, acc)              # z = M^-1 b
    z0, z1, z2 = acc[0], acc[1], acc[2]
    bz = 0.0
    for i in range(nb):
        bz += Q[i] * acc[i]
    b0, b1, b2 = Q[0], Q[1], Q[2]
    Q[0], Q[1], Q[2] = q0, qa, qb
    solve_small(nb, M, Q, acc)              # x = M^-1 Q
    bx = b0 * acc[0]
    if nb >= 2:
        bx += b1 * acc[1]
    if nb >= 3:
        bx += b2 * acc[2]
    udd = (qu - bx) / (p[P_MTOT] - bz)      # the Schur complement m - b^T M^-1 b > 0
    acc[0] -= z0 * udd
    if nb >= 2:
        acc[1] -= z1 * udd
    if nb >= 3:
        acc[2] -= z2 * udd
    return loss + c * y[S_DU] ** 2, udd


@njit(cache=True, error_model="numpy")
def point_accelerations(p, y, acc, udd, out):
    """(a_y, a_z) of the carrier's centre into out[0:2] and of the passenger
    point into out[2:4], in world axes [m/s^2], from the chain's accelerations
    acc and the grip's u''. A point at levers l_i (and offset e across the last
    body) is at y = u + sum l_i sin(phi_i) + e cos(phi_n),
    z = -sum l_i cos(phi_i) + e sin(phi_n); these are its second derivatives."""
    nb = int(p[P_NB])
    ay = udd
    az = 0.0
    pay = udd
    paz = 0.0
    for i in range(nb):
        c = math.cos(y[S_PHI + i])
        s = math.sin(y[S_PHI + i])
        w2 = y[S_DPHI + i] ** 2
        tan_y = c * acc[i] - s * w2
        tan_z = s * acc[i] + c * w2
        ay += p[P_CAR_A + i] * tan_y
        az += p[P_CAR_A + i] * tan_z
        pay += p[P_PAS_A + i] * tan_y
        paz += p[P_PAS_A + i] * tan_z
        if i == nb - 1:
            e = p[P_PAS_E]
            pay -= e * (s * acc[i] + c * w2)
            paz += e * (c * acc[i] - s * w2)
    out[0] = ay
    out[1] = az
    out[2] = pay
    out[3] = paz


@njit(cache=True, error_model="numpy")
def vehicle_energy(p, y, t=0.0):
    """Transverse kinetic + gravity (from the hanging rest) + joint and rope springs
    (torsion, and the rope's lateral give where it is compliant: t matters
    only where its stiffness follows the grip)."""
    nb = int(p[P_NB])
    T = 0.0
    V = 0.0
    for i in range(nb):
        for j in range(nb):
            T += 0.5 * math.cos(y[S_PHI + i] - y[S_PHI + j]) * p[P_C + 3 * i + j] * y[S_DPHI + i] * y[S_DPHI + j]
        T += 0.5 * p[P_IDIAG + i] * y[S_DPHI + i] ** 2
        V += p[P_GM + i] * (1.0 - math.cos(y[S_PHI + i]))
    for j in range(nb - 1):
        V += 0.5 * p[P_JK + j] * (y[S_PHI + j + 1] - y[S_PHI + j]) ** 2
    V += 0.5 * p[P_ROPE_K] * y[S_PHI] ** 2
    if p[P_RLAT_ON] != 0.0:
        du = y[S_DU]
        T += 0.5 * p[P_MTOT] * du * du
        for i in range(nb):
            T += du * p[P_B + i] * math.cos(y[S_PHI + i]) * y[S_DPHI + i]
        V += 0.5 * rope_k(p, t)[0] * y[S_U] ** 2
    return T + V
