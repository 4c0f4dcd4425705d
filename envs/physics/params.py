"""Scenario parameters: the one parameter model of the project.

A scenario (docs/model.md, section 10) is a nested mapping merged over the
``reference`` parameter set: mappings merge key by key, lists replace the whole
default list. Every entry point (YAML file, ``--set key=value``, environment
keyword arguments, ``reset(options=...)``) goes through :func:`load_scenario`
or :meth:`Scenario.replace`, so that validation happens once, where input
enters, and every error names the offending dotted key.
"""
from __future__ import annotations

import copy
import math
import numbers
import re
import reprlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from .layout import MAX_STATIONS

PARAMS_DIR = Path(__file__).resolve().parents[2] / "configs" / "params"
PARAMETER_SETS = ("reference", "chair", "gondola", "gondola_double")
HANGERS = {"rigid": 1, "articulated": 2, "double_articulated": 3}
PROFILE_SHAPES = ("polyline", "spline")
CONTACT_MODELS = ("compliant", "rigid")
ROPE_MODELS = ("rigid", "compliant")
ROPE_STIFFNESS_AT = ("mouth", "grip")     # k held at its mouth value, or following the grip
MAX_LIST = 64                 # values of one list key (stations are bounded tighter by layout)
MAX_OUTPUT_ROWS = 1_000_000   # rows of one run's output (t_end / output.dt)
# input files: a scenario is ~1 kB and a few levels deep; these only stop abuse
MAX_FILE_BYTES = 1 << 20
MAX_DEPTH = 32                # nesting of mappings / lists
MAX_ALIASES = 100             # YAML aliases (*name) in one document
MAX_NODES = 100_000           # values in one input, aliases counted as often as they are used

# Solver settings (the `numerics` mapping; the project defines them, docs/model.md).
NUMERICS_DEFAULTS = {
    "max_step": 1.0e-2,      # compliant mode: largest step, trumpet untouched [s]
    "contact_step": 2.0e-3,  # compliant mode: largest step, sheave on the trumpet [s]
    "event_tol": 1.0e-6,     # compliant mode: width to which non-smooth points are located [s]
    "step_scale": 1.0,       # compliant mode: factor on every step the rules allow (< 1: finer)
    "rtol": 1e-10,           # rigid mode: solve_ivp relative tolerance
    "atol": 1e-12,           # rigid mode: solve_ivp absolute tolerance
    "plastic_speed": 1e-3,   # rigid mode: slower impacts are plastic [m/s]
}


class _Loader(yaml.SafeLoader):
    """SafeLoader reading floats as YAML 1.2 does (``2e6`` and ``2.0e6`` are
    numbers, not the strings PyYAML's YAML 1.1 rules make of them), with at
    most MAX_ALIASES aliases and MAX_DEPTH levels (the composer recurses; an
    alias bomb expands only when walked, so it is stopped at its aliases)."""

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            self._aliases = getattr(self, "_aliases", 0) + 1
            if self._aliases > MAX_ALIASES:
                raise yaml.composer.ComposerError(None, None, f"more than {MAX_ALIASES} aliases",
                                                  event.start_mark)
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_DEPTH} levels",
                                                  event.start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_Loader.yaml_implicit_resolvers = {k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _mapping_no_duplicates(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, (str, int, float, bool, type(None))):
            raise yaml.constructor.ConstructorError(
                None, None, f"a key must be a plain scalar, got a {type(key).__name__}", key_node.start_mark)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_no_duplicates)


def yaml_load(text: str):
    return yaml.load(text, Loader=_Loader)


class ScenarioError(ValueError):
    """An invalid scenario; ``key`` is the dotted key at fault."""

    def __init__(self, key: str, reason: str):
        self.key = key
        self.reason = " ".join(str(reason).split())     # one line, whatever the reason quotes
        shown = key if str(key).isprintable() and len(str(key)) <= 120 else short_repr(str(key))
        super().__init__(f"{shown}: {self.reason}" if key else self.reason)


# --------------------------------------------------------------------------
# schema: a leaf is a checker function, a dict a mapping, a 1-list a list of
# entries of that schema.

