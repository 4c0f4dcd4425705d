"""Energy ledger (docs/model.md, section 3): stored energies and the balance."""
from __future__ import annotations

from numba import njit

from . import layout as Lo
from .chain import vehicle_energy


@njit(cache=True, error_model="numpy")
def trumpet_energy(p, y):
    return 0.5 * p[Lo.P_IT] * y[Lo.S_DPHIT] ** 2 + 0.5 * p[Lo.P_KT] * y[Lo.S_PHIT] ** 2


@njit(cache=True, error_model="numpy")
def balance(p, y, e_contact, t=0.0):
    """E_vehicle + E_trumpet + E_contact + W_damper + W_joints + W_contact - W_rope:
    constant along an exact trajectory (t: only a rope whose stiffness
    follows the grip needs it)."""
    return (vehicle_energy(p, y, t) + trumpet_energy(p, y) + e_contact + y[Lo.S_WD]
            + y[Lo.S_WJ] + y[Lo.S_WC] - y[Lo.S_WR])
