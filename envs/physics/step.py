"""The compliant integrator, for one entry (a batch is a loop over entries).

Two kinds of step, chosen by what the dynamics need at the step's start:

* **Trumpet untouched** (free flight, or the sheave on the fixed rail). The
  trumpet is then a linear oscillator decoupled from the vehicle
  (I_T phi_T'' + d x_d^2 phi_T' + c x_c^2 phi_T = 0), advanced by its exact
  flow; its damper work is the energy that flow removes. The vehicle (and the
  rail contact) is advanced by classical RK4 with its stages seeing the
  trumpet where its exact flow puts it. The step is limited by the hanger
  chain's and the rail tyre's rates and by ``numerics.max_step``, and shrinks
  to the contact step near a wall (a bound on the gap's closing rate), so no
  touch is stepped over.
* **Trumpet touched**: everything, the damper included, in one RK4 flow
  (splitting the stiff damper from the contact that loads the trumpet was
  the old scheme's error at high damping). The step is limited by the
  damper's rate (h d x_d^2 / I_T <= 1: RK4 is stable to 2.79, but a hard
  hit excites the damper's fast transient), the tyre's contact mode and
  ``numerics.contact_step``. A controller's model may set ``P_ETD`` (never a
  scenario): the trumpet's rate then takes exponential RK4, the damper's
  linear term exact, and the damper's rate limits no step (docs/model.md,
  section 4: 4 to 5 times fewer steps at d_max, less accurate than RK4 at
  the plant's steps by up to 6e-3 on a return).

Non-smooth points (contact onset and release, a clipped tyre force, a
polyline station, the trumpet-rail junction: any change of the contact
signature at a step's end or at one of its stages) are located by bisection
to ``numerics.event_tol`` and stepped across in a step of that width, so no
step integrates across a kink. The mouth crossing and the run's end are known
times and are stepped onto exactly.

Every work of the energy ledger is integrated from its own power. The damper
coefficient follows a first-order actuator lag toward its command, exactly
at every stage time.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import layout as Lo
from .chain import accelerations, mass_and_forces, point_accelerations, rope_k, solve_small
from .contact import compliant_sample, sheave_centre
from .profile import wall_eval

INTEGRATOR_VERSION = 3  # results cached against the physics (the oracle's) key on this
N_STATE = Lo.S_SIZE
DAMPER_LIMIT = 1.0      # h * d x_d^2 / I_T in a trumpet-touched step (stable to 2.79; a
                        # trumpet kicked hard needs the damper's transient resolved)
GAP_SAFETY = 0.5        # a free step closes at most this share of the gap bound
V_MARGIN = 0.05         # [m/s] added to the closing-rate bound
RATE_LIMIT = 0.05       # a touching side's penetration changes by at most this share of
DELTA_SCALE = 1e-3      # [m] (penetration + this) in one step
MAX_BISECT = 60


@njit(cache=True, error_model="numpy")
def lagged(d0, d_cmd, tau, s):
    """Damper coefficient s seconds after d0 under a first-order lag to d_cmd."""
    if tau <= 0.0:
        return d_cmd
    return d_cmd + (d0 - d_cmd) * math.exp(-s / tau)


@njit(cache=True, error_model="numpy")
def rhs(p, t, y, dy, d, coupled, M, Q, acc, cs, sample=True):
    """Time derivatives at (t, y) with damper coefficient d.

    ``coupled``: the trumpet is integrated here (damper and contact moment);
    otherwise its derivatives are 0 (its exact flow is applied by the step).
    ``sample``: False if ``cs`` already holds the contact sample at (t, y)."""
    nb = int(p[Lo.P_NB])
    if sample:
        compliant_sample(p, t, y, cs, True)
    if p[Lo.P_RLAT_ON] == 0.0:      # the rigid rod, written out: the chain's path as fast as before
        joint_loss = mass_and_forces(p, y, M, Q)
        Q[0] += cs[Lo.C_QPHI1]
        solve_small(nb, M, Q, acc)
        udd = 0.0
    else:
        joint_loss, udd = accelerations(p, t, y, cs[Lo.C_QPHI1], cs[Lo.C_FY], M, Q, acc)
    for i in range(3):
        dy[Lo.S_PHI + i] = y[Lo.S_DPHI + i] if i < nb else 0.0
        dy[Lo.S_DPHI + i] = acc[i] if i < nb else 0.0
    dy[Lo.S_U] = y[Lo.S_DU]
    dy[Lo.S_DU] = udd
    if coupled:
        cd = d * p[Lo.P_XD2]
        w = y[Lo.S_DPHIT]
        dy[Lo.S_PHIT] = w
        dy[Lo.S_DPHIT] = (-p[Lo.P_KT] * y[Lo.S_PHIT] - cd * w + cs[Lo.C_QT]) / p[Lo.P_IT]
        dy[Lo.S_WD] = cd * w * w
    else:
        dy[Lo.S_PHIT] = 0.0
        dy[Lo.S_DPHIT] = 0.0
        dy[Lo.S_WD] = 0.0
    dy[Lo.S_WJ] = joint_loss
    dy[Lo.S_WC] = cs[Lo.C_PLOSS]
    dy[Lo.S_WR] = -cs[Lo.C_FX] * p[Lo.P_SPEED]
    if p[Lo.P_RLAT_ON] != 0.0 and p[Lo.P_RLAT_T] != 0.0:
        # carried toward the station's sheave the rope stiffens under the
        # displaced grip: the rope drive's work 1/2 k' u^2 (rheonomic spring)
        dy[Lo.S_WR] += 0.5 * rope_k(p, t)[1] * y[Lo.S_U] ** 2
    dy[Lo.S_IMPT] = cs[Lo.C_FN] - cs[Lo.C_FRAIL]
    dy[Lo.S_IMPR] = cs[Lo.C_FRAIL]


@njit(cache=True, error_model="numpy")
def trumpet_flow(p, phi, w, d, h):
    """Exact flow over h of the free trumpet, I phi'' + c phi' + K phi = 0
    (c = d x_d^2, K = c_spring x_c^2): exp(A h) = e^{mu h} (C I + S (A - mu I)),
    mu = -c / 2I, computed without overflow for any damping."""
    I = p[Lo.P_IT]
    c = d * p[Lo.P_XD2]
    K = p[Lo.P_KT]
    mu = -0.5 * c / I
    disc = mu * mu - K / I
    s = math.sqrt(abs(disc))
    if s * h < 1e-4:            # near critical: series of cosh / cos
        e = math.exp(mu * h)
        C = e * (1.0 + 0.5 * disc * h * h)
        S = e * h * (1.0 + disc * h * h / 6.0)
    elif disc > 0.0:            # overdamped: two real exponentials
        e1 = math.exp((mu + s) * h)
        e2 = math.exp((mu - s) * h)
        C = 0.5 * (e1 + e2)
        S = 0.5 * (e1 - e2) / s
    else:                       # underdamped
        e = math.exp(mu * h)
        C = e * math.cos(s * h)
        S = e * math.sin(s * h) / s
    # A - mu I = [[-mu, 1], [-K/I, -c/I - mu]]
    phi1 = C * phi + S * (-mu * phi + w)
    w1 = C * w + S * (-K / I * phi + (-c / I - mu) * w)
    return phi1, w1


@njit(cache=True, error_model="numpy")
def trumpet_free(p, phi, w, d0, d_cmd, tau, s0, h):
    """The free trumpet from s0 to s0 + h after the lag's start, in substeps
    short against the lag (each at its midpoint's coefficient)."""
    n = 1
    if tau > 0.0 and d0 != d_cmd:
        n = min(int(math.ceil(h / (0.25 * tau))), 64)
        if n < 1:
            n = 1
    hs = h / n
    for m in range(n):
        phi, w = trumpet_flow(p, phi, w, lagged(d0, d_cmd, tau, s0 + (m + 0.5) * hs), hs)
    return phi, w


@njit(cache=True, error_model="numpy")
def etd_weights(z):
    """(phi_1(z/2) / 2, and the weights of exponential RK4's last stage)
    for z = L h: phi_k(z) = sum_j z^j / (j + k)!, the series for small |z|
    (the closed forms cancel there); at z = 0 RK4's 1/2, 1/6, 1/3 / 2, 1/6."""
    if abs(z) < 0.5:
        h1 = p1 = p2 = p3 = 0.0
        f = 1.0                      # 1 / j!
        zj = 1.0
        for j in range(20):
            f_next = f / (j + 1)
            p1 += zj * f_next        # z^j / (j + 1)!
            p2 += zj * f_next / (j + 2)
            p3 += zj * f_next / ((j + 2) * (j + 3))
            h1 += (0.5 * z) ** j * f_next
            f = f_next
            zj *= z
    else:
        e = math.exp(z)
        p1 = (e - 1.0) / z
        p2 = (e - 1.0 - z) / (z * z)
        p3 = (e - 1.0 - z - 0.5 * z * z) / (z * z * z)
        h1 = (math.exp(0.5 * z) - 1.0) / (0.5 * z)
    return 0.5 * h1, p1 - 3.0 * p2 + 4.0 * p3, p2 - 2.0 * p3, 4.0 * p3 - p2


@njit(cache=True, error_model="numpy")
def step(p, t, y, d0, d_cmd, tau, s0, h, coupled, work, sampled=False):
    """Advance y (in place) from t to t + h by one RK4 step; the damper is
    lagged(d0, d_cmd, tau, s0 + elapsed). Returns True if the contact
    signature at any stage or at the end differs from the one at the start.
    ``sampled``: the work's contact sample already is the one at (t, y) (the
    previous step's end); the step leaves the one at its end there."""
    M = work[0:9].reshape((3, 3))
    Q = work[9:12]
    acc = work[12:15]
    cs = work[15:15 + Lo.C_SIZE]
    o = 15 + Lo.C_SIZE
    n = N_STATE
    k1 = work[o:o + n]
    k2 = work[o + n:o + 2 * n]
    k3 = work[o + 2 * n:o + 3 * n]
    k4 = work[o + 3 * n:o + 4 * n]
    yt = work[o + 4 * n:o + 5 * n]
    # the trumpet's exact free flow at the stage times
    pm = wm = p1 = w1 = 0.0
    if not coupled:
        pm, wm = trumpet_free(p, y[Lo.S_PHIT], y[Lo.S_DPHIT], d0, d_cmd, tau, s0, 0.5 * h)
        p1, w1 = trumpet_free(p, pm, wm, d0, d_cmd, tau, s0 + 0.5 * h, 0.5 * h)
    dm = lagged(d0, d_cmd, tau, s0 + 0.5 * h)
    # etd (P_ETD, the trumpet touched): exponential RK4 (Cox & Matthews 2002) on the
    # trumpet's rate w, its linear part L w = -d x_d^2 / I_T w (d at the midpoint)
    # taken exactly, the rest (the lag's change of d included) as RK4 takes it;
    # every other component is RK4's, to which the scheme reduces at L = 0
    etd = coupled and p[Lo.P_ETD] != 0.0
    D = Lo.S_DPHIT
    lam = ew = ew2 = q2 = g1 = g2 = g3 = wa = wb = wc = n1 = n2 = n3 = 0.0
    if etd:
        lam = -dm * p[Lo.P_XD2] / p[Lo.P_IT]
        ew, ew2 = math.exp(lam * h), math.exp(0.5 * lam * h)
        q2, g1, g2, g3 = etd_weights(lam * h)
    rhs(p, t, y, k1, lagged(d0, d_cmd, tau, s0), coupled, M, Q, acc, cs, not sampled)
    # the carrier's accelerations at the step's start, from the stage just
    # evaluated there (each step's start is the last one's end: advance folds
    # them into the peaks, so they cost no second solve)
    point_accelerations(p, y, acc, k1[Lo.S_DU], work[_O_ACC:_O_ACC + 4])
    sig = cs[Lo.C_SIG]
    changed = False
    for i in range(n):
        yt[i] = y[i] + 0.5 * h * k1[i]
    if not coupled:
        yt[Lo.S_PHIT] = pm
        yt[Lo.S_DPHIT] = wm
    if etd:
        n1 = k1[D] - lam * y[D]
        wa = yt[D] = ew2 * y[D] + h * q2 * n1
    rhs(p, t + 0.5 * h, yt, k2, dm, coupled, M, Q, acc, cs)
    changed |= cs[Lo.C_SIG] != sig
    for i in range(n):
        yt[i] = y[i] + 0.5 * h * k2[i]
    if not coupled:
        yt[Lo.S_PHIT] = pm
        yt[Lo.S_DPHIT] = wm
    if etd:
        n2 = k2[D] - lam * wa
        wb = yt[D] = ew2 * y[D] + h * q2 * n2
    rhs(p, t + 0.5 * h, yt, k3, dm, coupled, M, Q, acc, cs)
    changed |= cs[Lo.C_SIG] != sig
    for i in range(n):
        yt[i] = y[i] + h * k3[i]
    if not coupled:
        yt[Lo.S_PHIT] = p1
        yt[Lo.S_DPHIT] = w1
    if etd:
        n3 = k3[D] - lam * wb
        wc = yt[D] = ew2 * wa + h * q2 * (2.0 * n3 - n1)
    rhs(p, t + h, yt, k4, lagged(d0, d_cmd, tau, s0 + h), coupled, M, Q, acc, cs)
    changed |= cs[Lo.C_SIG] != sig
    e0 = 0.0
    if not coupled:
        e0 = 0.5 * p[Lo.P_IT] * y[Lo.S_DPHIT] ** 2 + 0.5 * p[Lo.P_KT] * y[Lo.S_PHIT] ** 2
    w0 = y[D]
    for i in range(n):
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    if etd:
        y[D] = ew * w0 + h * (g1 * n1 + 2.0 * g2 * (n2 + n3) + g3 * (k4[D] - lam * wc))
    if not coupled:
        y[Lo.S_PHIT] = p1
        y[Lo.S_DPHIT] = w1
        # the free trumpet's only loss is its damper
        y[Lo.S_WD] += e0 - (0.5 * p[Lo.P_IT] * w1 * w1 + 0.5 * p[Lo.P_KT] * p1 * p1)
    compliant_sample(p, t + h, y, cs, True)
    changed |= cs[Lo.C_SIG] != sig
    return changed


WORK_SIZE = 15 + Lo.C_SIZE + 5 * N_STATE + N_STATE + 4   # stages, the bisection's saved state,
_O_SAVE = 15 + Lo.C_SIZE + 5 * N_STATE                      # the carrier's accelerations
_O_ACC = _O_SAVE + N_STATE


@njit(cache=True, error_model="numpy")
def mouth_check(p, t, y):
    """True if the sheave centre is behind a lip as it crosses the mouth line."""
    X, Y, _ = sheave_centre(p, t, y)
    cT = math.cos(y[Lo.S_PHIT])
    sT = math.sin(y[Lo.S_PHIT])
    eta = X * sT + Y * cT
    L = p[Lo.P_LEN]
    wl = wall_eval(p, 0, L)[0]
    wr = wall_eval(p, 1, L)[0]
    return eta > wl or eta < -wr


@njit(cache=True, error_model="numpy")
def carrier_accelerations(p, t, y, cs, work, out):
    """(a_y, a_z) of the carrier's centre and of the passenger point into
    out[0:4] at state y with the contact sample cs (work: scratch)."""
    M = work[0:9].reshape((3, 3))
    Q = work[9:12]
    acc = work[12:15]
    udd = 0.0
    if p[Lo.P_RLAT_ON] == 0.0:      # written out as in rhs: through accelerations() simulate()'s
        mass_and_forces(p, y, M, Q)  # rows cost 40 % more (26 against 18 ms for the reference entry)
        Q[0] += cs[Lo.C_QPHI1]
        solve_small(int(p[Lo.P_NB]), M, Q, acc)
    else:
        udd = accelerations(p, t, y, cs[Lo.C_QPHI1], cs[Lo.C_FY], M, Q, acc)[1]
    point_accelerations(p, y, acc, udd, out)


@njit(cache=True, error_model="numpy")
def rows_accelerations(p, T, Y, out):
    """carrier_accelerations at the states Y[k] (times T[k]) into out[k, 0:4]:
    the output rows' in one compiled call."""
    work = np.zeros(WORK_SIZE)
    cs = np.zeros(Lo.C_SIZE)
    for k in range(T.shape[0]):
        compliant_sample(p, T[k], Y[k], cs)
        carrier_accelerations(p, T[k], Y[k], cs, work, out[k])


@njit(cache=True, error_model="numpy")
def fold_accelerations(stats, a4):
    """The running maxima of the carrier's and the passenger point's accelerations."""
    stats[Lo.R_MAX_AY] = max(stats[Lo.R_MAX_AY], abs(a4[0]))
    stats[Lo.R_MAX_AZ] = max(stats[Lo.R_MAX_AZ], abs(a4[1]))
    stats[Lo.R_MAX_AY_P] = max(stats[Lo.R_MAX_AY_P], abs(a4[2]))
    stats[Lo.R_MAX_AZ_P] = max(stats[Lo.R_MAX_AZ_P], abs(a4[3]))
    stats[Lo.R_MAX_A_P] = max(stats[Lo.R_MAX_A_P], math.sqrt(a4[2] * a4[2] + a4[3] * a4[3]))


@njit(cache=True, error_model="numpy")
def record(p, t, y, cs, stats, h):
    """Update the running statistics with the contact sample at the end of a step."""
    F = cs[Lo.C_FN]
    Frail = cs[Lo.C_FRAIL]
    Ftr = F - Frail
    stats[Lo.R_STEPS] += 1.0
    if F > stats[Lo.R_PEAK]:
        stats[Lo.R_PEAK] = F
        stats[Lo.R_T_PEAK] = t
    if Ftr > stats[Lo.R_PEAK_TRUMPET]:
        stats[Lo.R_PEAK_TRUMPET] = Ftr
    if Frail > stats[Lo.R_PEAK_RAIL]:
        stats[Lo.R_PEAK_RAIL] = Frail
    if Ftr > 0.0:
        stats[Lo.R_CONTACT_TIME] += h
        if stats[Lo.R_IN_CONTACT] == 0.0:
            stats[Lo.R_N_CONTACTS] += 1.0
        stats[Lo.R_IN_CONTACT] = 1.0
    else:
        stats[Lo.R_IN_CONTACT] = 0.0
    if Frail > 0.0:
        stats[Lo.R_RAIL_TIME] += h
    # the impulses are integrated with the state (a force pulse is shorter
    # than a few steps: end-point sums of F h would miss a fifth of it)
    stats[Lo.R_IMPULSE] = y[Lo.S_IMPT]
    stats[Lo.R_RAIL_IMPULSE] = y[Lo.S_IMPR]
    a = abs(y[Lo.S_PHIT])
    if a > stats[Lo.R_MAX_PHIT]:
        stats[Lo.R_MAX_PHIT] = a
        stats[Lo.R_T_MAX_PHIT] = t
        stats[Lo.R_PHIT_AT_MAX] = y[Lo.S_PHIT]


@njit(cache=True, error_model="numpy")
def step_size(p, t, y, cs, d0, d_cmd):
    """(h, coupled): the largest step the dynamics allow at this state, times
    numerics.step_scale."""
    h, coupled = _step_rules(p, t, y, cs, d0, d_cmd)
    return h * p[Lo.P_STEP_SCALE], coupled


@njit(cache=True, error_model="numpy")
def _step_rules(p, t, y, cs, d0, d_cmd):
    # a touching side: its penetration changes by a bounded share per step
    # (a fast run into the mouth lip sweeps the contact round the lip)
    h_rate = 1e300
    for side in range(2):
        if cs[Lo.C_GAPL + side] < 0.0:
            h_rate = min(h_rate, p[Lo.P_H_RAIL])
            gdot = abs(cs[Lo.C_GDOTL + side])
            if gdot > 0.0:
                h_rate = min(h_rate, RATE_LIMIT * (DELTA_SCALE - cs[Lo.C_GAPL + side]) / gdot)
    if cs[Lo.C_TRUMPET] != 0.0:
        dmax = max(d0, d_cmd)
        h = min(p[Lo.P_H_CONTACT], h_rate)
        # etd: the damper's term is integrated exactly, its rate no limit
        hd = DAMPER_LIMIT * p[Lo.P_IT] / (dmax * p[Lo.P_XD2]) if dmax > 0.0 and p[Lo.P_ETD] == 0.0 else h
        return min(h, hd), True
    # free trumpet: a step closes at most a share of either side's gap bound;
    # before the mouth line the sheave can run head-on into a lip
    a = p[Lo.P_SHEAVE_A]
    X = p[Lo.P_X0] + p[Lo.P_SPEED] * t
    vx = p[Lo.P_SPEED] * (1.0 if X < -p[Lo.P_LEN] + p[Lo.P_SHEAVE_R] else p[Lo.P_SLOPE])
    v = (abs(a * math.cos(y[Lo.S_PHI]) * y[Lo.S_DPHI]) + vx
         + abs(y[Lo.S_DPHIT]) * (p[Lo.P_LEN] + 1.0) + V_MARGIN)
    if p[Lo.P_RLAT_ON] != 0.0:
        v += abs(y[Lo.S_DU])
    gap = 1e300                 # the nearer of the sides that do not touch
    for side in range(2):
        g = cs[Lo.C_GAPL + side]
        if 0.0 <= g < gap:
            gap = g
    h = min(p[Lo.P_H_FREE], h_rate)
    hg = GAP_SAFETY * gap / v
    if hg < h:
        h = max(hg, min(p[Lo.P_H_CONTACT], h))
    return h, False


@njit(cache=True, error_model="numpy")
def advance(p, t, y, d0, d_cmd, tau, t_stop, stats, work, last):
    """Advance one entry from t to min(t_stop, t_end).

    The damper coefficient starts at d0 and lags toward d_cmd with time
    constant tau (0: ideal). Statistics are updated after every step.
    ``last`` receives the last finite state and its time (index S_SIZE).
    Returns (status, t, d): status OK, MOUTH_OUTSIDE or NONFINITE.
    """
    t_stop = min(t_stop, p[Lo.P_TEND])
    t0 = t
    if t_stop - t <= 0.0:
        return Lo.OK, t, d0
    tol = p[Lo.P_EVENT_TOL]
    cs = work[15:15 + Lo.C_SIZE]
    y0 = work[_O_SAVE:_O_SAVE + N_STATE]
    t_mouth = p[Lo.P_T_MOUTH]
    compliant_sample(p, t, y, cs, True)
    while t < t_stop:
        for i in range(N_STATE):
            last[i] = y[i]
        last[N_STATE] = t
        h, coupled = step_size(p, t, y, cs, d0, d_cmd)
        # the end of this step: the mouth line and t_stop are stepped onto
        # exactly; no sliver is left before t_stop
        t_next = t_stop
        rest = t_stop - t
        if rest > 1.01 * h:
            t_next = t + (h if rest >= 2.0 * h else 0.5 * rest)
        if t < t_mouth < t_next:
            t_next = t_mouth
        h = t_next - t
        s0 = t - t0
        for i in range(N_STATE):
            y0[i] = y[i]
        changed = step(p, t, y, d0, d_cmd, tau, s0, h, coupled, work, True)
        fold_accelerations(stats, work[_O_ACC:_O_ACC + 4])     # at (t, y0)
        if changed and h > tol:
            # a non-smooth point inside: the longest smooth step [0, lo] ...
            stats[Lo.R_EVENTS] += 1.0
            lo = 0.0
            hi = h
            for _ in range(MAX_BISECT):
                if hi - lo <= tol:
                    break
                mid = 0.5 * (lo + hi)
                for i in range(N_STATE):
                    y[i] = y0[i]
                if step(p, t, y, d0, d_cmd, tau, s0, mid, coupled, work):
                    hi = mid
                else:
                    lo = mid
            for i in range(N_STATE):
                y[i] = y0[i]
            if lo > 0.0:
                step(p, t, y, d0, d_cmd, tau, s0, lo, coupled, work)
                record(p, t + lo, y, cs, stats, lo)
            # ... then across it in one short step with everything coupled
            step(p, t + lo, y, d0, d_cmd, tau, s0 + lo, hi - lo, True, work)
            fold_accelerations(stats, work[_O_ACC:_O_ACC + 4])     # at t + lo
            if hi < h:
                t_next = t + hi
            h = hi - lo
        t = t_next
        record(p, t, y, cs, stats, h)
        for i in range(N_STATE):
            if not math.isfinite(y[i]):
                for j in range(N_STATE):
                    y[j] = last[j]
                return Lo.NONFINITE, last[N_STATE], lagged(d0, d_cmd, tau, last[N_STATE] - t0)
        if t == t_mouth and mouth_check(p, t, y):
            end_accelerations(p, t, y, cs, stats, work)
            return Lo.MOUTH_OUTSIDE, t, lagged(d0, d_cmd, tau, t - t0)
    end_accelerations(p, t, y, cs, stats, work)
    return Lo.OK, t, lagged(d0, d_cmd, tau, t - t0)


@njit(cache=True, error_model="numpy")
def end_accelerations(p, t, y, cs, stats, work):
    """Fold in the accelerations at the end state (no step starts there yet);
    cs: the contact sample there, as the last step left it. They stay in
    work[WORK_SIZE - 4:] (the environment's info reads them there)."""
    a4 = work[_O_ACC:_O_ACC + 4]
    carrier_accelerations(p, t, y, cs, work, a4)
    fold_accelerations(stats, a4)


def new_work(n=None):
    return np.zeros(WORK_SIZE) if n is None else np.zeros((n, WORK_SIZE))
