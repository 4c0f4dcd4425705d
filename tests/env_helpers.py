"""Shared helpers of the environment tests: one parameter source per hanger.

The named parameter sets (configs/params/*.yaml) may still be in calibration;
where a set's file does not exist yet, a dict scenario with that set's hanger
stands in for it, so that every hanger type is covered either way.
"""
from __future__ import annotations

import copy

from terminal_entry.envs.physics.params import PARAMS_DIR, parameter_set

HANGER_SETS = ("reference", "chair", "gondola", "gondola_double")
_FALLBACK_HANGER = {"reference": "articulated", "chair": "rigid", "gondola": "articulated",
                    "gondola_double": "double_articulated"}


def _fallback(name: str) -> dict:
    ref = parameter_set("reference")
    hanger = _FALLBACK_HANGER[name]
    if hanger == "rigid":
        vehicle = {
            "hanger": "rigid",
            "bodies": [{"masses": [{"mass": 120.0, "distance": 0.1, "inertia": 4.0},
                                   {"mass": 60.0, "distance": 1.2, "inertia": 20.0},
                                   {"mass": 300.0, "distance": 2.6, "inertia": 60.0}]}],
            "joints": [],
        }
    elif hanger == "articulated":
        vehicle = copy.deepcopy({k: ref["vehicle"][k] for k in ("hanger", "bodies", "joints")})
        vehicle["bodies"][1]["masses"][0]["mass"] = 600.0
    else:
        vehicle = {
            "hanger": "double_articulated",
            "bodies": [{"length": 1.5, "masses": [{"mass": 150.0, "distance": 0.1, "inertia": 5.0},
                                                  {"mass": 50.0, "distance": 0.75, "inertia": 10.0}]},
                       {"length": 1.5, "masses": [{"mass": 50.0, "distance": 0.75, "inertia": 10.0}]},
                       {"masses": [{"mass": 500.0, "distance": 1.2, "inertia": 425.0}]}],
            "joints": [{"stiffness": 3000.0, "damping": 600.0}, {"stiffness": 2000.0, "damping": 800.0}],
        }
    return {"vehicle": vehicle}


def hanger_params(name: str):
    """``params=`` for the named set: its name if its file exists, else a dict
    scenario with that set's hanger type."""
    if name == "reference" or (PARAMS_DIR / f"{name}.yaml").is_file():
        return name
    return _fallback(name)
