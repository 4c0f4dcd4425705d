"""The source study's entries, re-run: definitions of the entries.

Every entry is the ``reference`` parameter set with a few keys changed, and
every entry starts with the same carrier swing *as the sheave reaches the
trumpet mouth*:

* the swing is the lowest mode of the vehicle's linearization (docs/model.md,
  section 8), amplitude ``SWING_AMPLITUDE`` = 0.2 rad of the carrier (the last
  body), the envelope station guidance is designed for;
* its phase is fixed at the mouth, not at t = 0: a free linear swing is
  phi = A cos(omega_1 t + phase) u, the sheave reaches the mouth at
  t_m = approach / speed, so the run starts with
  ``phase = PHASE_AT_MOUTH - omega_1 * approach / speed``.
  Without this the state at the mouth would depend on speed (and, through
  omega_1, on the hanger and the carrier mass) and the entries would compare
  different arrivals instead of different vehicles and speeds.

The carrier-mass variants keep the reference carrier's radius of gyration
(0.92 m: 340 kg m^2 at 400 kg), so their roll inertia scales with the mass
(85 kg m^2 at 100 kg, 595 kg m^2 at 700 kg); with the 400 kg inertia kept a
100 kg carrier would have a 1.84 m radius of gyration, wider than a cabin.

``PHASE_AT_MOUTH`` = 2 pi/3: as the sheave enters, the carrier is at half its
amplitude (cos 2pi/3 = -1/2) and still swinging outward (toward -y), the swing
the trumpet exists to arrest; it reaches its extreme inside the trumpet. On
the calibrated reference the findings hold for phases 2pi/3 -0.36/+0.34 rad
(tests/test_findings.py checks +-0.25). See docs/model.md, section 5.
"""
from __future__ import annotations

import math

from terminal_entry.envs.physics.chain import locked_hanger, lowest_mode
from terminal_entry.envs.physics.params import load_scenario, parameter_set

SWING_AMPLITUDE = 0.2                    # rad, of the carrier
PHASE_AT_MOUTH = 2.0 * math.pi / 3.0   # rad, lowest mode, when the sheave reaches the mouth
CARRIER = "vehicle.bodies.1.masses.0"  # the reference set's carrier


def carrier_variant(mass: float) -> dict:
    """Overrides of a carrier of ``mass`` with the reference carrier's radius
    of gyration (inertia scaled with the mass)."""
    ref = parameter_set("reference")["vehicle"]["bodies"][1]["masses"][0]
    return {f"{CARRIER}.mass": mass, f"{CARRIER}.inertia": ref["inertia"] * mass / ref["mass"]}


# name -> (title, overrides of the reference set)
STUDY_ENTRIES = {
    "reference": ("Reference entry: articulated hanger, 400 kg carrier, 3 m/s", {}),
    "speed_6": ("Elevated speed: 6 m/s", {"speed": 6.0}),
    "speed_1": ("Reduced speed: 1 m/s", {"speed": 1.0}),
    "carrier_100": ("Reduced carrier mass: 100 kg, 3 m/s", carrier_variant(100.0)),
    "carrier_700": ("Elevated carrier mass: 700 kg, 3 m/s", carrier_variant(700.0)),
    "articulated": ("Articulated hanger, 3 m/s", {}),
    "rigid": ("Rigid hanger (joint locked), 3 m/s", "locked"),
}


def phase_at_start(scenario, phase_at_mouth: float = PHASE_AT_MOUTH) -> float:
    """The swing phase at t = 0 that gives the lowest mode ``phase_at_mouth``
    when the sheave reaches the mouth (free linear swing)."""
    d = scenario.data
    omega1 = lowest_mode(d)[0]      # with a compliant rope, the coupled mode's
    return phase_at_mouth - omega1 * d["approach"] / d["speed"]


def study_scenario(name: str, contact: str = "rigid", overrides=None,
                   phase_at_mouth: float = PHASE_AT_MOUTH):
    """The validated scenario of one study entry, in the given contact model.

    ``overrides`` (dotted keys) are applied over the entry's own; the swing
    phase is then set by the study convention for the resulting vehicle,
    speed and approach, unless ``overrides`` name a ``swing`` key themselves.
    """
    _, over = STUDY_ENTRIES[name]
    if over == "locked":
        base = parameter_set("reference")
        base["vehicle"] = locked_hanger(base["vehicle"])
        s = load_scenario(base)
        over = {}
    else:
        s = load_scenario(None)
    overrides = dict(overrides or {})
    own_swing = any(k == "swing" or k.startswith("swing.") for k in overrides)
    over = {**over, "contact.model": contact}
    if not own_swing:
        over.update({"swing.amplitude": SWING_AMPLITUDE, "swing.phase": 0.0})
    s = s.replace({**over, **overrides})
    if own_swing:
        return s
    return s.replace({"swing.phase": phase_at_start(s, phase_at_mouth)})