def _num(key, v):
    # numbers.Real takes NumPy scalars (np.float32, np.int64) as the Python ones
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
        raise ScenarioError(key, f"expected a number, got {short_repr(v)}")
    try:
        v = float(v)
    except OverflowError:
        raise ScenarioError(key, f"{short_repr(v)} is too large for a number") from None
    if not math.isfinite(v):
        raise ScenarioError(key, f"must be finite, got {v!r}")
    return v


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict = 2, 4, 4, 3
_REPR.maxstring, _REPR.maxother, _REPR.maxlong = 40, 40, 40


def short_repr(v) -> str:
    """A bounded repr for messages (never walks a whole aliased structure)."""
    return _REPR.repr(v)


def _between(lo: float, hi: float, unit: str = "", low_open: bool = False):
    """A number in [lo, hi] (``low_open``: (lo, hi]); the admissible ranges
    of docs/model.md, "Admissible ranges"."""
    def check(key, v):
        v = _num(key, v)
        if not (lo < v if low_open else lo <= v) or not v <= hi:
            u = f" {unit}" if unit else ""
            raise ScenarioError(key, f"must be in {'(' if low_open else '['}{lo:g}, {hi:g}]{u}, got {v:g}")
        return v
    return check


def _positive(key, v):
    v = _num(key, v)
    if v <= 0.0:
        raise ScenarioError(key, f"must be > 0, got {v:g}")
    return v


def _nonneg(key, v):
    v = _num(key, v)
    if v < 0.0:
        raise ScenarioError(key, f"must be >= 0, got {v:g}")
    return v


def _unit(key, v):
    v = _num(key, v)
    if not 0.0 <= v <= 1.0:
        raise ScenarioError(key, f"must be in [0, 1], got {v:g}")
    return v


def _choice(options):
    def check(key, v):
        if v not in options:
            raise ScenarioError(key, f"unknown value {short_repr(v)}; expected one of {', '.join(options)}")
        return v
    return check


def _numlist(item):
    def check(key, v):
        if isinstance(v, np.ndarray) and v.ndim == 1:
            v = list(v)
        if not isinstance(v, (list, tuple)) or len(v) == 0:
            raise ScenarioError(key, f"expected a non-empty list of numbers, got {short_repr(v)}")
        if len(v) > MAX_LIST:
            raise ScenarioError(key, f"at most {MAX_LIST} values, got {len(v)}")
        return [item(f"{key}.{i}", x) for i, x in enumerate(v)]
    check.is_list = True  # a dotted key may index it (_schema_at)
    return check


# Admissible ranges (docs/model.md, "Admissible ranges", gives the reason of each).
LENGTH = _between(0.05, 20.0, "m")               # hanger bodies, levers
MOMENT_STIFFNESS = _between(0.0, 1e9, "N m/rad")   # 1e8-1e9: a joint modelled as rigid
MOMENT_DAMPING = _between(0.0, 1e7, "N m s/rad")
DAMPER = _between(0.0, 1e7, "N s/m")
MASS = {"mass": _between(1.0, 20000.0, "kg"), "distance": _between(0.0, 20.0, "m"),
        "inertia": _between(0.0, 1e5, "kg m^2")}
