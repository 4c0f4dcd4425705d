"""Classical semi-active damping laws, applied to the entry trumpet.

Notation (SI, what :class:`agents.base.ObservationView` decodes): trumpet
angle phi_T and rate dphi_T; damper lever x_d (damper force
F_d = d x_d dphi_T, moment d x_d^2 dphi_T); spring moment per radian
K_T = c x_c^2; sheave transverse velocity v_S = a cos(phi_1) dphi_1 (a the
sheave's distance below the rope axis); damper range [d_min, d_max]. The
trumpet's equation is I_T ddphi_T = -K_T phi_T - d x_d^2 dphi_T + Q_T
(docs/model.md section 2). Every law returns a coefficient in
[d_min, d_max]; a semi-active damper can only dissipate, so each law
chooses *how much* to dissipate, never a force sign.

The parameters of each law (physical units) are tuned on
the ``train`` suite by :func:`agents.tuning.tune`; ``make_agent("balance",
env)`` etc. load the tuned values from ``models/baselines/tuned.json``.
"""
from __future__ import annotations

import numpy as np

from .base import Controller
from .passive import deflecting, positive

__all__ = ["BalanceLogic", "ForceLimit", "Skyhook"]


def _off(d_off, plant):
    """The off-state coefficient: d_off clipped to the range (None: d_min)."""
    if d_off is None:
        return plant.d_min
    return min(max(d_off, plant.d_min), plant.d_max)


def _ratio(num, den):
    """num / den with den = 0 -> +inf (then clipped to d_max), num, den >= 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), np.inf)
    return np.where(num > 0.0, r, 0.0)


class BalanceLogic(Controller):
    r"""Balance logic (Rakheja & Sankar 1985): hard while the spring returns
    the trumpet, soft while it deflects.

    Source: S. Rakheja and S. Sankar, "Vibration and shock isolation performance
    of a semi-active 'on-off' damper", ASME J. Vibration, Acoustics, Stress and
    Reliability in Design 107(4), 398-403, 1985. Their rule: when the spring
    and damper forces oppose each other (relative displacement and velocity of
    opposite sign, x v < 0: the spring is returning), set the damper force to
    balance the spring force; otherwise damp as little as possible. Here, with
    a gain ``g`` on the balanced moment::

        returning (phi_T dphi_T < 0):  d = clip(g K_T |phi_T| / (x_d^2 |dphi_T|), d_off, d_max)
        deflecting (phi_T dphi_T >= 0): d = d_off

    with ``d_off`` the "soft" (off) state: ``d_min`` in the original law
    (``d_off=None``); tuned here as a second parameter, as practical on/off
    dampers have a tuned off-state, because on this plant a damper left at
    d_min during the deflection removes little energy (see the tuned file).
    The law is never softer while returning than while deflecting.

    ``g = 1`` makes the damper moment cancel the spring moment
    (d x_d^2 |dphi_T| = K_T |phi_T|): the trumpet returns without pushing the
    vehicle back with its spring energy, which the damper takes instead. It is
    the continuous ("balance") form of the on/off switching law
    (Karnopp-style on/off: Karnopp, Crosby & Harwood 1974; soft while
    deflecting keeps the first impact's force low). Sensors only.
    """

    name = "balance"
    requires = "sensors"

    def __init__(self, gain: float = 1.0, d_off: float | None = None):
        super().__init__()
        self.gain = positive("gain", gain)
        self.d_off = None if d_off is None else positive("d_off", d_off)

    def damper(self, q, state):
        pl = self.plant
        soft = _off(self.d_off, pl)
        balance = _ratio(self.gain * pl.spring_moment * np.abs(q.phi_T),
                         pl.damper_lever ** 2 * np.abs(q.dphi_T))
        d = np.where(deflecting(q), soft, np.clip(balance, soft, pl.d_max))
        return d, state

    def params(self):
        return {"gain": self.gain, "d_off": self.d_off}


class ForceLimit(Controller):
    r"""Force limiting: the hardest damper whose force stays under a limit.

    ::

        d = clip(F_limit / (x_d |dphi_T|), d_min, d_max)     (d_max at dphi_T = 0)

    so the damper force |F_d| = d x_d |dphi_T| equals ``F_limit`` wherever
    the range allows, and the damper is as hard as possible at low rates. It
    is the characteristic of a hydraulic damper with a blow-off (pressure
    relief) valve, realized semi-actively (J. C. Dixon, "The Shock Absorber
    Handbook", 2nd ed., Wiley 2007: blow-off valves and force-limited
    damper characteristics), here set every control step from the measured
    rate instead of by a valve spring. The limit caps the
    trumpet's share of the peak contact force while damping hard at low
    rates, where a hard damper costs little force. Sensors only.
    """

    name = "force-limit"
    requires = "sensors"

    def __init__(self, force_limit: float = 5000.0):
        super().__init__()
        self.force_limit = positive("force_limit", force_limit)

    def damper(self, q, state):
        pl = self.plant
        d = _ratio(np.full(q.n, self.force_limit), pl.damper_lever * np.abs(q.dphi_T))
        return np.clip(d, pl.d_min, pl.d_max), state

    def params(self):
        return {"force_limit": self.force_limit}


class Skyhook(Controller):
    r"""Skyhook damping of the vehicle's swing (Karnopp, Crosby & Harwood 1974).

    Source: D. Karnopp, M. J. Crosby and R. A. Harwood, "Vibration control
    using semi-active force generators", ASME J. Engineering for Industry
    96(2), 619-626, 1974: the ideal damper would push the protected body
    against its *absolute* velocity (a damper hooked to the sky); a
    semi-active damper between body and base can produce that force only when
    it has the sign of a dissipative damper force, so::

        v_abs * v_rel > 0:  F = c_sky v_abs  ->  d = F / v_rel
        otherwise:          d = d_min

    Here the protected body is the vehicle, whose swing velocity at the sheave
    is v_S = a cos(phi_1) dphi_1, and the damper acts on the trumpet, whose
    wall follows the sheave while they touch (v_rel = x_d dphi_T, the damper's
    own rate)::

        v_S dphi_T > 0:  d = clip(c_sky |v_S| / (x_d |dphi_T|), d_off, d_max)
        otherwise:       d = d_off

    ``d_off``: the off state, ``d_min`` in the original law (``d_off=None``),
    tuned here with ``c_sky`` (see :class:`BalanceLogic`).

    When the sheave and the trumpet move the same way the damper's moment
    resists the sheave's swing (takes energy out of the vehicle); when they
    move apart a hard damper would only hold the wall against the vehicle.
    Needs the full state (phi_1, dphi_1).
    """

    name = "skyhook"
    requires = "full"

    def __init__(self, c_sky: float = 1.0e5, d_off: float | None = None):
        super().__init__()
        self.c_sky = positive("c_sky", c_sky)
        self.d_off = None if d_off is None else positive("d_off", d_off)

    def damper(self, q, state):
        pl = self.plant
        soft = _off(self.d_off, pl)
        v = q.sheave_rate
        w = q.dphi_T
        sky = _ratio(self.c_sky * np.abs(v), pl.damper_lever * np.abs(w))
        d = np.where(v * w > 0.0, np.clip(sky, soft, pl.d_max), soft)
        return d, state

    def params(self):
        return {"c_sky": self.c_sky, "d_off": self.d_off}
