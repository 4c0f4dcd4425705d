"""Passive baselines: a fixed damper coefficient, and one per direction.

* :class:`Passive` (``passive:5000``; ``best-passive`` is this law at the
  coefficient tuned by :func:`agents.tuning.tune_best_passive`).
* :class:`AsymmetricPassive` (``asymmetric-passive``): one coefficient while
  the trumpet deflects, another while it returns; the classic two-rate
  (rebound/compression) hydraulic damper, as a valve characteristic, not a
  controller: it needs only the sign of phi_T * dphi_T.
"""
from __future__ import annotations

import math

import numpy as np

from .base import Controller, Quantities

__all__ = ["Passive", "AsymmetricPassive", "deflecting"]


def positive(name, v, what: str = "expected a finite number > 0"):
    """``float(v)``, checked finite and > 0 (a ValueError naming ``name``)."""
    v = float(v)
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name}: {what}, got {v!r}")
    return v


def _coefficient(name, v):
    return positive(name, v, "a damper coefficient must be a finite number > 0 N s/m")


def deflecting(q: Quantities) -> np.ndarray:
    """True where the trumpet deflects away from its rest position or is at rest
    (phi_T * dphi_T >= 0); false where the spring returns it (phi_T * dphi_T < 0)."""
    return q.phi_T * q.dphi_T >= 0.0


class Passive(Controller):
    """A fixed damper coefficient ``d`` [N s/m]: the constant action
    ``damper_to_action(d)`` of the bound environment (clipped to its range);
    the actuator still starts each episode at the scenario's nominal
    coefficient and follows the command with its lag, as for any action."""

    name = "passive"
    requires = "sensors"

    def __init__(self, coefficient: float):
        super().__init__()
        self.coefficient = _coefficient("coefficient", coefficient)

    def damper(self, q, state):
        return np.full(q.n, self.coefficient), state

    def params(self):
        return {"coefficient": self.coefficient}


class AsymmetricPassive(Controller):
    """Two fixed coefficients: ``d_deflect`` while the trumpet deflects
    (phi_T * dphi_T >= 0, at rest included: the first contact is a deflection)
    and ``d_return`` while its spring returns it (phi_T * dphi_T < 0)::

        d = d_deflect  if phi_T * dphi_T >= 0  else d_return
    """

    name = "asymmetric-passive"
    requires = "sensors"

    def __init__(self, d_deflect: float, d_return: float):
        super().__init__()
        self.d_deflect = _coefficient("d_deflect", d_deflect)
        self.d_return = _coefficient("d_return", d_return)

    def damper(self, q, state):
        return np.where(deflecting(q), self.d_deflect, self.d_return), state

    def params(self):
        return {"d_deflect": self.d_deflect, "d_return": self.d_return}
