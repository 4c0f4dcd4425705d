"""Trumpet walls and the fixed rail: profiles, closest point and signed gap.

Both profile shapes are stored the same way, as one cubic per segment
(w = a + b u + c u^2 + d u^3, u = xi - xi_j); a polyline has c = d = 0. The
closest point differs: exact projection on each straight segment (vertices
included) for a polyline, a safeguarded Newton iteration for the spline (the
squared distance is strictly convex in xi wherever |w - eta| |w''| < 1, i.e.
within tens of metres of these walls, so its minimum is unique and global).

Geometry is computed in a mirrored side frame (xi, e) with e = sigma * eta,
sigma = +1 left, -1 right, so both sides read "wall e = w(xi), channel below".
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.interpolate import CubicSpline

from .layout import (P_COEF, P_COEF_SIDE, P_LEN, P_NST, P_RAIL,
                     P_SHAPE, P_SHEAVE_R, P_ST, P_WMIN, SHAPE_SPLINE)

# feature codes of a closest point
F_SEGMENT = 0    # interior of a straight segment or a point of the spline
F_VERTEX = 1     # interior polyline station
F_HINGE = 2      # trumpet end at xi = 0 (meets the rail; follows its segment)
F_LIP = 3        # mouth lip: a free end
F_RAIL = 4       # rail interior
F_RAIL_START = 5 # rail end at x = 0 (follows the rail)
F_RAIL_END = 6   # far end of the rail: a free end
RAIL_END_TOL = 1e-9  # [m] the far end acts as a free end only beyond the run's end


def segment_coefficients(shape: str, stations, half_width) -> np.ndarray:
    """(n-1, 4) cubic coefficients of one wall."""
    st = np.asarray(stations, float)
    w = np.asarray(half_width, float)
    n = len(st)
    coef = np.zeros((n - 1, 4))
    if shape == "polyline":
        coef[:, 0] = w[:-1]
        coef[:, 1] = np.diff(w) / np.diff(st)
    else:
        cs = CubicSpline(st, w, bc_type=((1, 0.0), (2, 0.0)))
        # scipy stores c[k, j] for (x - x_j)^(3-k)
        coef[:, 0] = cs.c[3]
        coef[:, 1] = cs.c[2]
        coef[:, 2] = cs.c[1]
        coef[:, 3] = cs.c[0]
    return coef


def wall_samples(shape, stations, w_left, w_right, per_segment=64):
    """Dense samples (xi, w_left(xi), w_right(xi)) for checks and plots."""
    st = np.asarray(stations, float)
    xi = np.unique(np.concatenate([np.linspace(st[j], st[j + 1], per_segment + 1)
                                   for j in range(len(st) - 1)]))
    out = [xi]
    for w in (w_left, w_right):
        c = segment_coefficients(shape, st, w)
        j = np.clip(np.searchsorted(st, xi, side="right") - 1, 0, len(st) - 2)
        u = xi - st[j]
        out.append(c[j, 0] + u * (c[j, 1] + u * (c[j, 2] + u * c[j, 3])))
    return tuple(out)


def wall_minimum(stations, coef) -> float:
    """Exact minimum of a wall w(xi) over [0, length]: per segment, the cubic at
    both ends and at its stationary points inside."""
    st = np.asarray(stations, float)
    best = math.inf
    for j in range(len(st) - 1):
        a, b, c, d = coef[j]
        h = st[j + 1] - st[j]
        cand = [0.0, h]
        if d != 0.0:
            disc = 4.0 * c * c - 12.0 * d * b
            if disc >= 0.0:
                sq = math.sqrt(disc)
                cand += [(-2.0 * c + sq) / (6.0 * d), (-2.0 * c - sq) / (6.0 * d)]
        elif c != 0.0:
            cand.append(-b / (2.0 * c))
        for u in cand:
            if 0.0 <= u <= h:
                best = min(best, a + u * (b + u * (c + u * d)))
    return best


def pack_profile(p: np.ndarray, shape: str, stations, w_left, w_right) -> None:
    n = len(stations)
    p[P_SHAPE] = 1.0 if shape == "spline" else 0.0
    p[P_NST] = n
    p[P_ST:P_ST + n] = stations
    p[P_LEN] = stations[-1]
    for side, w in enumerate((w_left, w_right)):
        c = segment_coefficients(shape, stations, w)
        base = P_COEF + side * P_COEF_SIDE
        p[base:base + 4 * (n - 1)] = c.ravel()
        p[P_WMIN + side] = wall_minimum(stations, c)


# --------------------------------------------------------------------------
# compiled geometry

@njit(cache=True, error_model="numpy", inline="always")
def _seg(p, side, j):
    b = P_COEF + side * P_COEF_SIDE + 4 * j
    return p[b], p[b + 1], p[b + 2], p[b + 3]


@njit(cache=True, error_model="numpy")
def segment_of(p, xi):
    """Index of the profile segment holding xi (clamped)."""
    n = int(p[P_NST])
    j = 0
    while j < n - 2 and xi >= p[P_ST + j + 1]:
        j += 1
    return j


@njit(cache=True, error_model="numpy")
def wall_eval(p, side, xi):
    """w, w', w'' of one wall at xi (clamped to the trumpet)."""
    j = segment_of(p, xi)
    a, b, c, d = _seg(p, side, j)
    u = xi - p[P_ST + j]
    return (a + u * (b + u * (c + u * d)), b + u * (2.0 * c + 3.0 * u * d), 2.0 * c + 6.0 * u * d)