SPRING_DAMPER = {"stiffness": MOMENT_STIFFNESS, "damping": MOMENT_DAMPING}
SCHEMA = {
    "vehicle": {
        "hanger": _choice(tuple(HANGERS)),
        "bodies": [{"length": LENGTH, "masses": [MASS]}],
        "joints": [SPRING_DAMPER],
        "rope_torsion": SPRING_DAMPER,
        "sheave": {"distance": _between(-5.0, 5.0, "m"), "radius": _between(0.0, 0.5, "m")},
        "passenger": {"distance": _between(0.0, 20.0, "m"), "offset": _between(-5.0, 5.0, "m")},
    },
    "rope": {
        "model": _choice(ROPE_MODELS),
        "stiffness_at": _choice(ROPE_STIFFNESS_AT),
        "tension": _between(1e3, 1e7, "N"),
        "support_before": _between(0.1, 5000.0, "m"),
        "support_after": _between(0.1, 5000.0, "m"),
        "damping_ratio": _between(0.0, 1.0),
    },
    "trumpet": {
        "inertia": _between(1.0, 1e5, "kg m^2"),
        "spring": {"stiffness": _between(0.0, 1e7, "N/m"), "lever": LENGTH},
        "damper": {"coefficient": DAMPER, "lever": LENGTH, "min": DAMPER,
                   "max": _between(0.0, 1e7, "N s/m", low_open=True)},
        "profile": {
            "shape": _choice(PROFILE_SHAPES),
            "stations": _numlist(_between(0.0, 20.0, "m")),
            "half_width": _numlist(_between(-2.0, 2.0, "m")),
            "half_width_left": _numlist(_between(-2.0, 2.0, "m")),
            "half_width_right": _numlist(_between(-2.0, 2.0, "m")),
        },
        "rail_length": _between(0.01, 50.0, "m"),
    },
    "contact": {
        "model": _choice(CONTACT_MODELS),
        "stiffness": _between(1e3, 1e10, "N/m"),
        "damping": _between(0.0, 1e8, "N s/m"),
        "restitution": _unit,
    },
    "speed": _between(0.1, 12.0, "m/s"),
    "approach": _between(0.0, 50.0, "m"),
    "swing": {"amplitude": _num, "phase": _between(-4 * math.pi, 4 * math.pi, "rad"),
              "angles": _numlist(_num), "rates": _numlist(_between(-10.0, 10.0, "rad/s"))},
    "output": {"dt": _between(1e-5, 1.0, "s")},
    "numerics": {"max_step": _positive, "contact_step": _positive, "event_tol": _positive,
                 "step_scale": _positive,
                 "rtol": _positive, "atol": _positive, "plastic_speed": _nonneg},
}
# Keys of one group exclude the keys of the other: setting one drops the other.
EXCLUSIVE = {
    "swing": ({"amplitude", "phase"}, {"angles", "rates"}),
}


def _check(schema, value, key):
    """Type- and range-check ``value`` against ``schema``; unknown keys are errors."""
    if callable(schema):
        return schema(key, value)
    if isinstance(schema, list):
        if not isinstance(value, (list, tuple)):
            raise ScenarioError(key, f"expected a list, got {short_repr(value)}")
        if len(value) > MAX_LIST:
            raise ScenarioError(key, f"at most {MAX_LIST} entries, got {len(value)}")
        return [_check(schema[0], v, f"{key}.{i}") for i, v in enumerate(value)]
    if not isinstance(value, Mapping):
        raise ScenarioError(key, f"expected a mapping, got {short_repr(value)}")
    out = {}
    for k, v in value.items():
        sub = f"{key}.{k}" if key else str(k)
        if not isinstance(k, str) or k not in schema:
            raise ScenarioError(sub, f"unknown key (known: {', '.join(schema)})")
        out[k] = _check(schema[k], v, sub)
    return out


def _require(d, keys, where):
    for k in keys:
        if k not in d:
            raise ScenarioError(f"{where}.{k}" if where else k, "missing")


# --------------------------------------------------------------------------
# cross-key validation (after the merge)

