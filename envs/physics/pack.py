"""Scenario -> packed parameter vector and initial state for the kernels."""
from __future__ import annotations

import numpy as np

from . import layout as Lo
from .chain import initial_swing, lowest_mode, modal_swing, pack_chain, pack_points, pack_rope, rope_compliant
from .numerics import max_wall_slope, step_limits
from .params import Scenario, profile_half_widths
from .profile import pack_profile


def pack(s: Scenario) -> np.ndarray:
    """The flat float64 parameter vector of a validated scenario."""
    d = s.data
    p = np.zeros(Lo.P_SIZE)
    pack_chain(p, d["vehicle"])
    pack_points(p, d["vehicle"])
    pack_rope(p, d, -s.length)
    sh = d["vehicle"]["sheave"]
    p[Lo.P_SHEAVE_A] = sh["distance"]
    p[Lo.P_SHEAVE_R] = sh["radius"]
    tr = d["trumpet"]
    p[Lo.P_IT] = tr["inertia"]
    p[Lo.P_KT] = tr["spring"]["stiffness"] * tr["spring"]["lever"] ** 2
    p[Lo.P_XD2] = tr["damper"]["lever"] ** 2
    p[Lo.P_D] = tr["damper"]["coefficient"]
    p[Lo.P_DMIN] = tr["damper"]["min"]
    p[Lo.P_DMAX] = tr["damper"]["max"]
    p[Lo.P_RAIL] = tr["rail_length"]
    prof = tr["profile"]
    wl, wr = profile_half_widths(prof)
    pack_profile(p, prof["shape"], prof["stations"], wl, wr)
    c = d["contact"]
    p[Lo.P_K] = c["stiffness"]
    p[Lo.P_CC] = c["damping"]
    p[Lo.P_E] = c["restitution"]
    p[Lo.P_SPEED] = d["speed"]
    p[Lo.P_X0] = s.x_start
    p[Lo.P_TEND] = s.t_end
    p[Lo.P_T_MOUTH] = d["approach"] / d["speed"]
    p[Lo.P_H_FREE], p[Lo.P_H_RAIL], p[Lo.P_H_CONTACT] = step_limits(d)
    p[Lo.P_EVENT_TOL] = d["numerics"]["event_tol"]
    p[Lo.P_STEP_SCALE] = d["numerics"]["step_scale"]
    p[Lo.P_SLOPE] = max_wall_slope(prof["stations"], wl, wr, prof["shape"])
    return p


def initial_state(s: Scenario) -> np.ndarray:
    """State at t = 0: the initial swing, the trumpet at rest, all works 0.
    With a compliant rope a modal swing is the coupled lowest mode (the grip
    swings with it); explicit angles and rates start the grip at rest at u = 0."""
    y = np.zeros(Lo.S_SIZE)
    d = s.data
    sw = d["swing"]
    if rope_compliant(d) and "angles" not in sw:
        omega, u_phi, u_grip = lowest_mode(d)
        phi, dphi = modal_swing(omega, u_phi, sw["amplitude"], sw["phase"])
        ug, dug = modal_swing(omega, np.array([u_grip]), sw["amplitude"], sw["phase"])
        y[Lo.S_U], y[Lo.S_DU] = ug[0], dug[0]
    else:
        phi, dphi = initial_swing(d["vehicle"], sw)
    nb = len(phi)
    y[Lo.S_PHI:Lo.S_PHI + nb] = phi
    y[Lo.S_DPHI:Lo.S_DPHI + nb] = dphi
    return y
