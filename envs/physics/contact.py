"""Sheave-wall contact (docs/model.md, section 7).

The compliant law F_N = max(0, k delta + c ddelta) on each touching side, with
the generalized forces it exerts on phi_1 and phi_T, its power losses and the
tyre's spring energy. The gap rate is the relative normal velocity of the
sheave centre and the wall's material point (exact for the signed distance).
The rigid mode (reference.py) uses the same geometry and kinematics.
"""
from __future__ import annotations

import math

from numba import njit

from .layout import (C_ECON, C_FL, C_FN, C_FRAIL, C_FX, C_FY, C_GAPL, C_GDOTL,
                     C_PLOSS, C_QPHI1, C_QT, C_SIG, C_TRUMPET, P_CC, P_COEF, P_COEF_SIDE,
                     P_K, P_RLAT_ON, P_SHAPE, P_SHEAVE_A, P_SHEAVE_R, P_SPEED, P_WMIN, P_X0,
                     S_DPHI, S_DPHIT, S_DU, S_PHI, S_PHIT, S_U, SHAPE_SPLINE)
from .profile import segment_of, side_contact


@njit(cache=True, error_model="numpy")
def sheave_centre(p, t, y):
    """(X, Y, dY) of the sheave centre: X prescribed by the rope; Y carried
    sideways by the grip's give on a compliant rope (read only then: the
    rigid mode's state has no u slots)."""
    a = p[P_SHEAVE_A]
    X = p[P_X0] + p[P_SPEED] * t
    if p[P_RLAT_ON] != 0.0:
        return X, y[S_U] + a * math.sin(y[S_PHI]), y[S_DU] + a * math.cos(y[S_PHI]) * y[S_DPHI]
    return X, a * math.sin(y[S_PHI]), a * math.cos(y[S_PHI]) * y[S_DPHI]


@njit(cache=True, error_model="numpy")
def contact_jacobian(p, y, nx, ny, qxi, qeta, on_rail):
    """(J_phi1, J_T): the gap rate is speed*n_x + J_phi1 dphi_1 + J_T dphi_T,
    and J^T F_N is the generalized contact force."""
    j1 = ny * p[P_SHEAVE_A] * math.cos(y[S_PHI])
    if on_rail:
        return j1, 0.0
    cT = math.cos(y[S_PHIT])
    sT = math.sin(y[S_PHIT])
    # wall point velocity per unit dphi_T (docs/model.md, section 1)
    vx = qxi * sT + qeta * cT
    vy = qxi * cT - qeta * sT
    return j1, -(nx * vx + ny * vy)


CULL_MARGIN = 1e-9   # [m] a side is culled only when its gap is surely above this


@njit(cache=True, error_model="numpy")
def far_bound(p, side, X, Y, cT, sT):
    """A lower bound of one side's gap, exact and cheap: the trumpet wall lies
    in the half-plane e >= w_min (side frame) and the rail on e = w(0), so a
    centre below both is at least that far from the side's boundary."""
    sigma = 1.0 if side == 0 else -1.0
    pe = sigma * (X * sT + Y * cT)
    lb_t = p[P_WMIN + side] - pe
    lb_r = p[P_COEF + side * P_COEF_SIDE] - sigma * Y
    return min(lb_t, lb_r) - p[P_SHEAVE_R]


@njit(cache=True, error_model="numpy")
def compliant_sample(p, t, y, out, cull=False):
    """Contact forces of the compliant model at (t, y), written into ``out``.

    With ``cull`` a side whose gap is bounded away from 0 (far_bound) skips the
    closest-point search: its forces are the same (0), and its gap entry holds
    that lower bound instead of the exact gap. The integrator culls; anything
    that reports gaps does not."""
    X, Y, dY = sheave_centre(p, t, y)
    cT = math.cos(y[S_PHIT])
    sT = math.sin(y[S_PHIT])
    a = p[P_SHEAVE_A]
    c1 = math.cos(y[S_PHI])
    k = p[P_K]
    c = p[P_CC]
    speed = p[P_SPEED]
    for i in range(out.shape[0]):
        out[i] = 0.0
    for side in range(2):
        if cull:
            lb = far_bound(p, side, X, Y, cT, sT)
            if lb > CULL_MARGIN:
                out[C_GAPL + side] = lb
                continue
        gap, nx, ny, qxi, qeta, on_rail, feature, dist = side_contact(p, side, X, Y, cT, sT)
        out[C_GAPL + side] = gap
        if gap >= 0.0:
            continue
        # Which feature touches: the integrator locates the instants where this
        # changes (the non-smooth points of the force field). A spline is C2
        # across its stations, so its segment index does not count.
        seg = 0 if on_rail or p[P_SHAPE] == SHAPE_SPLINE else segment_of(p, qxi)
        code = 1.0 + on_rail + 2.0 * feature + 16.0 * seg
        if not on_rail:
            out[C_TRUMPET] = 1.0
        # contact_jacobian, with the cosines and sines already at hand
        j1 = ny * a * c1
        if on_rail:
            jT = 0.0
        else:
            jT = -(nx * (qxi * sT + qeta * cT) + ny * (qxi * cT - qeta * sT))
        gdot = speed * nx + j1 * y[S_DPHI] + jT * y[S_DPHIT]
        if p[P_RLAT_ON] != 0.0:     # the grip's own sideways motion
            gdot += ny * y[S_DU]
        out[C_GDOTL + side] = gdot
        delta = -gap
        ddelta = -gdot
        F = k * delta + c * ddelta
        if F < 0.0:     # the tyre would pull: clipped to 0 (a kink, located too)
            F = 0.0
            code += 256.0
        out[C_SIG] += code * (1.0 if side == 0 else 512.0)
        out[C_FN] += F
        out[C_FL + side] += F
        if on_rail:
            out[C_FRAIL] += F
        out[C_FX] += F * nx
        out[C_FY] += F * ny
        out[C_QPHI1] += F * j1
        out[C_QT] += F * jT
        out[C_ECON] += 0.5 * k * delta * delta
        out[C_PLOSS] += (F - k * delta) * ddelta