def _validate(s):
    _require(s, ("vehicle", "trumpet", "contact", "speed", "approach", "swing", "output"), "")
    v = s["vehicle"]
    _require(v, ("hanger", "bodies", "joints", "rope_torsion", "sheave"), "vehicle")
    nb = HANGERS[v["hanger"]]
    if len(v["bodies"]) != nb:
        raise ScenarioError("vehicle.bodies", f"hanger {v['hanger']!r} needs {nb} bodies, got {len(v['bodies'])}")
    if len(v["joints"]) != nb - 1:
        raise ScenarioError("vehicle.joints", f"hanger {v['hanger']!r} needs {nb - 1} joints, got {len(v['joints'])}")
    for i, b in enumerate(v["bodies"]):
        _require(b, ("masses",), f"vehicle.bodies.{i}")
        if i < nb - 1:
            _require(b, ("length",), f"vehicle.bodies.{i}")
        if not b["masses"]:
            raise ScenarioError(f"vehicle.bodies.{i}.masses", "needs at least one mass")
        for j, m in enumerate(b["masses"]):
            _require(m, ("mass", "distance"), f"vehicle.bodies.{i}.masses.{j}")
            m.setdefault("inertia", 0.0)
    for i, j in enumerate(v["joints"]):
        _require(j, ("stiffness", "damping"), f"vehicle.joints.{i}")
    _require(v["rope_torsion"], ("stiffness", "damping"), "vehicle.rope_torsion")
    _require(v["sheave"], ("distance", "radius"), "vehicle.sheave")
    if "passenger" in v:
        _require(v["passenger"], ("distance", "offset"), "vehicle.passenger")

    t = s["trumpet"]
    _require(t, ("inertia", "spring", "damper", "profile", "rail_length"), "trumpet")
    _require(t["spring"], ("stiffness", "lever"), "trumpet.spring")
    dmp = t["damper"]
    _require(dmp, ("coefficient", "lever", "min", "max"), "trumpet.damper")
    if dmp["max"] <= dmp["min"]:
        raise ScenarioError("trumpet.damper.max", f"must exceed damper.min ({dmp['min']:g}), got {dmp['max']:g}")
    if not dmp["min"] <= dmp["coefficient"] <= dmp["max"]:
        raise ScenarioError("trumpet.damper.coefficient",
                            f"{dmp['coefficient']:g} is outside the damper range [{dmp['min']:g}, {dmp['max']:g}]")
    _validate_profile(t["profile"], s["vehicle"]["sheave"]["radius"])

    c = s["contact"]
    _require(c, ("model", "stiffness", "damping", "restitution"), "contact")
    rope = s.get("rope")
    if rope is not None:
        _require(rope, ("model",), "rope")
        if rope["model"] == "compliant":
            _require(rope, ("tension", "support_before", "support_after", "damping_ratio"), "rope")
            if c["model"] == "rigid":
                raise ScenarioError("rope.model", "the rigid contact model holds the rope rigid; "
                                    "a compliant rope needs contact.model: compliant")
            if rope.get("stiffness_at", "mouth") == "grip":
                # the supports are fixed in space: the run must stay between them
                length = t["profile"]["stations"][-1]
                if not rope["support_before"] > s["approach"] + 0.1:
                    raise ScenarioError("rope.support_before",
                                        f"{rope['support_before']:g} m: the tower must stand more than 0.1 m "
                                        f"behind the run's start (approach {s['approach']:g} m before the mouth)")
                if not rope["support_after"] > length + t["rail_length"] + 0.1:
                    raise ScenarioError("rope.support_after",
                                        f"{rope['support_after']:g} m: the station's rope sheave must stand more "
                                        f"than 0.1 m past the run's end ({length + t['rail_length']:g} m past the mouth)")
    _require(s["output"], ("dt",), "output")
    _validate_run_size(s)
    num = {**NUMERICS_DEFAULTS, **s.get("numerics", {})}
    s["numerics"] = num
    _validate_step(s)
    _validate_swing(s)


def _run_duration(s) -> float:
    """The entry's duration from validated data (what Scenario.t_end gives
    once the Scenario exists), for the bounds checked before it does."""
    return (s["trumpet"]["rail_length"] + s["trumpet"]["profile"]["stations"][-1] + s["approach"]) / s["speed"]


def _validate_run_size(s):
    """Bound the output before anything runs: t_end is bounded by the ranges
    of speed, approach, profile and rail; the rows by output.dt."""
    t_end = _run_duration(s)
    dt = s["output"]["dt"]
    rows = t_end / dt
    if rows > MAX_OUTPUT_ROWS:
        raise ScenarioError("output.dt", f"{dt:g} s over the {t_end:.4g} s run gives {rows:.3g} output rows "
                            f"(limit {MAX_OUTPUT_ROWS:g}); raise output.dt to at least {t_end / MAX_OUTPUT_ROWS:.3g} s "
                            "(or shorten the run: speed, approach, trumpet.rail_length)")


