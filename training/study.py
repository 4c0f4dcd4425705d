"""The source study's entries, re-run: definitions of the entries.

Every entry is the ``reference`` parameter set with a few keys changed, the
same carrier swing for all (amplitude 0.2 rad of the carrier, i.e. of the
last body, on the lowest mode, phase 0: the carrier at its outermost
position when the sheave is 0.5 m before the mouth).
"""
from __future__ import annotations

from envs.physics.chain import locked_hanger
from envs.physics.params import load_scenario, parameter_set

# name -> (title, overrides of the reference set)
STUDY_ENTRIES = {
    "reference": ("Reference entry: articulated hanger, 400 kg carrier, 3 m/s", {}),
    "speed_6": ("Elevated speed: 6 m/s", {"speed": 6.0}),
    "speed_1": ("Reduced speed: 1 m/s", {"speed": 1.0}),
    "carrier_100": ("Reduced carrier mass: 100 kg, 3 m/s", {"vehicle.bodies.1.masses.0.mass": 100.0}),
    "carrier_700": ("Elevated carrier mass: 700 kg, 3 m/s", {"vehicle.bodies.1.masses.0.mass": 700.0}),
    "articulated": ("Articulated hanger, 3 m/s", {}),
    "rigid": ("Rigid hanger (joint locked), 3 m/s", "locked"),
}


def study_scenario(name: str, contact: str = "rigid", overrides=None):
    """The validated scenario of one study entry, in the given contact model."""
    _, over = STUDY_ENTRIES[name]
    if over == "locked":
        base = parameter_set("reference")
        base["vehicle"] = locked_hanger(base["vehicle"])
        s = load_scenario(base)
        over = {}
    else:
        s = load_scenario(None)
    over = {**over, "contact.model": contact, **(overrides or {})}
    return s.replace(over)