@njit(cache=True, error_model="numpy")
def _trumpet_closest_polyline(p, side, px, pe):
    """Closest point of a polyline wall to (px, pe), side frame.

    Returns (dist, sign, qx, qe, nx, ne, feature): n is the inward normal of the
    feature (sum of the adjacent ones at a vertex, not normalised there)."""
    n = int(p[P_NST])
    best = 1e300
    bq_x = 0.0
    bq_e = 0.0
    bt = 0.0
    bj = 0
    for j in range(n - 1):
        x0 = p[P_ST + j]
        x1 = p[P_ST + j + 1]
        a, b, c, d = _seg(p, side, j)
        e0 = a
        e1 = a + b * (x1 - x0)
        dx = x1 - x0
        de = e1 - e0
        t = ((px - x0) * dx + (pe - e0) * de) / (dx * dx + de * de)
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
        qx = x0 + t * dx
        qe = e0 + t * de
        d2 = (px - qx) ** 2 + (pe - qe) ** 2
        if d2 < best:
            best = d2
            bq_x = qx
            bq_e = qe
            bt = t
            bj = j
    # which feature, and the normal deciding the side
    if bt <= 0.0:
        v = bj
    elif bt >= 1.0:
        v = bj + 1
    else:
        v = -1
    if v == -1:
        feature = F_SEGMENT
        _, b, _, _ = _seg(p, side, bj)
        s = 1.0 / math.sqrt(1.0 + b * b)
        nx, ne = b * s, -s
    elif v == 0:
        feature = F_HINGE
        _, b, _, _ = _seg(p, side, 0)
        s = 1.0 / math.sqrt(1.0 + b * b)
        nx, ne = b * s, -s
    elif v == n - 1:
        feature = F_LIP
        nx, ne = 0.0, -1.0
    else:
        feature = F_VERTEX
        _, b0, _, _ = _seg(p, side, v - 1)
        _, b1, _, _ = _seg(p, side, v)
        s0 = 1.0 / math.sqrt(1.0 + b0 * b0)
        s1 = 1.0 / math.sqrt(1.0 + b1 * b1)
        nx, ne = b0 * s0 + b1 * s1, -s0 - s1
    dist = math.sqrt(best)
    if feature == F_LIP:
        sign = 1.0
    else:
        sign = 1.0 if (px - bq_x) * nx + (pe - bq_e) * ne >= 0.0 else -1.0
    return dist, sign, bq_x, bq_e, nx, ne, feature