def check_nesting(value, key: str = "") -> None:
    """Refuse an input nested deeper than MAX_DEPTH or holding more than
    MAX_NODES values (walked without recursion, shared parts counted each time)."""
    stack, nodes = [(value, 1)], 0
    while stack:
        v, depth = stack.pop()
        nodes += 1
        if nodes > MAX_NODES:
            raise ScenarioError(key, f"more than {MAX_NODES} values")
        if isinstance(v, Mapping):
            children = list(v.values())
        elif isinstance(v, (list, tuple)):
            children = v
        else:
            continue
        if depth >= MAX_DEPTH and children:
            raise ScenarioError(key, f"nested deeper than {MAX_DEPTH} levels")
        stack.extend((c, depth + 1) for c in children)


def _validate_profile(p, radius):
    _require(p, ("shape", "stations"), "trumpet.profile")
    st = p["stations"]
    if len(st) < 2:
        raise ScenarioError("trumpet.profile.stations", "needs at least 2 stations")
    if len(st) > MAX_STATIONS:
        raise ScenarioError("trumpet.profile.stations", f"at most {MAX_STATIONS} stations, got {len(st)}")
    if st[0] != 0.0:
        raise ScenarioError("trumpet.profile.stations", f"must start at 0 (the hinge), got {st[0]:g}")
    for i in range(1, len(st)):
        if st[i] <= st[i - 1]:
            raise ScenarioError(f"trumpet.profile.stations.{i}",
                                f"stations must be strictly increasing ({st[i - 1]:g} then {st[i]:g})")
    given = [k for k in ("half_width", "half_width_left", "half_width_right") if k in p]
    if len(given) == 3:
        raise ScenarioError("trumpet.profile.half_width", "half_width, half_width_left and half_width_right all given; give at most two")
    for side in ("left", "right"):
        key = f"half_width_{side}" if f"half_width_{side}" in p else "half_width"
        if key not in p:
            raise ScenarioError(f"trumpet.profile.half_width_{side}", "missing (and no half_width to fall back on)")
        if len(p[key]) != len(st):
            raise ScenarioError(f"trumpet.profile.{key}",
                                f"has {len(p[key])} values but stations has {len(st)}")
    wl, wr = profile_half_widths(p)
    from .profile import wall_samples  # geometry lives with the profile
    xi, yl, yr = wall_samples(p["shape"], st, wl, wr)
    for name, w in (("half_width_left", yl), ("half_width_right", yr)):
        if w.min() <= 0.0:
            key = name if name in p else "half_width"
            i = int(w.argmin())
            raise ScenarioError(f"trumpet.profile.{key}",
                                f"the {p['shape']} wall must stay > 0 (reaches {w[i]:.4g} at xi = {xi[i]:.4g} m)")
    width = yl + yr
    i = int(width.argmin())
    if width[i] <= 2.0 * radius:
        raise ScenarioError("trumpet.profile.half_width",
                            f"channel {width[i]:.4g} m at xi = {xi[i]:.4g} m is not wider than the sheave (2 * radius = {2 * radius:.4g} m)")


def profile_half_widths(p):
    """(w_left, w_right) station lists of a validated profile mapping."""
    wl = p.get("half_width_left", p.get("half_width"))
    wr = p.get("half_width_right", p.get("half_width"))
    return wl, wr


# Admissible numerics of the compliant integrator (numerics.py derives the
# steps that run from these bounds and the scenario's own rates).
NUMERICS_RANGES = {
    "max_step": (1e-5, 0.05),
    "contact_step": (1e-6, 5e-3),
    "event_tol": (1e-10, 1e-4),
    "step_scale": (1e-3, 1.0),
}


