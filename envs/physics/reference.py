"""The rigid-contact reference: event-driven integration (docs/model.md, section 7).

Method (the study's): SciPy ``solve_ivp`` (DOP853, ``numerics.rtol`` /
``numerics.atol``) on the smooth motion of one *mode*, the set of sides in
persistent contact together with the geometric feature each one touches
(segment, station, lip, hinge end, rail, rail end: the ``side_contact``
feature and segment). Modes end at events; at each event the contact state is
resolved afresh and a new mode starts.

* Free sides: event ``gap = 0`` crossed downward (impact).
* Contact sides: the gap is held at 0 by the constraint force, obtained from
  the acceleration-level condition gddot = J a + b = 0 (bilateral within a
  mode); events where that force crosses 0 downward (separation) and where the
  touching feature changes (a station crossed, rolling onto / off a vertex or
  an end, trumpet <-> rail).
* Mouth (t = approach / speed): ``step.mouth_check``, as in compliant mode.
* End: t_end (sheave at x = rail_length).

Resolution at an event (``_Run.resolve``), with the contact geometry probed
``PROBE_DT`` after the event (so that a feature that has just changed, or a
normal that jumps at a polyline station with radius 0, is the new one):
1. Impacts: over the sides with gap <= ``GAP_TOL``, the velocity LCP
   w = G P + (1 + e_i) gdot_i-, P >= 0, w >= 0, P.w = 0, G = J M^-1 J^T over
   the generalized velocities [dphi (nb), dphi_T] (chain M, trumpet inertia).
   One side: Newton's law gdot+ = -e gdot-, P = -(1 + e) m_eff gdot-.
   Closings slower than max(``numerics.plastic_speed``, ``VEL_TOL``) are
   plastic (e = 0), which ends any bouncing sequence.
2. Persistent contact: over the sides with gap <= GAP_TOL and
   |gdot+| <= VEL_TOL, the acceleration LCP F >= 0, gddot = G F + g0 >= 0,
   F.gddot = 0; sides with F > 0 are the new mode's contact sides.
A side whose closing rate is positive after a feature change separates
without any force event (radius 0 at a convex polyline station): the force
steps to 0 there, as in the study.

Velocity-dependent part of gddot (``gap_acceleration``): in the trumpet frame
p = R(phi_T) P, R = [[-c, s], [s, c]], R' = [[s, c], [c, -s]], R'' = -R,
P = (X, a sin phi_1):
    gddot = n_T . (R P'' + 2 R' P' dphi_T - R P dphi_T^2 + R' P ddphi_T)
            + kappa_eff (p' . t_T)^2,
kappa_eff = kappa / (1 + kappa D) on a spline wall (kappa > 0 bending away
from the channel), 1/D on a point feature (station, lip, ends), 0 on straight
segments and the rail interior; on the rail R = I and the dphi_T terms vanish.
Its acceleration-linear part is the ``contact_jacobian`` J (tests check both).

Tolerances and drift control:
* event times: solve_ivp's root finder (brentq, 4 machine epsilons in t);
  a feature change is located on a step function of the signature, which
  brentq brackets to the same precision;
* ``PROBE_DT`` = 1e-9 s; ``GAP_TOL`` = 1e-8 m (a side this close counts as
  touching at an event); ``VEL_TOL`` = 1e-7 m/s (a side this slow counts as
  resting); ``GAP_EPS`` = 1e-12 m: a free side's impact event fires at
  gap = min(gap at mode start, 0) - GAP_EPS, so that a side that has just
  separated tangentially (gap ~ 0, gdot ~ 0) cannot re-trigger on round-off;
* drift: inside a mode only gddot = 0 is imposed, so gap and gdot drift by
  the integration error (below 1e-12 m over a contact at the default
  tolerances). At every mode start the contact sides are projected back onto
  gap = 0 (Newton in the metric of M; this also removes the GAP_EPS an impact
  is detected late by) and gdot = 0 (an impulse, booked in the ledger like an
  impact impulse). The position projection is not booked: its energy change,
  summed over a run, is below 1e-10 of the initial vehicle energy on the test
  entries (``RunResult.diagnostics``).

Geometry: ``rigid_contact`` is ``profile.side_contact`` except behind the
trumpet's hinge end (see its docstring): there the sign rule of docs/model.md, section 7, makes the
signed gap jump inside the channel, which a rigid contact cannot pass.

Results: the RunResult of compliant mode (docs/model.md, section 9: columns, extras, summary;
peaks over every integration step and at every mode start, i.e. right after
each impact), plus an ``impulse`` column (cumulative integral of F_N dt plus
impact impulses, trumpet and rail), ``impacts`` as (t, side, impulse,
on_rail), ``events`` (impacts with gdot-, m_eff and e; contact starts;
separations with their cause, 'force' or 'feature', and the force just
before) and ``diagnostics``. Summary ``impulse`` (trumpet) and
``rail_impulse`` include the impact impulses; ``n_contacts`` counts trumpet
contact phases, an impact with immediate rebound or separation included.

Energy ledger: W_damper, W_joints, W_rope integrated from their powers as ODE
states (plus the trumpet and rail impulse integrals); at an impact each side
books 0.5 P_i (gdot_i- + gdot_i+) into W_contact (= 0.5 (1 - e^2) m_eff
gdot-^2 for one side: the contact force's power integrated over the impact
along the straight impulse path) and -P_i n_x,i speed into W_rope.
E_contact = 0.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from . import layout as Lo
from .chain import mass_and_forces, point_accelerations, solve_small, vehicle_energy
from .contact import contact_jacobian, sheave_centre
from .ledger import trumpet_energy
from .pack import initial_state, pack
from .params import Scenario
from .profile import (F_HINGE, F_LIP, F_RAIL_END, F_RAIL_START, F_SEGMENT,
                      F_VERTEX, segment_of, side_contact, wall_curvature)
from .run import (ACCELERATION_COLUMNS, COLUMNS, EXTRA_COLUMNS, LOAD_COLUMNS, RunResult,
                  SimulationError, output_times, raise_status, state_text, summarize)
from .step import mouth_check

PROBE_DT = 1e-9
GAP_TOL = 1e-8
VEL_TOL = 1e-7
GAP_EPS = 1e-12
MAX_EVENTS = 100000
MAX_STALLED = 50        # consecutive events without progress in t

# ODE state: the S_* layout plus the impulse integrals of the contact forces
Z_ITR = Lo.S_IMPT       # integral of the trumpet's F_N dt
Z_IRAIL = Lo.S_IMPR      # integral of the rail's F_N dt
Z_SIZE = Lo.S_CORE     # no rope slots: the rigid mode holds the rope rigid (and solve_ivp's
                       # error norm, an RMS over the state, would change with its length)

# contact information of one side (contact_info)
G_GAP, G_NX, G_NY, G_QXI, G_QETA, G_RAIL, G_FEAT, G_DIST, G_J1, G_JT, G_SIG, G_MEFF = range(12)
G_SIZE = 12

# columns of rows_kernel
K_FN, K_FX, K_FY, K_FL, K_FR, K_FRAIL, K_GAPL, K_GAPR, K_EV, K_ET, K_YS, K_X = range(12)
K_AY, K_AZ, K_AYP, K_AZP = range(12, 16)   # the carrier's and the passenger point's accelerations
K_SIZE = 16


# --------------------------------------------------------------------------
# compiled kinematics and dynamics

@njit(cache=True)
def signature(p, on_rail, feature, qxi):
    """Which feature of a side touches; a change ends the mode. Polyline
    stations split the wall (normal/curvature jump there); spline segments
    join with continuous curvature and are not split."""
    seg = 0
    if on_rail == 0 and p[Lo.P_SHAPE] != Lo.SHAPE_SPLINE:
        seg = segment_of(p, qxi)
    return 1.0 + on_rail + 2.0 * feature + 16.0 * seg


@njit(cache=True)
def rigid_contact(p, side, X, Y, cT, sT):
    """``side_contact`` with one change at the trumpet's hinge end (F_HINGE).

    docs/model.md, section 7, lets that end's side follow the adjacent segment's normal, also
    for centres beyond it; there the signed gap jumps from +d to -d across
    the extension of the first segment (d the distance to the end), inside
    the channel, in the sliver between the rotated trumpet's end and the rail.
    A sheave rolling off the trumpet, pressed outward, enters that sliver; the
    compliant tyre barely notices (nanoseconds), but a rigid contact would have
    to stop the rope's x-motion there (an impact with gdot = -speed). Here a
    centre beyond the hinge end counts as in front of it (positive gap, the
    normal from the end to the centre), as for a free end.
    """
    gap, nx, ny, qxi, qeta, on_rail, feature, dist = side_contact(p, side, X, Y, cT, sT)
    if feature == F_HINGE and on_rail == 0 and gap < -p[Lo.P_SHEAVE_R]:
        gap = dist - p[Lo.P_SHEAVE_R]
        nx = -nx
        ny = -ny
    return gap, nx, ny, qxi, qeta, on_rail, feature, dist


@njit(cache=True)
def _kappa_eff(p, side, on_rail, feature, D, qxi):
    """Curvature of the centre's path about the touching feature, at signed
    distance D = gap + radius along the inward normal (D = radius in contact)."""
    if feature == F_VERTEX or feature == F_LIP or feature == F_HINGE \
            or feature == F_RAIL_START or feature == F_RAIL_END:
        # a point: the centre turns around it at radius D (none when D = 0,
        # radius 0 exactly on a station: an instant, resolved as an event)
        return 1.0 / D if abs(D) > 1e-12 else 0.0
    if on_rail == 0 and feature == F_SEGMENT and p[Lo.P_SHAPE] == Lo.SHAPE_SPLINE:
        k = wall_curvature(p, side, qxi)
        return k / (1.0 + k * D)
    return 0.0


@njit(cache=True)
def _gddot(p, t, y, side, acc1, accT, nx, ny, on_rail, feature, D, qxi):
    a = p[Lo.P_SHEAVE_A]
    X = p[Lo.P_X0] + p[Lo.P_SPEED] * t
    s1 = math.sin(y[Lo.S_PHI])
    c1 = math.cos(y[Lo.S_PHI])
    w1 = y[Lo.S_DPHI]
    Py = a * s1
    Pdx = p[Lo.P_SPEED]
    Pdy = a * c1 * w1
    Pax = 0.0
    Pay = a * c1 * acc1 - a * s1 * w1 * w1
    if on_rail:
        ntx, nty = nx, ny
        pdx, pdy = Pdx, Pdy
        pax, pay = Pax, Pay
    else:
        c = math.cos(y[Lo.S_PHIT])
        s = math.sin(y[Lo.S_PHIT])
        w = y[Lo.S_DPHIT]
        # R = [[-c, s], [s, c]] (its own inverse), R' = [[s, c], [c, -s]]
        ntx = -c * nx + s * ny
        nty = s * nx + c * ny
        pdx = (-c * Pdx + s * Pdy) + (s * X + c * Py) * w
        pdy = (s * Pdx + c * Pdy) + (c * X - s * Py) * w
        pax = ((-c * Pax + s * Pay) + 2.0 * (s * Pdx + c * Pdy) * w
               - (-c * X + s * Py) * w * w + (s * X + c * Py) * accT)
        pay = ((s * Pax + c * Pay) + 2.0 * (c * Pdx - s * Pdy) * w
               - (s * X + c * Py) * w * w + (c * X - s * Py) * accT)
    ke = _kappa_eff(p, side, on_rail, feature, D, qxi)
    pn = ntx * pdx + nty * pdy
    tang2 = pdx * pdx + pdy * pdy - pn * pn
    return ntx * pax + nty * pay + ke * tang2


@njit(cache=True)
def gap_acceleration(p, t, y, side, acc1, accT):
    """gddot of one side for the accelerations (ddphi_1, ddphi_T), at (t, y),
    on the feature side_contact finds there."""
    X, Y, _ = sheave_centre(p, t, y)
    gap, nx, ny, qxi, qeta, on_rail, feature, dist = rigid_contact(
        p, side, X, Y, math.cos(y[Lo.S_PHIT]), math.sin(y[Lo.S_PHIT]))
    return _gddot(p, t, y, side, acc1, accT, nx, ny, on_rail, feature, gap + p[Lo.P_SHEAVE_R], qxi)


@njit(cache=True)
def gap_rate(p, t, y, side):
    """(gap, gdot) of one side: gdot = speed n_x + J v."""
    X, Y, _ = sheave_centre(p, t, y)
    gap, nx, ny, qxi, qeta, on_rail, feature, dist = rigid_contact(
        p, side, X, Y, math.cos(y[Lo.S_PHIT]), math.sin(y[Lo.S_PHIT]))
    j1, jT = contact_jacobian(p, y, nx, ny, qxi, qeta, on_rail)
    return gap, p[Lo.P_SPEED] * nx + j1 * y[Lo.S_DPHI] + jT * y[Lo.S_DPHIT]


@njit(cache=True)
def free_dynamics(p, y, acc, u):
    """Contact-free accelerations: acc[0:nb] the chain, returns (ddphi_T,
    joint-damper power); u = M^-1 e_1, the chain's response to a unit
    generalized force on phi_1 (the only coordinate the sheave acts on)."""
    nb = int(p[Lo.P_NB])
    M = np.empty((3, 3))
    Q = np.zeros(3)
    e1 = np.zeros(3)
    e1[0] = 1.0
    loss = mass_and_forces(p, y, M, Q)
    for i in range(3):
        acc[i] = 0.0
        u[i] = 0.0
    solve_small(nb, M, Q, acc)
    solve_small(nb, M, e1, u)
    aT = (-p[Lo.P_KT] * y[Lo.S_PHIT] - p[Lo.P_D] * p[Lo.P_XD2] * y[Lo.S_DPHIT]) / p[Lo.P_IT]
    return aT, loss


@njit(cache=True)
def contact_info(p, t, y, side, g):
    """Geometry, Jacobian, signature and effective mass of one side at (t, y)."""
    X, Y, _ = sheave_centre(p, t, y)
    gap, nx, ny, qxi, qeta, on_rail, feature, dist = rigid_contact(
        p, side, X, Y, math.cos(y[Lo.S_PHIT]), math.sin(y[Lo.S_PHIT]))
    j1, jT = contact_jacobian(p, y, nx, ny, qxi, qeta, on_rail)
    acc = np.zeros(3)
    u = np.zeros(3)
    free_dynamics(p, y, acc, u)
    g[G_GAP] = gap
    g[G_NX] = nx
    g[G_NY] = ny
    g[G_QXI] = qxi
    g[G_QETA] = qeta
    g[G_RAIL] = on_rail
    g[G_FEAT] = feature
    g[G_DIST] = dist
    g[G_J1] = j1
    g[G_JT] = jT
    g[G_SIG] = signature(p, on_rail, feature, qxi)
    g[G_MEFF] = 1.0 / (j1 * j1 * u[0] + jT * jT / p[Lo.P_IT])


@njit(cache=True)
def rigid_rhs(p, t, z, act, sigs, dz, cs):
    """Derivatives of the ODE state in a mode (``act[side]`` 1: in contact on
    the feature with signature ``sigs[side]``); contact forces into cs (C_*).

    The constraint forces solve gddot = 0 on the contact sides (bilateral: a
    negative value is what the separation event looks for). A side whose
    feature has changed is left free: the event there ends the step.
    """
    nb = int(p[Lo.P_NB])
    acc = np.zeros(3)
    u = np.zeros(3)
    aT, loss = free_dynamics(p, z, acc, u)
    IT = p[Lo.P_IT]
    speed = p[Lo.P_SPEED]
    for i in range(cs.shape[0]):
        cs[i] = 0.0
    X, Y, _ = sheave_centre(p, t, z)
    cT = math.cos(z[Lo.S_PHIT])
    sT = math.sin(z[Lo.S_PHIT])
    n = 0
    sd = np.zeros(2, np.int64)
    J1 = np.zeros(2)
    JT = np.zeros(2)
    B = np.zeros(2)
    NX = np.zeros(2)
    NY = np.zeros(2)
    RL = np.zeros(2)
    for side in range(2):
        gap, nx, ny, qxi, qeta, on_rail, feature, dist = rigid_contact(p, side, X, Y, cT, sT)
        cs[Lo.C_GAPL + side] = gap
        if act[side] == 0 or signature(p, on_rail, feature, qxi) != sigs[side]:
            continue
        j1, jT = contact_jacobian(p, z, nx, ny, qxi, qeta, on_rail)
        sd[n] = side
        J1[n] = j1
        JT[n] = jT
        B[n] = j1 * acc[0] + jT * aT + _gddot(p, t, z, side, 0.0, 0.0, nx, ny, on_rail, feature, gap + p[Lo.P_SHEAVE_R], qxi)
        NX[n] = nx
        NY[n] = ny
        RL[n] = on_rail
        n += 1
    F = np.zeros(2)
    if n == 1:
        F[0] = -B[0] / (J1[0] * J1[0] * u[0] + JT[0] * JT[0] / IT)
    elif n == 2:
        g00 = J1[0] * J1[0] * u[0] + JT[0] * JT[0] / IT
        g11 = J1[1] * J1[1] * u[0] + JT[1] * JT[1] / IT
        g01 = J1[0] * J1[1] * u[0] + JT[0] * JT[1] / IT
        det = g00 * g11 - g01 * g01
        if det <= 1e-12 * g00 * g11:   # parallel constraints: least-norm split
            reg = 1e-9 * (g00 + g11)
            g00 += reg
            g11 += reg
            det = g00 * g11 - g01 * g01
        F[0] = (-g11 * B[0] + g01 * B[1]) / det
        F[1] = (g01 * B[0] - g00 * B[1]) / det
    q1 = 0.0
    for k in range(n):
        q1 += F[k] * J1[k]
        aT += F[k] * JT[k] / IT
        cs[Lo.C_FN] += F[k]
        cs[Lo.C_FL + sd[k]] += F[k]
        cs[Lo.C_FX] += F[k] * NX[k]
        cs[Lo.C_FY] += F[k] * NY[k]
        cs[Lo.C_QT] += F[k] * JT[k]
        if RL[k] != 0.0:
            cs[Lo.C_FRAIL] += F[k]
    cs[Lo.C_QPHI1] = q1
    for i in range(3):
        dz[Lo.S_PHI + i] = z[Lo.S_DPHI + i] if i < nb else 0.0
        dz[Lo.S_DPHI + i] = acc[i] + u[i] * q1 if i < nb else 0.0
    dz[Lo.S_PHIT] = z[Lo.S_DPHIT]
    dz[Lo.S_DPHIT] = aT
    dz[Lo.S_WJ] = loss
    dz[Lo.S_WC] = 0.0
    dz[Lo.S_WR] = -cs[Lo.C_FX] * speed
    dz[Lo.S_WD] = p[Lo.P_D] * p[Lo.P_XD2] * z[Lo.S_DPHIT] ** 2
    dz[Z_ITR] = cs[Lo.C_FN] - cs[Lo.C_FRAIL]
    dz[Z_IRAIL] = cs[Lo.C_FRAIL]


@njit(cache=True)
def rows_kernel(p, T, Z, act, sigs, out):
    """Forces, gaps and energies at the times T (states Z[:, k]) of one mode."""
    cs = np.zeros(Lo.C_SIZE)
    dz = np.zeros(Z_SIZE)
    z = np.zeros(Z_SIZE)
    a4 = np.zeros(4)
    for k in range(T.shape[0]):
        for i in range(Z_SIZE):
            z[i] = Z[i, k]
        rigid_rhs(p, T[k], z, act, sigs, dz, cs)
        out[k, K_FN] = cs[Lo.C_FN]
        out[k, K_FX] = cs[Lo.C_FX]
        out[k, K_FY] = cs[Lo.C_FY]
        out[k, K_FL] = cs[Lo.C_FL]
        out[k, K_FR] = cs[Lo.C_FR]
        out[k, K_FRAIL] = cs[Lo.C_FRAIL]
        out[k, K_GAPL] = cs[Lo.C_GAPL]
        out[k, K_GAPR] = cs[Lo.C_GAPR]
        out[k, K_EV] = vehicle_energy(p, z)
        out[k, K_ET] = trumpet_energy(p, z)
        X, Y, _ = sheave_centre(p, T[k], z)
        out[k, K_YS] = Y
        out[k, K_X] = X
        point_accelerations(p, z, dz[Lo.S_DPHI:Lo.S_DPHI + 3], 0.0, a4)
        out[k, K_AY] = a4[0]
        out[k, K_AZ] = a4[1]
        out[k, K_AYP] = a4[2]
        out[k, K_AZP] = a4[3]


# --------------------------------------------------------------------------
# small LCP (1 or 2 unknowns), by enumeration of the active sets

def lcp_small(G: np.ndarray, q: np.ndarray) -> np.ndarray:
    """x >= 0 with w = G x + q >= 0 and x.w = 0, for G 1x1 or 2x2 positive
    (semi-)definite. Enumerates the active sets, smallest first."""
    n = len(q)
    scale = max(1.0, float(np.max(np.abs(q))))
    tol = 1e-12 * scale
    if n == 0:
        return np.zeros(0)
    subsets = [()] + [(i,) for i in range(n)] + ([(0, 1)] if n == 2 else [])
    best, best_viol = None, math.inf
    for S in subsets:
        x = np.zeros(n)
        if S:
            idx = list(S)
            Gs = G[np.ix_(idx, idx)]
            if len(idx) == 2 and abs(np.linalg.det(Gs)) <= 1e-12 * Gs[0, 0] * Gs[1, 1]:
                continue
            x[idx] = np.linalg.solve(Gs, -q[idx])
        w = G @ x + q
        viol = max(0.0, -float(x.min()), -float(w.min()))
        if viol <= tol:
            return np.maximum(x, 0.0)
        if viol < best_viol:
            best, best_viol = x, viol
    return np.maximum(best, 0.0)


# --------------------------------------------------------------------------

class _Event:
    """A solve_ivp event: a callable with ``terminal`` and ``direction``."""

    def __init__(self, f, kind, side):
        self.f = f
        self.kind = kind
        self.side = side
        self.terminal = True
        self.direction = -1.0

    def __call__(self, t, z):
        return self.f(t, z)


def fold_loads(stats, ay, az, ayp, azp) -> None:
    """The running maxima of the carrier's and the passenger point's
    accelerations over arrays of them (step.fold_accelerations, one sample)."""
    for slot, v in ((Lo.R_MAX_AY, ay), (Lo.R_MAX_AZ, az), (Lo.R_MAX_AY_P, ayp), (Lo.R_MAX_AZ_P, azp)):
        stats[slot] = max(stats[slot], float(np.abs(v).max()))
    stats[Lo.R_MAX_A_P] = max(stats[Lo.R_MAX_A_P], float(np.hypot(ayp, azp).max()))


class _Run:
    def __init__(self, s: Scenario):
        self.s = s
        self.p = pack(s)
        num = s.data["numerics"]
        self.rtol = num["rtol"]
        self.atol = num["atol"]
        self.v_plastic = max(num["plastic_speed"], VEL_TOL)
        self.e = self.p[Lo.P_E]
        self.nb = s.nbodies
        self.act = np.zeros(2, np.int64)
        self.sigs = np.zeros(2)
        self.cs = np.zeros(Lo.C_SIZE)
        self.impacts = []          # (t, side, impulse, on_rail)
        self.events = []           # dicts: t, kind, side, ...
        self.imp_trumpet = 0.0     # impact impulses (the integrals are ODE states)
        self.imp_rail = 0.0
        self.n_contacts = 0
        self.trumpet_touching = False
        self.nonfinite = False
        self.max_drift = 0.0           # largest |gap| projected away at a mode start
        self.projection_energy = 0.0   # sum of |energy change| of those projections

    # ---- ODE right-hand side and events --------------------------------
    def rhs(self, t, z):
        dz = np.empty(Z_SIZE)
        rigid_rhs(self.p, t, z, self.act, self.sigs, dz, self.cs)
        return dz

    def _rhs_checked(self, t, z):
        dz = self.rhs(t, z)
        if not np.isfinite(dz).all():
            self.nonfinite = True   # the step is rejected; the run stops as a blow-up
        return dz

    def force(self, t, z, side):
        dz = np.empty(Z_SIZE)
        cs = np.empty(Lo.C_SIZE)
        rigid_rhs(self.p, t, z, self.act, self.sigs, dz, cs)
        return cs[Lo.C_FL + side]

    def make_events(self, t, z):
        evs = []
        g = np.empty(G_SIZE)
        for side in range(2):
            if self.act[side]:
                evs.append(_Event(lambda t, z, sd=side: self.force(t, z, sd), "force", side))
                sig = self.sigs[side]

                def same(t, z, sd=side, sig=sig):
                    contact_info(self.p, t, z, sd, g)
                    return 1.0 if g[G_SIG] == sig else -1.0
                evs.append(_Event(same, "feature", side))
            else:
                off = min(gap_rate(self.p, t, z, side)[0], 0.0) - GAP_EPS
                evs.append(_Event(lambda t, z, sd=side, off=off: gap_rate(self.p, t, z, sd)[0] - off,
                                  "gap", side))
        return evs

    # ---- event resolution -------------------------------------------------
    def _apply(self, z, P, info, gd_minus, book=True):
        """Apply impulses P (per listed side) to the velocities; book the ledger."""
        p = self.p
        acc = np.zeros(3)
        u = np.zeros(3)
        free_dynamics(p, z, acc, u)
        q1 = sum(Pi * g[G_J1] for Pi, g in zip(P, info))
        qT = sum(Pi * g[G_JT] for Pi, g in zip(P, info))
        z[Lo.S_DPHI:Lo.S_DPHI + 3] += u * q1
        z[Lo.S_DPHIT] += qT / p[Lo.P_IT]
        speed = p[Lo.P_SPEED]
        gd_plus = [speed * g[G_NX] + g[G_J1] * z[Lo.S_DPHI] + g[G_JT] * z[Lo.S_DPHIT] for g in info]
        for Pi, g, gm, gp in zip(P, info, gd_minus, gd_plus):
            # the contact force's work over the impact (straight impulse path)
            z[Lo.S_WC] += -0.5 * Pi * (gm + gp)
            z[Lo.S_WR] += -Pi * g[G_NX] * speed
        return gd_plus

    def _gmatrix(self, z, info):
        acc = np.zeros(3)
        u = np.zeros(3)
        free_dynamics(self.p, z, acc, u)
        IT = self.p[Lo.P_IT]
        n = len(info)
        G = np.empty((n, n))
        for i in range(n):
            for j in range(n):
                G[i, j] = info[i][G_J1] * info[j][G_J1] * u[0] + info[i][G_JT] * info[j][G_JT] / IT
        return G

    def _project(self, t, z, sides, sigs):
        """Positions back onto gap = 0 (Newton, metric of M) on the contact sides
        whose feature at (t, z) is the mode's."""
        p = self.p
        e_before = vehicle_energy(p, z) + trumpet_energy(p, z)
        for it in range(3):
            info = []
            for sd, sg in zip(sides, sigs):
                g = np.empty(G_SIZE)
                contact_info(p, t, z, sd, g)
                if g[G_SIG] == sg and abs(g[G_GAP]) > 1e-13:
                    info.append(g)
                    if it == 0:
                        self.max_drift = max(self.max_drift, abs(g[G_GAP]))
            if not info:
                break
            G = self._gmatrix(z, info)
            lam = np.linalg.lstsq(G, -np.array([g[G_GAP] for g in info]), rcond=None)[0]
            acc = np.zeros(3)
            u = np.zeros(3)
            free_dynamics(p, z, acc, u)
            z[Lo.S_PHI:Lo.S_PHI + 3] += u * sum(l * g[G_J1] for l, g in zip(lam, info))
            z[Lo.S_PHIT] += sum(l * g[G_JT] for l, g in zip(lam, info)) / p[Lo.P_IT]
        self.projection_energy += abs(vehicle_energy(p, z) + trumpet_energy(p, z) - e_before)

    def resolve(self, t, z, cause=None, sol=None):
        """New mode at an event time: impacts, then the acceleration LCP."""
        p = self.p
        speed = p[Lo.P_SPEED]
        old_act = self.act.copy()
        # geometry probed just after the event, at the event's velocities
        zp = z.copy()
        zp[Lo.S_PHI:Lo.S_PHI + 3] += PROBE_DT * z[Lo.S_DPHI:Lo.S_DPHI + 3]
        zp[Lo.S_PHIT] += PROBE_DT * z[Lo.S_DPHIT]
        tp = t + PROBE_DT
        info_all = []
        for side in range(2):
            g = np.empty(G_SIZE)
            contact_info(p, tp, zp, side, g)
            info_all.append(g)
        F_before = [0.0, 0.0]
        if old_act.any():
            # the old mode's force just before the event (at the event itself a
            # changed feature already reads as free)
            dz = np.empty(Z_SIZE)
            cs = np.empty(Lo.C_SIZE)
            tb, zb = (t, z) if sol is None else (t - PROBE_DT, sol.sol(t - PROBE_DT))
            rigid_rhs(p, tb, zb, old_act, self.sigs, dz, cs)
            F_before = [cs[Lo.C_FL], cs[Lo.C_FR]]

        def gdot(g, zz):
            return speed * g[G_NX] + g[G_J1] * zz[Lo.S_DPHI] + g[G_JT] * zz[Lo.S_DPHIT]

        cand = [sd for sd in range(2) if info_all[sd][G_GAP] <= GAP_TOL + PROBE_DT * max(0.0, -gdot(info_all[sd], z))]
        # 1. impacts (velocity LCP)
        impacted_trumpet = False
        if cand:
            info = [info_all[sd] for sd in cand]
            gm = np.array([gdot(g, z) for g in info])
            e = np.array([self.e if gmi < -self.v_plastic else 0.0 for gmi in gm])
            G = self._gmatrix(z, info)
            P = lcp_small(G, (1.0 + e) * gm)
            if np.any(P > 0.0):
                self._apply(z, P, info, gm)
                for sd, Pi, gmi, g in zip(cand, P, gm, info):
                    if Pi > 0.0 and gmi < -VEL_TOL:
                        impacted_trumpet = impacted_trumpet or not g[G_RAIL]
                        self.impacts.append((float(t), sd, float(Pi), bool(g[G_RAIL])))
                        self.events.append(dict(t=float(t), kind="impact", side=sd, impulse=float(Pi),
                                                gdot=float(gmi), m_eff=float(g[G_MEFF]),
                                                rail=bool(g[G_RAIL]), restitution=float(e[cand.index(sd)])))
                    if Pi > 0.0:
                        if g[G_RAIL]:
                            self.imp_rail += Pi
                        else:
                            self.imp_trumpet += Pi
        # 2. persistent contact (acceleration LCP) over the resting sides
        rest = [sd for sd in cand if abs(gdot(info_all[sd], z)) <= VEL_TOL]
        new_act = np.zeros(2, np.int64)
        if rest:
            zp2 = z.copy()
            zp2[Lo.S_PHI:Lo.S_PHI + 3] = zp[Lo.S_PHI:Lo.S_PHI + 3]
            zp2[Lo.S_PHIT] = zp[Lo.S_PHIT]
            info = [info_all[sd] for sd in rest]
            acc = np.zeros(3)
            u = np.zeros(3)
            aT, _ = free_dynamics(p, zp2, acc, u)
            g0 = np.array([g[G_J1] * acc[0] + g[G_JT] * aT
                           + gap_acceleration(p, tp, zp2, sd, 0.0, 0.0) for sd, g in zip(rest, info)])
            F = lcp_small(self._gmatrix(zp2, info), g0)
            for sd, Fi in zip(rest, F):
                if Fi > 0.0:
                    new_act[sd] = 1
        sides = [sd for sd in range(2) if new_act[sd]]
        sigs = [info_all[sd][G_SIG] for sd in sides]
        # drift control on the contact sides: gap = 0, then gdot = 0
        if sides:
            self._project(t, z, sides, sigs)
            info = []
            for sd, sg in zip(sides, sigs):
                g = np.empty(G_SIZE)
                contact_info(p, t, z, sd, g)
                info.append(g if g[G_SIG] == sg else info_all[sd])
            gm = np.array([gdot(g, z) for g in info])
            P = np.linalg.lstsq(self._gmatrix(z, info), -gm, rcond=None)[0]
            self._apply(z, P, info, gm)
            for Pi, g in zip(P, info):
                if g[G_RAIL]:
                    self.imp_rail += Pi
                else:
                    self.imp_trumpet += Pi
        for sd in range(2):
            if old_act[sd] and not new_act[sd]:
                self.events.append(dict(t=float(t), kind="separation", side=sd, cause=cause,
                                        F_before=float(F_before[sd]),
                                        feature_changed=bool(info_all[sd][G_SIG] != self.sigs[sd]),
                                        rail=bool(info_all[sd][G_RAIL]), feature=int(info_all[sd][G_FEAT]),
                                        q=(float(info_all[sd][G_QXI]), float(info_all[sd][G_QETA]))))
            if new_act[sd] and not old_act[sd]:
                self.events.append(dict(t=float(t), kind="contact", side=sd, rail=bool(info_all[sd][G_RAIL])))
        self.act = new_act
        self.sigs = np.zeros(2)
        for sd, sg in zip(sides, sigs):
            self.sigs[sd] = sg
        touching = impacted_trumpet or any(not info_all[sd][G_RAIL] for sd in sides)
        if touching and not self.trumpet_touching:
            self.n_contacts += 1
        self.trumpet_touching = any(not info_all[sd][G_RAIL] for sd in sides)
        return z

    # ---- the run -------------------------------------------------------------
    def run(self):
        s, p = self.s, self.p
        z = np.zeros(Z_SIZE)
        z[:Lo.S_CORE] = initial_state(s)[:Lo.S_CORE]
        t_end = s.t_end
        t_mouth = s.data["approach"] / s.data["speed"]
        e0 = vehicle_energy(p, z) + trumpet_energy(p, z)
        t = 0.0
        if t_mouth <= 0.0 and mouth_check(p, 0.0, z):
            raise_status(Lo.MOUTH_OUTSIDE, 0.0, z, s)
        z = self.resolve(t, z, "start")
        segments = []
        stalled = 0
        n_events = 0
        while t < t_end:
            t_stop = t_mouth if t < t_mouth else t_end
            evs = self.make_events(t, z)
            sol = solve_ivp(self._rhs_checked, (t, t_stop), z, method="DOP853", rtol=self.rtol, atol=self.atol,
                            events=evs, dense_output=True)
            ok = np.all(np.isfinite(sol.y), axis=0)
            if not ok.all() or sol.status == -1:
                k = max(int(np.argmin(ok)) - 1 if not ok.all() else sol.y.shape[1] - 1, 0)
                if not ok.all() or self.nonfinite:
                    raise_status(Lo.NONFINITE, sol.t[k], sol.y[:, k], s)
                raise SimulationError(f"rigid contact: the integrator failed ({sol.message}) after "
                                      f"{state_text(sol.t[k], sol.y[:, k], self.nb)}")
            segments.append((t, sol.t[-1], sol, self.act.copy(), self.sigs.copy()))
            t_new = float(sol.t[-1])
            z = sol.y[:, -1].copy()
            stalled = stalled + 1 if t_new - t <= 1e-12 * max(1.0, t) else 0
            if stalled > MAX_STALLED:
                raise SimulationError(f"rigid contact: events do not advance at t = {t_new:.9g} s "
                                      f"(contact state chatters)")
            t = t_new
            if sol.status == 1:
                n_events += 1
                if n_events > MAX_EVENTS:
                    raise SimulationError(f"rigid contact: more than {MAX_EVENTS} events by t = {t:.6g} s")
                fired = [ev for ev, te in zip(evs, sol.t_events) if len(te)]
                cause = fired[0].kind if fired else None
                z = self.resolve(t, z, cause, sol)
            elif t_stop == t_mouth and t < t_end:
                if mouth_check(p, t, z):
                    raise_status(Lo.MOUTH_OUTSIDE, t, z, s)
        return self.collect(segments, e0)

    # ---- rows, peaks, summary ----------------------------------------------
    def collect(self, segments, e0):
        s, p = self.s, self.p
        times = output_times(s)
        names = COLUMNS + EXTRA_COLUMNS + ("impulse",) + LOAD_COLUMNS
        out = {n: np.full(len(times), np.nan) for n in names}
        stats = np.zeros(Lo.R_SIZE)
        peak_t = peak_tr = peak_rail = 0.0
        t_peak = 0.0
        max_phit, t_max_phit, phit_at_max = 0.0, 0.0, 0.0
        contact_time = rail_time = 0.0
        min_force = 0.0
        impacts_sorted = sorted(self.impacts)
        imp_t = np.array([i[0] for i in impacts_sorted])
        imp_cum = np.cumsum([i[2] for i in impacts_sorted]) if impacts_sorted else np.zeros(0)
        for k, (t0, t1, sol, act, sigs) in enumerate(segments):
            # peaks over every integration step (segment start = post-impact state)
            T = np.asarray(sol.t, float)
            Z = np.ascontiguousarray(sol.y)
            K = np.empty((len(T), K_SIZE))
            rows_kernel(p, T, Z, act, sigs, K)
            # the last point is the event state, where the contact may already
            # have changed feature: the next segment's start covers it
            use = slice(0, len(T) - 1) if len(T) > 1 else slice(0, 1)
            ftr = K[use, K_FN] - K[use, K_FRAIL]
            frl = K[use, K_FRAIL]
            if len(ftr):
                j = int(np.argmax(K[use, K_FN]))
                if K[use, K_FN][j] > peak_t:
                    peak_t, t_peak = K[use, K_FN][j], T[use][j]
                peak_tr = max(peak_tr, float(ftr.max()))
                peak_rail = max(peak_rail, float(frl.max()))
                min_force = min(min_force, float(K[use, K_FL].min()), float(K[use, K_FR].min()))
                # accelerations between impacts (an impact itself is a velocity jump: its impulse)
                fold_loads(stats, *(K[use, k] for k in (K_AY, K_AZ, K_AYP, K_AZP)))
            phit = np.abs(Z[Lo.S_PHIT])
            j = int(np.argmax(phit))
            if phit[j] > max_phit:
                max_phit, t_max_phit, phit_at_max = phit[j], T[j], Z[Lo.S_PHIT, j]
            dt = t1 - t0
            sides_tr = [sd for sd in range(2) if act[sd] and (int(sigs[sd]) - 1) % 2 == 0]
            sides_rl = [sd for sd in range(2) if act[sd] and (int(sigs[sd]) - 1) % 2 == 1]
            if sides_tr:
                contact_time += dt
            if sides_rl:
                rail_time += dt
            # output rows in [t0, t1) (the last segment also takes t_end)
            last = k == len(segments) - 1
            sel = (times >= t0) & ((times < t1) | (last & (times <= t1 + 1e-12)))
            if sel.any():
                tr = np.minimum(times[sel], t1)
                Zr = np.ascontiguousarray(sol.sol(tr))
                Kr = np.empty((len(tr), K_SIZE))
                rows_kernel(p, tr, Zr, act, sigs, Kr)
                idx = np.nonzero(sel)[0]
                self._fill(out, idx, tr, Zr, Kr, e0, imp_t, imp_cum)
        if np.isnan(out["t"]).any():
            raise SimulationError("rigid contact: output rows not covered by the integration")
        # DOP853's points are sparse in a persistent contact: the rows count too
        fold_loads(stats, *(out[c] for c in ACCELERATION_COLUMNS))
        stats[Lo.R_PEAK] = peak_t
        stats[Lo.R_PEAK_TRUMPET] = peak_tr
        stats[Lo.R_PEAK_RAIL] = peak_rail
        stats[Lo.R_T_PEAK] = t_peak
        stats[Lo.R_CONTACT_TIME] = contact_time
        zl = segments[-1][2].y[:, -1]
        stats[Lo.R_IMPULSE] = zl[Z_ITR] + self.imp_trumpet
        stats[Lo.R_N_CONTACTS] = self.n_contacts
        stats[Lo.R_MAX_PHIT] = max_phit
        stats[Lo.R_T_MAX_PHIT] = t_max_phit
        stats[Lo.R_PHIT_AT_MAX] = phit_at_max
        stats[Lo.R_RAIL_TIME] = rail_time
        stats[Lo.R_RAIL_IMPULSE] = zl[Z_IRAIL] + self.imp_rail
        res = RunResult(s, out)
        res.summary = summarize(s, out, stats)
        res.summary["n_impacts"] = len(self.impacts)
        res.summary["rail_impulse"] = float(stats[Lo.R_RAIL_IMPULSE])
        res.summary["min_side_force"] = float(min_force)
        res.impacts = self.impacts
        res.events = self.events   # rigid mode only: impacts, contacts, separations
        res.stats = stats
        res.diagnostics = {"max_drift_gap": self.max_drift, "projection_energy": self.projection_energy,
                           "n_events": len(segments) - 1}
        return res

    def _fill(self, out, idx, T, Z, K, e0, imp_t, imp_cum):
        d = self.p[Lo.P_D]
        out["t"][idx] = T
        out["x"][idx] = K[:, K_X]
        for i in range(3):
            out[f"phi_{i + 1}"][idx] = Z[Lo.S_PHI + i]
            out[f"dphi_{i + 1}"][idx] = Z[Lo.S_DPHI + i]
        out["phi_T"][idx] = Z[Lo.S_PHIT]
        out["dphi_T"][idx] = Z[Lo.S_DPHIT]
        out["F_N"][idx] = K[:, K_FN]
        out["F_x"][idx] = K[:, K_FX]
        out["F_y"][idx] = K[:, K_FY]
        out["d"][idx] = d
        out["E_vehicle"][idx] = K[:, K_EV]
        out["E_trumpet"][idx] = K[:, K_ET]
        out["E_contact"][idx] = 0.0
        out["W_damper"][idx] = Z[Lo.S_WD]
        out["W_joints"][idx] = Z[Lo.S_WJ]
        out["W_contact"][idx] = Z[Lo.S_WC]
        out["W_rope"][idx] = Z[Lo.S_WR]
        out["F_N_left"][idx] = K[:, K_FL]
        out["F_N_right"][idx] = K[:, K_FR]
        out["F_N_rail"][idx] = K[:, K_FRAIL]
        out["gap_left"][idx] = K[:, K_GAPL]
        out["gap_right"][idx] = K[:, K_GAPR]
        out["y_S"][idx] = K[:, K_YS]
        out["balance_residual"][idx] = (K[:, K_EV] + K[:, K_ET] + Z[Lo.S_WD] + Z[Lo.S_WJ]
                                        + Z[Lo.S_WC] - Z[Lo.S_WR]) - e0
        # cumulative contact impulse on the sheave: integral of F_N dt + impacts (t_i <= t)
        n_imp = np.searchsorted(imp_t, T, side="right")
        cum = np.where(n_imp > 0, imp_cum[np.maximum(n_imp - 1, 0)] if len(imp_cum) else 0.0, 0.0)
        out["impulse"][idx] = Z[Z_ITR] + Z[Z_IRAIL] + cum
        out["a_y"][idx] = K[:, K_AY]
        out["a_z"][idx] = K[:, K_AZ]
        out["a_y_passenger"][idx] = K[:, K_AYP]
        out["a_z_passenger"][idx] = K[:, K_AZP]
        out["u_grip"][idx] = 0.0
        out["du_grip"][idx] = 0.0


def simulate_rigid(s: Scenario) -> RunResult:
    """One entry with rigid contact (the event-driven reference method).

    Returns the columns of docs/model.md, section 9 (plus the extras and a cumulative ``impulse``
    column: integral of F_N dt plus impact impulses), the summary, the impacts
    as (t, side, impulse, on_rail), and ``events`` (impacts, contact starts,
    separations with the force just before them)."""
    return _Run(s).run()