@njit(cache=True, error_model="numpy")
def _trumpet_closest_spline(p, side, px, pe):
    L = p[P_LEN]
    xi = min(max(px, 0.0), L)
    for _ in range(30):
        w, w1, w2 = wall_eval(p, side, xi)
        g1 = (xi - px) + (w - pe) * w1
        g2 = 1.0 + w1 * w1 + (w - pe) * w2
        if g2 < 0.5:   # far outside the convex range: plain gradient step
            g2 = 0.5
        new = min(max(xi - g1 / g2, 0.0), L)
        if abs(new - xi) < 1e-14:
            xi = new
            break
        xi = new
    w, w1, w2 = wall_eval(p, side, xi)
    s = 1.0 / math.sqrt(1.0 + w1 * w1)
    nx, ne = w1 * s, -s
    if xi >= L:
        feature = F_LIP
    elif xi <= 0.0:
        feature = F_HINGE
    else:
        feature = F_SEGMENT
    dist = math.sqrt((px - xi) ** 2 + (pe - w) ** 2)
    if feature == F_LIP:
        sign = 1.0
    else:
        sign = 1.0 if (px - xi) * nx + (pe - w) * ne >= 0.0 else -1.0
    return dist, sign, xi, w, nx, ne, feature


@njit(cache=True, error_model="numpy")
def wall_curvature(p, side, xi):
    """Signed curvature of a spline wall (> 0 where it bends away from the channel)."""
    w, w1, w2 = wall_eval(p, side, xi)
    return w2 / (1.0 + w1 * w1) ** 1.5


@njit(cache=True, error_model="numpy")
def side_contact(p, side, X, Y, cT, sT):
    """Closest point of one side (trumpet wall + rail) to the sheave centre.

    X, Y: sheave centre (world); cT, sT: cos, sin of phi_T.
    Returns (gap, nx, ny, qxi, qeta, on_rail, feature, dist):
    gap = signed distance - radius; n (world) the unit normal into the channel
    acting on the sheave; (qxi, qeta) the wall point in the trumpet frame
    (world x, y when on the rail); dist the unsigned centre-wall distance.
    """
    sigma = 1.0 if side == 0 else -1.0
    r = p[P_SHEAVE_R]
    # centre in the trumpet frame, then mirrored to the side frame
    pxi = -X * cT + Y * sT
    peta = X * sT + Y * cT
    pe = sigma * peta
    if p[P_SHAPE] == SHAPE_SPLINE:
        dist, sign, qx, qe, nx, ne, feature = _trumpet_closest_spline(p, side, pxi, pe)
    else:
        dist, sign, qx, qe, nx, ne, feature = _trumpet_closest_polyline(p, side, pxi, pe)
    # the rail: world wall e = w(0), x in [0, rail]
    w0 = p[P_COEF + side * P_COEF_SIDE]
    Lr = p[P_RAIL]
    ye = sigma * Y
    rx = min(max(X, 0.0), Lr)
    rd = math.sqrt((X - rx) ** 2 + (ye - w0) ** 2)
    if rd < dist:   # equally close: the trumpet
        if X > Lr + RAIL_END_TOL:   # the run ends at X = Lr (up to rounding): the rail holds there
            rfeat = F_RAIL_END
            rsign = 1.0
        else:
            rfeat = F_RAIL_START if X <= 0.0 else F_RAIL
            rsign = 1.0 if w0 - ye >= 0.0 else -1.0
        if rd > 0.0:
            ux = (X - rx) / rd * rsign
            ue = (ye - w0) / rd * rsign
        else:
            ux, ue = 0.0, -1.0
        return rsign * rd - r, ux, sigma * ue, rx, sigma * w0, 1, rfeat, rd
    # unit normal in the side frame, then trumpet frame, then world. On a
    # segment interior (or spline point) it is the wall normal itself: equal to
    # (p - q)/dist up to round-off, which dominates as dist -> 0 (radius 0 in
    # rigid contact holds the centre on the wall).
    if feature == F_SEGMENT:
        s = 1.0 / math.sqrt(nx * nx + ne * ne)
        ux = nx * s
        ue = ne * s
    elif dist > 0.0:
        ux = (pxi - qx) / dist * sign
        ue = (pe - qe) / dist * sign
    else:
        s = 1.0 / math.sqrt(nx * nx + ne * ne)
        ux = nx * s
        ue = ne * s
    ueta = sigma * ue
    wx = -cT * ux + sT * ueta
    wy = sT * ux + cT * ueta
    return sign * dist - r, wx, wy, qx, sigma * qe, 0, feature, dist