def _validate_step(s):
    """The compliant step bounds within their ranges, and a run that is not
    absurdly long for them (the step count is bounded before anything runs)."""
    num = s["numerics"]
    for k, (lo, hi) in NUMERICS_RANGES.items():
        if not lo <= num[k] <= hi:
            unit = "" if k == "step_scale" else " s"
            raise ScenarioError(f"numerics.{k}", f"must be in [{lo:g}, {hi:g}]{unit}, got {num[k]:g}")
    if num["contact_step"] > num["max_step"]:
        raise ScenarioError("numerics.contact_step",
                            f"{num['contact_step']:g} s exceeds numerics.max_step ({num['max_step']:g} s)")
    if s["contact"]["model"] != "compliant":
        return
    from .numerics import MAX_STEPS, step_bounds
    t_end = _run_duration(s)
    why, (h, _) = min(step_bounds(s).items(), key=lambda kv: kv[1][0])
    h *= num["step_scale"]
    if t_end / h > MAX_STEPS:
        raise ScenarioError("numerics.contact_step" if why.startswith("numerics") else "numerics",
                            f"the entry ({t_end:.4g} s) would take over {MAX_STEPS:.0e} steps of "
                            f"{h:.3g} s, the step that {why} allows: too stiff a model to run")


def _validate_swing(s):
    sw = s["swing"]
    explicit = "angles" in sw or "rates" in sw
    modal = "amplitude" in sw or "phase" in sw
    if explicit and modal:
        raise ScenarioError("swing", "give either amplitude/phase or angles/rates, not both")
    nb = HANGERS[s["vehicle"]["hanger"]]
    if explicit:
        _require(sw, ("angles", "rates"), "swing")
        for k in ("angles", "rates"):
            if len(sw[k]) != nb:
                raise ScenarioError(f"swing.{k}", f"needs {nb} values (one per body), got {len(sw[k])}")
        for i, a in enumerate(sw["angles"]):
            if not abs(a) < math.pi / 2:
                raise ScenarioError(f"swing.angles.{i}", f"must be inside (-pi/2, pi/2), got {a:g}")
    else:
        _require(sw, ("amplitude", "phase"), "swing")
        if not abs(sw["amplitude"]) < math.pi / 2:
            raise ScenarioError("swing.amplitude", f"must be inside (-pi/2, pi/2), got {sw['amplitude']:g}")
        from .chain import initial_swing  # every body's starting angle, not only the carrier's
        phi0, _ = initial_swing(s["vehicle"], sw)
        for i, a in enumerate(phi0):
            if not abs(a) < math.pi / 2:
                raise ScenarioError("swing.amplitude",
                                    f"puts body {i + 1} at {a:.4g} rad on the lowest mode, outside (-pi/2, pi/2)")


# --------------------------------------------------------------------------
# merging and dotted overrides

def _merge(base, over):
    """Mappings merge key by key; anything else (lists included) replaces."""
    if isinstance(base, Mapping) and isinstance(over, Mapping):
        out = dict(base)
        for k, v in over.items():
            out[k] = _merge(base[k], v) if k in base else copy.deepcopy(v)
        return out
    return copy.deepcopy(over)


def _drop_excluded(merged, user):
    """Where the user names keys of one exclusive group, drop the other group's defaults."""
    for path, groups in EXCLUSIVE.items():
        node_user = _get_path(user, path)
        node = _get_path(merged, path)
        if not isinstance(node_user, Mapping) or not isinstance(node, Mapping):
            continue
        for g, other in ((groups[0], groups[1]), (groups[1], groups[0])):
            if g & set(node_user) and not (other & set(node_user)):
                for k in other:
                    node.pop(k, None)
    prof_user = _get_path(user, "trumpet.profile")
    prof = _get_path(merged, "trumpet.profile")
    if isinstance(prof_user, Mapping) and isinstance(prof, Mapping):
        named = {k for k in ("half_width", "half_width_left", "half_width_right") if k in prof_user}
        if named:  # the user's profile widths replace the default's as a whole
            for k in ("half_width", "half_width_left", "half_width_right"):
                if k not in named:
                    prof.pop(k, None)


def _get_path(d, path):
    for part in path.split("."):
        if not isinstance(d, Mapping) or part not in d:
            return None
        d = d[part]
    return d


