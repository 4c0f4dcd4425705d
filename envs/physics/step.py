"""The fixed-step integrator of the compliant model, for one entry or a batch.

One step of length h is a Strang splitting of the vector field:
    A(h/2) B(h) A(h/2)
A is the trumpet damper alone acting on dphi_T (positions frozen), solved
exactly: dphi_T *= exp(-lambda t), lambda = d x_d^2 / I_T. Its work is the
exact kinetic energy it removes. This keeps the step stable over the whole
damper range (lambda reaches ~5e3 1/s, MODEL.md section 10), and books the
damper's work without any splitting leak, since A moves no position.
B is everything else (vehicle, trumpet spring, tyre contact, and the works of
the joint dampers, contact losses and rope drive), integrated with classical
RK4. The scheme is second order; contact onset and polyline stations are
non-smooth points where it is locally first order.

The damper coefficient may follow a first-order actuator lag toward a
command: each substep uses the exact lagged value at its midpoint.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import layout as Lo
from .chain import mass_and_forces, solve_small
from .contact import compliant_sample
from .profile import wall_eval


@njit(cache=True, error_model="numpy")
def rhs(p, t, y, dy, M, Q, acc, cs):
    """Derivatives of the B sub-flow (no trumpet damper)."""
    nb = int(p[Lo.P_NB])
    compliant_sample(p, t, y, cs, True)
    joint_loss = mass_and_forces(p, y, M, Q)
    Q[0] += cs[Lo.C_QPHI1]
    solve_small(nb, M, Q, acc)
    for i in range(3):
        dy[Lo.S_PHI + i] = y[Lo.S_DPHI + i] if i < nb else 0.0
        dy[Lo.S_DPHI + i] = acc[i] if i < nb else 0.0
    dy[Lo.S_PHIT] = y[Lo.S_DPHIT]
    dy[Lo.S_DPHIT] = (-p[Lo.P_KT] * y[Lo.S_PHIT] + cs[Lo.C_QT]) / p[Lo.P_IT]
    dy[Lo.S_WJ] = joint_loss
    dy[Lo.S_WC] = cs[Lo.C_PLOSS]
    dy[Lo.S_WR] = -cs[Lo.C_FX] * p[Lo.P_SPEED]


@njit(cache=True, error_model="numpy")
def damper_flow(p, y, d, h):
    """Exact flow of the trumpet damper alone over h; books its work."""
    lam = d * p[Lo.P_XD2] / p[Lo.P_IT]
    damper_decay(p, y, math.exp(-lam * h))


@njit(cache=True, error_model="numpy")
def damper_decay(p, y, f):
    """damper_flow with its decay factor f = exp(-lambda h) given."""
    v0 = y[Lo.S_DPHIT]
    v1 = v0 * f
    y[Lo.S_DPHIT] = v1
    y[Lo.S_WD] += 0.5 * p[Lo.P_IT] * (v0 * v0 - v1 * v1)


@njit(cache=True, error_model="numpy")
def step(p, t, y, d, h, work):
    """Advance y (in place) from t to t + h at damper coefficient d."""
    M = work[0:9].reshape((3, 3))
    Q = work[9:12]
    acc = work[12:15]
    cs = work[15:15 + Lo.C_SIZE]
    o = 15 + Lo.C_SIZE
    n = Lo.N_ODE
    k1 = work[o:o + n]
    k2 = work[o + n:o + 2 * n]
    k3 = work[o + 2 * n:o + 3 * n]
    k4 = work[o + 3 * n:o + 4 * n]
    yt = work[o + 4 * n:o + 5 * n]
    # both half-steps of the damper share one decay factor
    f = math.exp(-(d * p[Lo.P_XD2] / p[Lo.P_IT]) * (0.5 * h))
    damper_decay(p, y, f)
    rhs(p, t, y, k1, M, Q, acc, cs)
    for i in range(n):
        yt[i] = y[i] + 0.5 * h * k1[i]
    rhs(p, t + 0.5 * h, yt, k2, M, Q, acc, cs)
    for i in range(n):
        yt[i] = y[i] + 0.5 * h * k2[i]
    rhs(p, t + 0.5 * h, yt, k3, M, Q, acc, cs)
    for i in range(n):
        yt[i] = y[i] + h * k3[i]
    rhs(p, t + h, yt, k4, M, Q, acc, cs)
    for i in range(n):
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    damper_decay(p, y, f)


WORK_SIZE = 15 + Lo.C_SIZE + 5 * Lo.N_ODE


@njit(cache=True, error_model="numpy")
def mouth_check(p, t, y):
    """True if the sheave centre is behind a lip as it crosses the mouth line."""
    a = p[Lo.P_SHEAVE_A]
    X = p[Lo.P_X0] + p[Lo.P_SPEED] * t
    Y = a * math.sin(y[Lo.S_PHI])
    cT = math.cos(y[Lo.S_PHIT])
    sT = math.sin(y[Lo.S_PHIT])
    eta = X * sT + Y * cT
    L = p[Lo.P_LEN]
    wl = wall_eval(p, 0, L)[0]
    wr = wall_eval(p, 1, L)[0]
    return eta > wl or eta < -wr


@njit(cache=True, error_model="numpy")
def record(p, t, y, cs, stats, h):
    """Update the running statistics with the contact sample at the end of a step."""
    F = cs[Lo.C_FN]
    Frail = cs[Lo.C_FRAIL]
    Ftr = F - Frail
    if F > stats[Lo.R_PEAK]:
        stats[Lo.R_PEAK] = F
        stats[Lo.R_T_PEAK] = t
    if Ftr > stats[Lo.R_PEAK_TRUMPET]:
        stats[Lo.R_PEAK_TRUMPET] = Ftr
    if Frail > stats[Lo.R_PEAK_RAIL]:
        stats[Lo.R_PEAK_RAIL] = Frail
    if Ftr > 0.0:
        stats[Lo.R_CONTACT_TIME] += h
        stats[Lo.R_IMPULSE] += Ftr * h
        if stats[Lo.R_IN_CONTACT] == 0.0:
            stats[Lo.R_N_CONTACTS] += 1.0
        stats[Lo.R_IN_CONTACT] = 1.0
    else:
        stats[Lo.R_IN_CONTACT] = 0.0
    if Frail > 0.0:
        stats[Lo.R_RAIL_TIME] += h
        stats[Lo.R_RAIL_IMPULSE] += Frail * h
    a = abs(y[Lo.S_PHIT])
    if a > stats[Lo.R_MAX_PHIT]:
        stats[Lo.R_MAX_PHIT] = a
        stats[Lo.R_T_MAX_PHIT] = t
        stats[Lo.R_PHIT_AT_MAX] = y[Lo.S_PHIT]


@njit(cache=True, error_model="numpy")
def lagged(d0, d_cmd, tau, s):
    """Damper coefficient s seconds after d0 under a first-order lag to d_cmd."""
    if tau <= 0.0:
        return d_cmd
    return d_cmd + (d0 - d_cmd) * math.exp(-s / tau)


REFINE = 16   # substeps of a step across which the touching feature changes


@njit(cache=True, error_model="numpy")
def advance(p, t, y, d0, d_cmd, tau, t_stop, h_max, stats, work, last):
    """Advance one entry from t to min(t_stop, t_end) in equal steps <= h_max.

    The damper coefficient starts at d0 and lags toward d_cmd with time
    constant tau (0: ideal). A step across which the touching contact feature
    changes (contact onset or release, a station, the trumpet-rail junction:
    the non-smooth points of the force field) is redone in REFINE substeps.
    Statistics are updated after every (sub)step. ``last`` receives the last
    finite state and its time (index S_SIZE).
    Returns (status, t, d): status OK, MOUTH_OUTSIDE or NONFINITE.
    """
    t_stop = min(t_stop, p[Lo.P_TEND])
    span = t_stop - t
    if span <= 0.0:
        return Lo.OK, t, d0
    n = int(math.ceil(span / h_max - 1e-9))
    if n < 1:
        n = 1
    h = span / n
    cs = work[15:15 + Lo.C_SIZE]
    L = p[Lo.P_LEN]
    t0 = t
    compliant_sample(p, t, y, cs, True)
    sig0 = cs[Lo.C_SIG]
    for k in range(n):
        for i in range(Lo.S_SIZE):
            last[i] = y[i]
        last[Lo.S_SIZE] = t
        tk = t0 + k * h
        xi_before = -(p[Lo.P_X0] + p[Lo.P_SPEED] * tk)
        step(p, tk, y, lagged(d0, d_cmd, tau, (k + 0.5) * h), h, work)
        t = t0 + (k + 1) * h
        compliant_sample(p, t, y, cs, True)
        if cs[Lo.C_SIG] != sig0 and math.isfinite(cs[Lo.C_SIG]):
            for i in range(Lo.S_SIZE):
                y[i] = last[i]
            hs = h / REFINE
            for m in range(REFINE):
                ts = tk + m * hs
                step(p, ts, y, lagged(d0, d_cmd, tau, k * h + (m + 0.5) * hs), hs, work)
                compliant_sample(p, ts + hs, y, cs, True)
                record(p, ts + hs, y, cs, stats, hs)
        else:
            record(p, t, y, cs, stats, h)
        sig0 = cs[Lo.C_SIG]
        for i in range(Lo.S_SIZE):
            if not math.isfinite(y[i]):
                for j in range(Lo.S_SIZE):
                    y[j] = last[j]
                return Lo.NONFINITE, last[Lo.S_SIZE], lagged(d0, d_cmd, tau, k * h)
        xi_after = -(p[Lo.P_X0] + p[Lo.P_SPEED] * t)
        if xi_before > L >= xi_after and mouth_check(p, t, y):
            return Lo.MOUTH_OUTSIDE, t, lagged(d0, d_cmd, tau, (k + 1) * h)
    return Lo.OK, t, lagged(d0, d_cmd, tau, n * h)


@njit(cache=True, error_model="numpy", parallel=True)
def advance_batch(P, T, Y, D0, Dcmd, tau, t_stop, h_max, STATS, WORK, LAST, STATUS):
    """advance() over a batch of entries (rows), each with its own parameters."""
    for b in prange(P.shape[0]):
        st, tb, db = advance(P[b], T[b], Y[b], D0[b], Dcmd[b], tau, t_stop[b], h_max,
                             STATS[b], WORK[b], LAST[b])
        STATUS[b] = st
        T[b] = tb
        D0[b] = db


def new_work(n=None):
    return np.zeros(WORK_SIZE) if n is None else np.zeros((n, WORK_SIZE))