def _schema_at(parts, key):
    node = SCHEMA
    for n, p in enumerate(parts):
        if isinstance(node, list):
            if not p.lstrip("-").isdigit():
                raise ScenarioError(key, f"{p!r} is not a list index")
            node = node[0]
        elif isinstance(node, dict):
            if p not in node:
                raise ScenarioError(key, f"unknown key {p!r} (known: {', '.join(node)})")
            node = node[p]
        else:  # a leaf: only a list of numbers has parts, its indices
            if node is None or not getattr(node, "is_list", False):
                raise ScenarioError(key, f"{'.'.join(parts[:n])} is a single value, it has no part {p!r}")
            if not p.isdigit():
                raise ScenarioError(key, f"{p!r} is not a list index")
            node = None
    return node


def set_dotted(data: dict, key: str, value: Any) -> None:
    """Set ``data[a][b][0][c] = value`` for key ``'a.b.0.c'``, in place.

    The key must name a schema key; a list index must exist. Mapping keys the
    schema knows but the data lacks are created (``swing.angles``).
    """
    parts = key.split(".")
    if not key or any(p == "" for p in parts):
        raise ScenarioError(key, "malformed dotted key")
    _schema_at(parts, key)
    node = data
    for depth, p in enumerate(parts[:-1]):
        where = ".".join(parts[:depth])
        if isinstance(node, list):
            i = int(p)
            if not 0 <= i < len(node):
                raise ScenarioError(key, f"index {i} does not exist ({where} has {len(node)} entries)")
            node = node[i]
        else:
            if not isinstance(node, dict):
                raise ScenarioError(key, f"{where} is {short_repr(node)}, not a mapping")
            if p not in node:
                nxt = parts[depth + 1]
                if nxt.lstrip("-").isdigit():  # no list there, so no index to set
                    raise ScenarioError(key, f"index {nxt} does not exist ({'.'.join(parts[:depth + 1])} is not set)")
                node[p] = {}
            node = node[p]
    last = parts[-1]
    if not isinstance(node, (dict, list)):
        raise ScenarioError(key, f"{'.'.join(parts[:-1])} is {short_repr(node)}, not a mapping or list")
    if isinstance(node, list):
        i = int(last)
        if not 0 <= i < len(node):
            raise ScenarioError(key, f"index {i} does not exist (list has {len(node)} entries)")
        node[i] = value
    else:
        node[last] = value
        parent = ".".join(parts[:-1])
        if parent in EXCLUSIVE:
            for g, other in (EXCLUSIVE[parent], EXCLUSIVE[parent][::-1]):
                if last in g:
                    for k in other:
                        node.pop(k, None)
        if parent == "trumpet.profile" and last.startswith("half_width"):
            present = [k for k in ("half_width", "half_width_left", "half_width_right") if k in node]
            if len(present) == 3:
                node.pop("half_width")


def parse_value(text: str) -> Any:
    """A ``--set`` value: YAML scalars and flow lists (``6``, ``spline``, ``[0, 1.5]``)."""
    try:
        value = yaml_load(text)
    except yaml.YAMLError as e:
        raise ScenarioError("", f"cannot parse value {short_repr(text)}: {getattr(e, 'problem', None) or e}") from None
    check_nesting(value)
    return value


# --------------------------------------------------------------------------

@dataclass(frozen=True)
class Scenario:
    """A validated scenario. Treat ``data`` as read-only; derive new ones with
    :meth:`replace`."""

    data: dict

    def replace(self, overrides: Mapping[str, Any] | None = None) -> "Scenario":
        """A new scenario with dotted-key overrides applied and re-validated."""
        data = copy.deepcopy(self.data)
        check_nesting(overrides or {})
        for k, v in (overrides or {}).items():
            set_dotted(data, k, v)
        return _finish(data)

    def to_dict(self) -> dict:
        return copy.deepcopy(self.data)

    def __getitem__(self, key):
        return self.data[key]

    @property
    def nbodies(self) -> int:
        return HANGERS[self.data["vehicle"]["hanger"]]

    @property
    def length(self) -> float:
        """Trumpet length: its last profile station."""
        return float(self.data["trumpet"]["profile"]["stations"][-1])

    @property
    def x_start(self) -> float:
        return -(self.length + self.data["approach"])

    @property
    def t_end(self) -> float:
        return (self.data["trumpet"]["rail_length"] - self.x_start) / self.data["speed"]


def _finish(data: dict) -> Scenario:
    data = _check(SCHEMA, data, "")
    _validate(data)
    return Scenario(data)


def read_text_file(path, what: str = "scenario file", hint: str = " (a scenario is a few kB)") -> str:
    """The text of an input file: a regular file of at most MAX_FILE_BYTES of
    UTF-8; every failure a ScenarioError on key ``""`` in one line naming
    ``what`` it is (``hint`` follows the size limit)."""
    path = Path(path)
    if path.exists() and not path.is_file():   # a FIFO would block the open, /dev/zero never end
        raise ScenarioError("", f"{what} {str(path)!r} is not a regular file")
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise ScenarioError("", f"cannot read {what} {str(path)!r}: {e.strerror}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ScenarioError("", f"{path.name}: larger than {MAX_FILE_BYTES} bytes{hint}")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ScenarioError("", f"{path.name}: not UTF-8 text (byte {e.start})") from None


def read_yaml(path) -> dict:
    """A scenario file: at most MAX_FILE_BYTES of UTF-8 YAML, one mapping,
    within the loader's alias and depth limits; every failure one line."""
    path = Path(path)
    text = read_text_file(path)
    try:
        data = yaml_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(e, "problem", None) or str(e)
        raise ScenarioError("", f"{path.name}: malformed YAML{where}: {problem}") from None
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ScenarioError("", f"{path.name}: a scenario must be a YAML mapping, got {type(data).__name__}")
    try:
        check_nesting(data)
    except ScenarioError as e:
        raise ScenarioError("", f"{path.name}: {e.reason}") from None
    return data


def parameter_set(name: str) -> dict:
    """The raw mapping of a named parameter set in ``configs/params``."""
    if name not in PARAMETER_SETS:
        raise ScenarioError("params", f"unknown parameter set {name!r}; expected one of {', '.join(PARAMETER_SETS)}")
    return read_yaml(PARAMS_DIR / f"{name}.yaml")


def load_scenario(source: str | Path | Mapping[str, Any] | Scenario | None = None,
                  overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Validate a scenario.

    ``source``: None (the ``reference`` set), a parameter-set name, a path to a
    YAML scenario, a mapping, or a :class:`Scenario`. The source is merged over
    ``reference``; ``overrides`` (dotted keys) are applied last.
    """
    if isinstance(source, Scenario):
        return source.replace(overrides)
    base = parameter_set("reference")
    if source is None or source == "reference":
        user = {}
    elif isinstance(source, Mapping):
        check_nesting(source)
        user = copy.deepcopy(dict(source))
    elif isinstance(source, str) and source in PARAMETER_SETS:
        user = parameter_set(source)
    elif isinstance(source, (str, Path)):
        user = read_yaml(source)
    else:
        raise ScenarioError("params", f"expected a parameter-set name, a YAML path or a mapping, got {type(source).__name__}")
    _check(SCHEMA, user, "")  # unknown keys are reported against the user's own input
    prof = _get_path(user, "trumpet.profile") or {}
    if all(k in prof for k in ("half_width", "half_width_left", "half_width_right")):
        raise ScenarioError("trumpet.profile.half_width", "half_width, half_width_left and half_width_right all given; give at most two")
    sw = user.get("swing") or {}
    if isinstance(sw, Mapping) and ({"angles", "rates"} & set(sw)) and ({"amplitude", "phase"} & set(sw)):
        raise ScenarioError("swing", "give either amplitude/phase or angles/rates, not both")
    merged = _merge(base, user)
    _drop_excluded(merged, user)
    check_nesting(overrides or {})
    for k, v in (overrides or {}).items():
        set_dotted(merged, k, v)
    return _finish(merged)
