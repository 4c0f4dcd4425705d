"""What ``reset`` draws, and the named evaluation suites.

A :class:`ScenarioDistribution` describes the scenarios an episode may start
from: line speed, carrier mass (payload), initial swing amplitude and phase,
optionally the parameter set (hanger type) and relative variations of other
scenario parameters (the trumpet's spring, damper lever, ...). It is a frozen,
picklable value; drawing is :meth:`ScenarioDistribution.sample`, which uses
only the generator it is given.

The override-dict contract
--------------------------
``sample`` and every suite entry return a plain ``dict``:

* keys are the dotted scenario keys of :meth:`Scenario.replace` / the CLI's
  ``--set`` / ``reset(options=...)``: ``"speed"``, ``"swing.amplitude"``,
  ``"swing.phase"``, the carrier's ``"vehicle.bodies.{nb-1}.masses.{last}.mass"``
  (and ``...inertia`` when the inertia follows the mass), and any key of
  ``relative``; values are Python floats, rounded to the fixed digits of
  :data:`DIGITS` so that they print and round-trip exactly;
* plus, **only when the distribution varies the parameter set**
  (``params`` given), the entry ``"params"``: the name of the parameter set the
  overrides apply to. That set then *replaces* the base scenario (the base's
  own edits are not kept; the overrides were computed against the set).
* Without ``"params"`` the overrides apply to the base scenario the caller
  passed (``base``; default the ``reference`` set).

:func:`build_scenario` turns an entry into a validated :class:`Scenario`
(``entry`` is not modified)::

    ov = dist.sample(env.np_random, base)       # dict of dotted overrides
    scenario = build_scenario(ov, base)         # validated Scenario

Named distributions
-------------------
:data:`DISTRIBUTIONS` names the distributions a caller can pick by name
(:func:`distribution`; the environment's ``distribution="envelope"``,
``reset(options={"distribution": "envelope"})``, ``suite(..., distribution=)``):

* ``legacy`` (:data:`LEGACY_DISTRIBUTION`): line speed 2 to 6 m/s, carrier
  1 to 2 times the set's (400 to 800 kg on ``reference``), swing 0.05 to
  0.2 rad, any phase: the default distribution of every result up to issue 11.
* ``envelope`` (:data:`ENVELOPE_DISTRIBUTION`): the operating envelope a
  terminal is designed for (below).

:data:`DEFAULT_DISTRIBUTION` is ``DISTRIBUTIONS[DEFAULT_DISTRIBUTION_NAME]``:
what training resets and the ``train`` / ``validation`` / ``test`` suites
draw from. It is ``envelope`` (since issue 12; before it, ``legacy``).
Switching it re-draws those three suites, and with them everything tuned,
cached and benchmarked on them (``models/baselines``,
``models/oracle_cache``, ``benchmarks/results``): the switch was made
together with that regeneration. The results measured before it are on
``legacy/train``, ``legacy/validation`` and ``legacy/test``, which stay
exactly the suites they were.

The envelope
------------
* **Line speed 1 to 7 m/s.** Detachable monocable lines run at 5 to 6 m/s
  and EN 12929-1 admits up to 7 m/s by derogation (docs/model.md,
  "Parameter sets", and the ``speed`` range note of section 12); 1 m/s is the
  slowest entry of the source study (its 3 / 1 / 6 m/s, docs/model.md,
  "Sources"), the line run slow.
* **Carrier: empty to full payload, 0 to 800 kg over the set's carrier**
  (``carrier_payload=(0, 800)``): 800 kg is ten passengers at the 80 kg per
  person the parameter sets' design loads use (docs/model.md: "80 kg per
  passenger, fully loaded as the design case"; the 10-seat cabin of
  ``gondola``). The payload is in kilograms, not a factor, because it is a
  number of riders whatever the cabin weighs; the base set's carrier is taken
  as the empty one (``reference``: the study's 400 kg carrier, so 400 to
  1200 kg). ``chair`` and the ``gondola`` sets store their carrier fully
  loaded; for them the empty-to-full range is
  ``ScenarioDistribution(carrier_mass=None, carrier_payload=(-480, 0))`` (6
  riders) or ``(-800, 0)`` (10).
* **Swing 0 to 0.25 rad, any phase**: from a calm entry to 1.25 times the
  0.2 rad design swing of station guidance the mouths are sized for; 0.25 rad
  is still admissible on every parameter set at both ends of the payload (the
  largest admissible swing, :func:`max_amplitude`, is 0.279 rad on ``chair``,
  0.306 to 0.324 rad on the others, and does not depend on the line speed), so
  no speed or set needs a cap; :meth:`ScenarioDistribution.validate` refuses
  the envelope on a base whose mouth is narrower.

Suites and their seeds
----------------------
==============  ====  ======  ===================  ==============================
suite           size  seed    draw                 phase grid class (k mod 4)
==============  ====  ======  ===================  ==============================
``train``       200   20101   i.i.d., as reset      0  (as every training reset)
``validation``  100   20202   Latin hypercube       2
``test``        250   20303   Latin hypercube       1 or 3 (odd k)
``envelope``    102   --      the envelope's grid   half a step off the grid
==============  ====  ======  ===================  ==============================

The first three draw with ``np.random.Generator(np.random.PCG64(seed))`` from
:data:`DEFAULT_DISTRIBUTION`; ``DIST/NAME`` (``envelope/test``,
``legacy/validation``) is the same suite drawn from another named
distribution: the same seed, the same uniforms and phase class, mapped onto
that distribution's ranges (``suite("test", distribution="envelope")`` is
the same). ``envelope`` is not drawn: it is the grid of
:data:`ENVELOPE_DISTRIBUTION`'s corners and edges, speed 1 / 4 / 7 m/s x the
empty and the fully loaded carrier x amplitude 0 / 0.125 / 0.25 rad, with
:data:`GRID_PHASES` phases 45 degrees apart for each non-zero amplitude (a
zero swing has no phase: one entry), 3 x 2 x 17 = 102 entries, to be run
once, for the final models (:func:`held_out`: it and every ``test`` are
refused by training's evaluations). Its phases are ``(k + 1/2) * 1e-4``
rad, half a step off the grid below, so it is disjoint from every drawn
suite and every training reset of any distribution by construction. The
environment's ``distribution`` argument reads a name as a distribution
first, so the grid as a pool of resets is ``"suite:envelope"``.

The swing phase of every draw is always on the grid
``phase = k * 1e-4`` rad, and the grid is split by residue: training resets
(``sample`` with its default ``split="train"``) and the ``train`` suite use
``k = 0 (mod 4)``, ``validation`` ``k = 2 (mod 4)``, ``test`` odd ``k``. So no
test scenario can coincide with a validation scenario, a train-suite entry,
or any scenario a training reset can ever draw, whatever the seeds: disjoint by
construction (and :func:`check_disjoint` verifies it). The evaluation suites are
stratified (a Latin hypercube over every continuous dimension, parameter sets
balanced) so that 100 or 250 entries cover the ranges evenly.

What a suite fixes is its draws (the uniforms, hence speeds, amplitudes,
phases and carrier-mass *factors*); the carrier's mass in kg is the factor
times the base set's carrier mass, so ``suite("test", base="gondola")`` is the
same held-out design on the gondola, and re-calibrating a parameter set's
carrier mass moves the suite's masses with it (nothing else).
:func:`suite_fingerprint` identifies a suite with its base.

Admissible swings
-----------------
A swing that makes the sheave reach the mouth with its centre behind a lip is
a simulator error (docs/model.md, section 8). Before the sheave reaches the mouth
the vehicle swings freely, in its lowest mode: the sheave's transverse
excursion is ``|sheave.distance| * sin(A |u_1|)`` with ``u_1`` the first-body
component of the mode (last body normalized to 1). :func:`max_amplitude`
gives the amplitude at which that reaches ``MOUTH_MARGIN`` (0.9) of the
narrower mouth half-width; :meth:`ScenarioDistribution.validate` refuses a
range whose top exceeds it (checked at the corners of the mass and relative
ranges), and the suites check every entry (the bound was checked against the
simulator: at 1.0 of it no run failed over speeds 2 to 6 m/s, carrier masses
200 to 1600 kg and 24 phases; every entry of the ``envelope`` grid, 1 to
7 m/s, runs to the rail end at both damper limits on every parameter set).

A user's own entries
--------------------
:func:`read_entries` reads a suite file, a JSON or YAML list of reset-option
mappings with the dotted keys above, within the limits of every input file
(docs/security.md); ``training.evaluate.file_entries`` validates each entry
as ``reset(options=entry)`` takes it (``terminal-entry evaluate AGENT
--suite FILE``).
"""
from __future__ import annotations

import functools
import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from .physics.chain import linear_modes
from .physics.params import (MAX_DEPTH, PARAMETER_SETS, PARAMS_DIR, Scenario, ScenarioError,
                             check_nesting, load_scenario, profile_half_widths, read_text_file,
                             short_repr, yaml_load)
from .physics.profile import wall_samples

__all__ = [
    "ScenarioDistribution", "DEFAULT_DISTRIBUTION", "DEFAULT_DISTRIBUTION_NAME", "DISTRIBUTIONS",
    "LEGACY_DISTRIBUTION", "ENVELOPE_DISTRIBUTION", "distribution", "SUITES", "SuiteSpec", "DIGITS",
    "MOUTH_MARGIN", "PHASE_STEP", "SPLITS", "suite", "suite_names", "describe_suite",
    "build_scenario", "carrier_key", "value_at", "max_amplitude", "check_disjoint", "suite_fingerprint",
    "available_parameter_sets", "is_suite", "held_out", "read_entries", "check_entries",
    "entries_fingerprint", "grid_phase", "DRAWN_SUITES",
]

TWO_PI = 2.0 * math.pi
PHASE_STEP = 1e-4          # phase grid [rad]
MOUTH_MARGIN = 0.9         # sheave excursion at the mouth / narrower mouth half-width
# Decimal places of drawn values (relative keys: significant digits).
DIGITS = {"speed": 3, "swing.amplitude": 4, "swing.phase": 4, "mass": 1, "inertia": 2,
          "relative": 6}
# Phase grid classes: phase = k * PHASE_STEP with k % modulus in residues.
SPLITS = {"train": (4, (0,)), "validation": (4, (2,)), "test": (2, (1,))}
# Which of a draw's uniforms sets what (then one per relative key, from 5 on).
U_PARAMS, U_SPEED, U_CARRIER, U_AMPLITUDE, U_PHASE = range(5)


# --------------------------------------------------------------------------
# parameter sets and base scenarios

@functools.lru_cache(maxsize=None)
def _parameter_set(name: str) -> Scenario:
    """The validated scenario of a named parameter set (cached; treat read-only)."""
    if name not in PARAMETER_SETS:
        raise ScenarioError("params", f"unknown parameter set {name!r}; expected one of "
                                      f"{', '.join(PARAMETER_SETS)}")
    path = PARAMS_DIR / f"{name}.yaml"
    if not path.is_file():
        raise ScenarioError("params", f"parameter set {name!r} is not available: {path} does not "
                                      f"exist (yet); available: {', '.join(available_parameter_sets())}")
    return load_scenario(name)


def available_parameter_sets() -> tuple[str, ...]:
    """The named parameter sets whose files exist."""
    return tuple(n for n in PARAMETER_SETS if (PARAMS_DIR / f"{n}.yaml").is_file())


def _as_base(base) -> Scenario:
    if base is None:
        return _parameter_set("reference")
    if isinstance(base, Scenario):
        return base
    if isinstance(base, str) and base in PARAMETER_SETS:
        return _parameter_set(base)
    return load_scenario(base)


def carrier_key(scenario: Scenario) -> str:
    """Dotted key of the carrier's mass: the last mass of the last body."""
    bodies = scenario.data["vehicle"]["bodies"]
    nb = len(bodies)
    return f"vehicle.bodies.{nb - 1}.masses.{len(bodies[-1]['masses']) - 1}.mass"


def value_at(data, key: str):
    """The value at dotted ``key`` of scenario data (a dict); a ScenarioError
    naming the key when it does not exist."""
    node = data
    for part in key.split("."):
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise ScenarioError(key, f"index {part!r} does not exist in the base scenario")
            node = node[int(part)]
        elif isinstance(node, Mapping) and part in node:
            node = node[part]
        else:
            raise ScenarioError(key, "not a key of the base scenario")
    return node


def max_amplitude(scenario: Scenario, margin: float = MOUTH_MARGIN) -> float:
    """Largest modal swing amplitude (rad, last body) for which the freely
    swinging sheave stays within ``margin`` of the narrower mouth half-width."""
    d = scenario.data
    a = abs(d["vehicle"]["sheave"]["distance"])
    prof = d["trumpet"]["profile"]
    wl, wr = profile_half_widths(prof)
    _, yl, yr = wall_samples(prof["shape"], prof["stations"], wl, wr, per_segment=1)
    w = margin * min(yl[-1], yr[-1])
    _, U = linear_modes(d["vehicle"])
    u1 = abs(U[0, 0])
    if a == 0.0 or u1 == 0.0 or w >= a:
        return math.pi / 2
    return min(math.asin(w / a) / u1, math.pi / 2)


def build_scenario(entry: Mapping[str, Any], base=None) -> Scenario:
    """The validated scenario of a sample / suite entry (see the module doc)."""
    ov = dict(entry)
    name = ov.pop("params", None)
    s = _parameter_set(name) if name is not None else _as_base(base)
    return s.replace(ov)


# --------------------------------------------------------------------------
# the distribution

def _range(key, value, *, positive=False, nonneg=False):
    if value is None:
        return None
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = (value, value)
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ScenarioError(key, f"expected a range (low, high), got {value!r}")
    lo, hi = value
    for v in (lo, hi):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ScenarioError(key, f"range bounds must be finite numbers, got {value!r}")
    lo, hi = float(lo), float(hi)
    if lo > hi:
        raise ScenarioError(key, f"range low {lo:g} > high {hi:g}")
    if positive and lo <= 0.0:
        raise ScenarioError(key, f"range must be > 0, got low {lo:g}")
    if nonneg and lo < 0.0:
        raise ScenarioError(key, f"range must be >= 0, got low {lo:g}")
    return (lo, hi)


_RESERVED = ("speed", "swing", "params")


@dataclass(frozen=True)
class ScenarioDistribution:
    """The scenarios ``reset`` draws from. Every range is ``(low, high)``,
    drawn uniformly, or ``None`` to keep the base scenario's value.

    Arguments:
        speed: line speed [m/s] (``"speed"``).
        carrier_mass: the carrier's mass (last mass of the last body): a factor
            on the base set's carrier mass when ``carrier_mass_relative`` (the
            default: 1.0 the empty carrier, 2.0 one loaded with its own mass
            again), else kilograms.
        carrier_mass_relative: see ``carrier_mass``.
        carrier_payload: instead of ``carrier_mass`` (which must then be
            None): kilograms *added* to the base set's carrier mass, which is
            taken as the empty carrier (``(0, 800)``: empty to ten passengers
            of 80 kg). A payload is a number of riders, not a factor on the
            cabin, so it is given in kg; negative values unload a set whose
            carrier is stored loaded.
        carrier_inertia_follows: scale the carrier's inertia with its mass
            (same radius of gyration); adds the ``...inertia`` key.
        amplitude: modal swing amplitude [rad] (``"swing.amplitude"``); the
            0.2 rad design envelope by default.
        phase: swing phase [rad] (``"swing.phase"``), on the grid of
            :data:`PHASE_STEP` (see the module doc); uniform over a period.
        params: ``None`` (use the caller's base scenario) or parameter-set
            names (``"reference"``, ``"chair"``, ``"gondola"``,
            ``"gondola_double"``) drawn uniformly; samples then carry
            ``"params"``.
        relative: ``{dotted key: (low, high)}``: factors on the base value of
            any other numeric scenario key, e.g.
            ``{"trumpet.spring.stiffness": (0.8, 1.2), "trumpet.damper.lever": (0.9, 1.1)}``.
    """

    speed: tuple | None = (2.0, 6.0)
    carrier_mass: tuple | None = (1.0, 2.0)
    carrier_mass_relative: bool = True
    carrier_inertia_follows: bool = True
    carrier_payload: tuple | None = None
    amplitude: tuple | None = (0.05, 0.2)
    phase: tuple | None = (0.0, TWO_PI)
    params: tuple | None = None
    relative: tuple = field(default=())   # normalized to ((key, low, high), ...), sorted

    def __post_init__(self):
        set_ = functools.partial(object.__setattr__, self)
        set_("speed", _range("speed", self.speed, positive=True))
        set_("carrier_mass", _range("carrier_mass", self.carrier_mass, positive=True))
        set_("carrier_payload", _range("carrier_payload", self.carrier_payload))
        if self.carrier_payload is not None and self.carrier_mass is not None:
            raise ScenarioError("carrier_payload", "the carrier is drawn either as a payload or as a mass: "
                                                   "give carrier_mass=None with carrier_payload")
        set_("amplitude", _range("swing.amplitude", self.amplitude, nonneg=True))
        if self.amplitude is not None and self.amplitude[1] >= math.pi / 2:
            raise ScenarioError("swing.amplitude", f"must stay below pi/2, got high {self.amplitude[1]:g}")
        ph = _range("swing.phase", self.phase)
        if ph is not None:
            if ph[1] - ph[0] < 8 * PHASE_STEP:
                raise ScenarioError("swing.phase", f"range must be at least {8 * PHASE_STEP:g} rad wide "
                                                   "(the split grid needs room); set an exact phase with "
                                                   "reset(options=...) instead")
        set_("phase", ph)
        for k in ("carrier_mass_relative", "carrier_inertia_follows"):
            if not isinstance(getattr(self, k), bool):
                raise ScenarioError(k, f"expected true or false, got {getattr(self, k)!r}")
        if self.params is not None:
            names = (self.params,) if isinstance(self.params, str) else tuple(self.params)
            if not names:
                raise ScenarioError("params", "needs at least one parameter set (or None)")
            for n in names:
                if n not in PARAMETER_SETS:
                    raise ScenarioError("params", f"unknown parameter set {n!r}; expected one of "
                                                  f"{', '.join(PARAMETER_SETS)}")
            if len(set(names)) != len(names):
                raise ScenarioError("params", f"repeated parameter set in {names!r}")
            set_("params", names)
        if not self.carrier_mass_relative and self.params is not None and len(self.params) > 1 \
                and self.carrier_mass is not None:
            raise ScenarioError("carrier_mass", "an absolute carrier mass range cannot serve several "
                                                "parameter sets; use carrier_mass_relative=True")
        rel = self.relative
        items = rel.items() if isinstance(rel, Mapping) else rel
        out = []
        for item in items:
            if isinstance(rel, Mapping):
                key, r = item
            else:
                if not isinstance(item, (list, tuple)) or len(item) != 3:
                    raise ScenarioError("relative", f"expected (key, low, high) entries, got {item!r}")
                key, r = item[0], item[1:]
            if not isinstance(key, str) or not key:
                raise ScenarioError("relative", f"expected a dotted scenario key, got {key!r}")
            if key.split(".")[0] in _RESERVED:
                raise ScenarioError(key, "is set by the distribution's own ranges (speed, swing, "
                                         "params); not a relative key")
            lo, hi = _range(key, r, positive=True)
            out.append((key, lo, hi))
        if len({k for k, _, _ in out}) != len(out):
            raise ScenarioError("relative", "repeated key")
        set_("relative", tuple(sorted(out)))

    # ------------------------------------------------------------------ config
    def to_dict(self) -> dict:
        """Plain data (YAML/JSON-ready); :meth:`from_dict` inverts it exactly."""
        return {
            "speed": None if self.speed is None else list(self.speed),
            "carrier_mass": None if self.carrier_mass is None else list(self.carrier_mass),
            "carrier_mass_relative": self.carrier_mass_relative,
            "carrier_inertia_follows": self.carrier_inertia_follows,
            "amplitude": None if self.amplitude is None else list(self.amplitude),
            "phase": None if self.phase is None else list(self.phase),
            "params": None if self.params is None else list(self.params),
            "relative": {k: [lo, hi] for k, lo, hi in self.relative},
        } | ({} if self.carrier_payload is None else {"carrier_payload": list(self.carrier_payload)})

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> "ScenarioDistribution":
        data = dict(data or {})
        known = cls.__dataclass_fields__
        for k in data:
            if k not in known:
                raise ScenarioError(str(k), f"unknown distribution key (known: {', '.join(known)})")
        return cls(**data)

    # -------------------------------------------------------------- checking
    def _bases(self, base):
        if self.params is None:
            return [(None, _as_base(base))]
        return [(n, _parameter_set(n)) for n in self.params]

    def validate(self, base=None) -> None:
        """Check the ranges against the base (or each parameter set); raise
        :class:`ScenarioError` naming the key at fault. ``base``: anything
        :func:`load_scenario` takes, ignored when ``params`` is given."""
        for name, s in self._bases(base):
            where = f" (parameter set {name!r})" if name else ""
            info = _base_info(s, self)
            ck = info["carrier_key"]
            # every corner of the vehicle- and geometry-changing ranges
            dims = []
            if self._draws_carrier:
                dims.append([(ck, self._carrier_value(info, u)) for u in (0.0, 1.0)])
            for (key, lo, hi), b in zip(self.relative, info["relative_base"]):
                dims.append([(key, _round_sig(b * lo)), (key, _round_sig(b * hi))])
            if self.speed is not None:
                dims.append([("speed", self.speed[0]), ("speed", self.speed[1])])
            amp = self.amplitude[1] if self.amplitude is not None else None
            for corner in itertools.product(*dims) if dims else [()]:
                ov = dict(corner)
                if self.carrier_inertia_follows and self._draws_carrier:
                    ov[info["inertia_key"]] = info["inertia"] * ov[ck] / info["mass"]
                try:
                    sc = s.replace(ov)
                except ScenarioError as e:
                    raise ScenarioError(e.key, f"{e.reason} at a corner of the distribution{where}: "
                                               f"{ov}") from None
                if amp is not None:
                    amax = max_amplitude(sc)
                    if amp > amax:
                        raise ScenarioError(
                            "swing.amplitude",
                            f"high {amp:g} rad exceeds {amax:.4g} rad, the largest swing whose sheave stays "
                            f"within {MOUTH_MARGIN:g} of the mouth half-width{where} at {ov or 'the base'}")

    @property
    def _draws_carrier(self) -> bool:
        return self.carrier_mass is not None or self.carrier_payload is not None

    def carrier_range(self, mass: float) -> tuple[float, float] | None:
        """(low, high) carrier mass [kg] drawn on a base whose carrier is
        ``mass`` kg; None if the distribution keeps the base's carrier."""
        if self.carrier_payload is not None:
            return tuple(float(mass + x) for x in self.carrier_payload)
        if self.carrier_mass is None:
            return None
        lo, hi = self.carrier_mass
        return (lo * mass, hi * mass) if self.carrier_mass_relative else (float(lo), float(hi))

    def _carrier_value(self, info, u):
        return _uniform(self.carrier_range(info["mass"]), u, DIGITS["mass"])

    # -------------------------------------------------------------- drawing
    @property
    def ndims(self) -> int:
        """Uniforms one draw takes from the generator (``rng.random(ndims)``)."""
        return U_PHASE + 1 + len(self.relative)

    def sample(self, rng: np.random.Generator, base=None, split: str = "train") -> dict:
        """One scenario as dotted overrides (the contract in the module doc).

        Takes exactly one ``rng.random(self.ndims)`` from ``rng`` and nothing
        from any other source. ``base``: the scenario the overrides apply to
        when ``params`` is None (default ``reference``; a :class:`Scenario` is
        cheapest). ``split``: the phase grid class, ``"train"`` for training
        resets (see the module doc)."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        return self.at(rng.random(self.ndims).tolist(), base, split)

    def at(self, u, base=None, split: str = "train") -> dict:
        """The draw ``sample`` makes of the uniforms ``u`` (``ndims`` values in
        [0, 1]): for draws that are not i.i.d. uniform, such as training's
        entries pushed to the envelope's faces (``training.es``); which
        uniform sets what: ``U_SPEED``, ``U_CARRIER``, ... ."""
        u = [float(x) for x in u]             # Python floats: entries hold plain floats
        if len(u) != self.ndims or not all(0.0 <= x <= 1.0 for x in u):
            raise ValueError(f"expected {self.ndims} uniforms in [0, 1], got {u!r}")
        return self._entry(u, self._choose(u[U_PARAMS]), base, split)

    def _choose(self, u0):
        if self.params is None:
            return None
        return self.params[min(int(u0 * len(self.params)), len(self.params) - 1)]

    def _entry(self, u, name, base, split) -> dict:
        s = _parameter_set(name) if name is not None else _as_base(base)
        info = _base_info(s, self)
        out = {}
        if name is not None:
            out["params"] = name
        if self.speed is not None:
            out["speed"] = _uniform(self.speed, u[U_SPEED], DIGITS["speed"])
        if self._draws_carrier:
            m = self._carrier_value(info, u[U_CARRIER])
            out[info["carrier_key"]] = m
            if self.carrier_inertia_follows:
                out[info["inertia_key"]] = round(info["inertia"] * m / info["mass"], DIGITS["inertia"])
        if self.amplitude is not None:
            out["swing.amplitude"] = _uniform(self.amplitude, u[U_AMPLITUDE], DIGITS["swing.amplitude"])
        if self.phase is not None:
            out["swing.phase"] = _grid_phase(self.phase, u[U_PHASE], split)
        for j, ((key, lo, hi), b) in enumerate(zip(self.relative, info["relative_base"])):
            out[key] = _round_sig(b * (lo + u[U_PHASE + 1 + j] * (hi - lo)))
        return out


def _uniform(r, u, digits):
    lo, hi = r
    return min(max(round(lo + u * (hi - lo), digits), lo), hi) if lo != hi else lo


def _round_sig(v):
    return float(f"{v:.{DIGITS['relative']}g}")


def _grid_phase(r, u, split):
    if split not in SPLITS:
        raise ValueError(f"split must be one of {', '.join(SPLITS)}, got {split!r}")
    m, residues = SPLITS[split]
    lo, hi = r
    klo = math.ceil(lo / PHASE_STEP - 1e-9)
    khi = math.floor(hi / PHASE_STEP + 1e-9)
    if hi - lo >= TWO_PI - 1e-12 and khi * PHASE_STEP >= hi - 1e-12:
        khi -= 1                       # a full period: hi is lo again
    ks = []
    for r0 in residues:
        k0 = klo + ((r0 - klo) % m)
        ks.append((k0, (khi - k0) // m + 1))
    total = sum(n for _, n in ks)
    i = min(int(u * total), total - 1)
    for k0, n in ks:
        if i < n:
            return round((k0 + m * i) * PHASE_STEP, DIGITS["swing.phase"])
        i -= n
    raise AssertionError("unreachable")


def _base_info(s: Scenario, dist: ScenarioDistribution) -> dict:
    ck = carrier_key(s)
    carrier = value_at(s.data, ck.rsplit(".", 1)[0])
    rel = []
    for key, lo, hi in dist.relative:
        if key in (ck, ck[:-len("mass")] + "inertia"):
            raise ScenarioError(key, "the carrier's mass and inertia follow carrier_mass; not a relative key")
        v = value_at(s.data, key)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ScenarioError(key, f"a relative range needs a numeric key; the base value is {v!r}")
        rel.append(float(v))
    return {"carrier_key": ck, "inertia_key": ck[:-len("mass")] + "inertia",
            "mass": float(carrier["mass"]), "inertia": float(carrier.get("inertia", 0.0)),
            "relative_base": rel}


# --------------------------------------------------------------------------
# named distributions

#: The distribution of issues 1-11: speed 2 to 6 m/s, carrier 1 to 2 times the
#: set's (400 to 800 kg on ``reference``), swing 0.05 to 0.2 rad, any phase.
LEGACY_DISTRIBUTION = ScenarioDistribution()

#: The operating envelope a terminal is designed for (module doc, "The
#: envelope"): line speed 1 to 7 m/s, the empty carrier to 800 kg of payload,
#: swing 0 to 0.25 rad, any phase.
ENVELOPE_DISTRIBUTION = ScenarioDistribution(speed=(1.0, 7.0), carrier_mass=None,
                                             carrier_payload=(0.0, 800.0), amplitude=(0.0, 0.25))

DISTRIBUTIONS = {"legacy": LEGACY_DISTRIBUTION, "envelope": ENVELOPE_DISTRIBUTION}

# What training resets and the train / validation / test suites draw from.
# Changing it re-draws those suites and so invalidates everything tuned,
# cached or benchmarked on them (models/baselines, models/oracle_cache,
# benchmarks/results): one coordinated regeneration, not a silent edit.
DEFAULT_DISTRIBUTION_NAME = "envelope"
DEFAULT_DISTRIBUTION = DISTRIBUTIONS[DEFAULT_DISTRIBUTION_NAME]


def distribution(name) -> ScenarioDistribution:
    """The distribution named ``name``: ``"default"`` (:data:`DEFAULT_DISTRIBUTION`)
    or a key of :data:`DISTRIBUTIONS`; a :class:`ScenarioDistribution` is
    returned as it is. Anything else: a ScenarioError on ``distribution``."""
    if isinstance(name, ScenarioDistribution):
        return name
    if name == "default":
        return DEFAULT_DISTRIBUTION
    if isinstance(name, str) and name in DISTRIBUTIONS:
        return DISTRIBUTIONS[name]
    raise ScenarioError("distribution", f"unknown distribution {short_repr(name)}; expected default or one of "
                                        f"{', '.join(DISTRIBUTIONS)}")


def _name_of(dist: ScenarioDistribution) -> str | None:
    for n, d in DISTRIBUTIONS.items():
        if d == dist:
            return n
    return None


# --------------------------------------------------------------------------
# suites

DRAWN_SUITES = ("train", "validation", "test")     # drawn from a distribution: DIST/NAME works too
GRID_PHASES = 8            # phases of the envelope grid: k * 2 pi / 8, moved half a phase step off the grid


@dataclass(frozen=True)
class SuiteSpec:
    name: str
    size: int
    seed: int | None         # None: a grid (nothing drawn)
    split: str | None        # phase grid class (see SPLITS); None: the grid's half-step phases
    stratified: bool         # Latin hypercube (True) or i.i.d. like reset (False)
    purpose: str
    distribution: ScenarioDistribution = DEFAULT_DISTRIBUTION
    grid: bool = False       # the corners and edges of ``distribution`` (_grid_entries)


SUITES = {
    "train": SuiteSpec("train", 200, 20101, "train", False,
                       "a reproducible sample of the training distribution (i.i.d., as reset draws)"),
    "validation": SuiteSpec("validation", 100, 20202, "validation", True,
                            "model selection and early stopping"),
    "test": SuiteSpec("test", 250, 20303, "test", True,
                      "the held-out set every reported comparison uses"),
    "envelope": SuiteSpec("envelope", 3 * 2 * (1 + 2 * GRID_PHASES), None, None, False,
                          "corners and edges of the operating envelope, run once for the final models",
                          ENVELOPE_DISTRIBUTION, grid=True),
}


def suite_names(qualified: bool = False) -> tuple[str, ...]:
    """The named suites; ``qualified``: also ``DIST/NAME`` for every named
    distribution and drawn suite (``envelope/test``, ``legacy/validation``, ...)."""
    names = tuple(SUITES)
    if qualified:
        names += tuple(f"{d}/{n}" for d in DISTRIBUTIONS for n in DRAWN_SUITES)
    return names


def _resolve(name, dist=None) -> tuple[SuiteSpec, ScenarioDistribution]:
    """(spec, distribution) of a suite name (``NAME`` or ``DIST/NAME``) and an
    optional distribution (a name or a ScenarioDistribution)."""
    if not isinstance(name, str):
        raise ScenarioError("suite", f"expected a suite name, got {short_repr(name)}")
    known = ", ".join(SUITES) + f" or DIST/NAME (DIST one of {', '.join(DISTRIBUTIONS)}; "
    known += f"NAME one of {', '.join(DRAWN_SUITES)})"
    dname, sep, sname = name.rpartition("/")
    if sep:
        if dist is not None:
            raise ScenarioError("suite", f"{name!r} names its distribution already; do not pass distribution too")
        if dname not in DISTRIBUTIONS or sname not in DRAWN_SUITES:
            raise ScenarioError("suite", f"unknown suite {name!r}; expected {known}")
        dist = dname
    if sname not in SUITES:
        raise ScenarioError("suite", f"unknown suite {name!r}; expected {known}")
    spec = SUITES[sname]
    if dist is None:
        return spec, spec.distribution
    try:
        d = distribution(dist)
    except ScenarioError as e:
        raise ScenarioError("suite", f"suite {name!r}: {e.reason}") from None
    if spec.grid and d != spec.distribution:
        raise ScenarioError("suite", f"suite {name!r} is the grid of the {_name_of(spec.distribution)} "
                                     "distribution; it takes no other")
    return spec, d


def is_suite(name) -> bool:
    """Whether ``name`` names a suite (``NAME`` or ``DIST/NAME``)."""
    try:
        _resolve(name)
    except ScenarioError:
        return False
    return True


def held_out(name) -> bool:
    """Whether a suite is held out from training and selection: every ``test``
    (of any distribution) and the ``envelope`` grid."""
    spec, _ = _resolve(name)
    return spec.split == "test" or spec.grid


def _draw_suite(spec: SuiteSpec, dist: ScenarioDistribution, base) -> list[dict]:
    if spec.grid:
        return _grid_entries(dist, base)
    rng = np.random.Generator(np.random.PCG64(spec.seed))
    n = spec.size
    if not spec.stratified:
        return [dist.sample(rng, base, spec.split) for _ in range(n)]
    # Latin hypercube: one stratum per entry and dimension, randomly paired
    dims = dist.ndims
    U = np.empty((n, dims))
    for j in range(dims):
        U[:, j] = (rng.permutation(n) + rng.random(n)) / n
    names = [None] * n
    if dist.params is not None:
        k = len(dist.params)
        names = [dist.params[i] for i in rng.permutation(np.arange(n) % k)]
    return [dist._entry(U[i].tolist(), names[i], base, spec.split) for i in range(n)]


def grid_phase(j: int, n: int = GRID_PHASES) -> float:
    """Phase ``j`` of ``n`` over a period, at ``(k + 1/2) * PHASE_STEP``: half a
    step off the phase grid every draw lies on, so no draw of any split or
    distribution can equal a grid entry."""
    k = round(j * TWO_PI / n / PHASE_STEP)
    return round((k + 0.5) * PHASE_STEP, DIGITS["swing.phase"] + 1)


def _grid_entries(dist: ScenarioDistribution, base) -> list[dict]:
    """The corners and edges of ``dist``: speed at its low end, middle and
    high end; the carrier at its two ends; amplitude at 0 (one phase: the
    phase of no swing is moot), middle and top (:data:`GRID_PHASES` phases
    each); relative keys at their middle. Ordered speed, carrier, amplitude,
    phase."""
    if dist.params is not None:
        raise ScenarioError("params", "a grid suite needs a distribution on one base (params=None)")
    out = []
    rel = [0.5] * len(dist.relative)
    for us in (0.0, 0.5, 1.0):
        for um in (0.0, 1.0):
            for ua in (0.0, 0.5, 1.0):
                e = dist._entry([0.0, us, um, ua, 0.0] + rel, None, base, "train")
                zero = dist.amplitude is None or e["swing.amplitude"] == 0.0
                for j in range(1 if zero else GRID_PHASES):
                    out.append({**e, "swing.phase": grid_phase(j)})
    return out


def check_entries(label: str, entries, base) -> list:
    """Validate suite entries (``label`` names them in messages): each builds
    a scenario and swings within the mouth's limit. Returns the scenarios."""
    out = []
    for i, e in enumerate(entries):
        try:
            s = build_scenario(e, base)
        except ScenarioError as err:
            raise ScenarioError(err.key, f"{label} entry {i}: {err.reason}") from None
        a = s.data["swing"].get("amplitude")
        if a is not None and a > max_amplitude(s):
            raise ScenarioError("swing.amplitude", f"{label} entry {i}: amplitude {a:g} exceeds the "
                                                   f"mouth's {max_amplitude(s):.4g}")
        out.append(s)
    return out


@functools.lru_cache(maxsize=64)
def _suite_cached(name, dist_json, base_json):
    spec = SUITES[name]
    dist = ScenarioDistribution.from_dict(json.loads(dist_json))
    base = Scenario(json.loads(base_json))     # already validated
    dist.validate(base)
    entries = _draw_suite(spec, dist, base)
    check_entries(f"suite {name!r}", entries, base)
    return json.dumps(entries)


def suite(name: str, base=None, distribution=None) -> list[dict]:
    """The entries of a named suite: dicts of dotted overrides (module doc),
    identical on every run and machine; the caller gets its own copy.

    ``name``: ``train``, ``validation``, ``test`` (drawn from
    :data:`DEFAULT_DISTRIBUTION`), ``envelope`` (the envelope's grid), or
    ``DIST/NAME`` for a drawn suite of another named distribution
    (``envelope/test``). ``distribution``: the same as a name or a
    :class:`ScenarioDistribution` (``suite("test", distribution="envelope")``
    is ``suite("envelope/test")``: the same seed and phase class, so the same
    uniforms on the other ranges). ``base``: the scenario they apply to
    (anything :func:`load_scenario` takes; default ``reference``): the
    carrier key and the relative carrier mass follow it. Every entry is
    validated (cached per suite, distribution and base)."""
    spec, dist = _resolve(name, distribution)
    b = _as_base(base)
    return json.loads(_suite_cached(spec.name, json.dumps(dist.to_dict(), sort_keys=True),
                                    json.dumps(b.data, sort_keys=True)))


def suite_fingerprint(name: str, base=None, distribution=None) -> str:
    """sha256 (first 16 hex digits) of the suite's canonical JSON."""
    return entries_fingerprint(suite(name, base, distribution))


def entries_fingerprint(entries) -> str:
    """sha256 (first 16 hex digits) of a list of entries' canonical JSON."""
    return hashlib.sha256(json.dumps(list(entries), sort_keys=True).encode()).hexdigest()[:16]


def _key(entry) -> str:
    return json.dumps(entry, sort_keys=True)


def check_disjoint(names=("train", "validation", "test", "envelope"), base=None) -> None:
    """Raise ValueError if two of the suites share a scenario (or one repeats)."""
    seen = {}
    for n in names:
        for i, e in enumerate(suite(n, base)):
            k = _key(e)
            if k in seen:
                raise ValueError(f"suite {n!r} entry {i} equals {seen[k][0]!r} entry {seen[k][1]}")
            seen[k] = (n, i)


# --------------------------------------------------------------------------
# a user's own entries

MAX_ENTRIES = 10_000        # entries of one suite file (a suite is hundreds)


def _no_duplicate_pairs(pairs):
    out = {}
    for k, v in pairs:
        if k in out:
            raise ValueError(f"duplicate key {k!r}")
        out[k] = v
    return out


def read_entries(path) -> list[dict]:
    """A suite file: a JSON (``.json``) or YAML list of reset-option mappings
    with dotted scenario keys, ``[{"speed": 4.0, "swing.amplitude": 0.1}, ...]``.

    Read within the limits of every input file (docs/security.md: a regular
    file of at most 1 MiB, UTF-8, 32 levels, 100 YAML aliases, 100 000
    values). Raises ScenarioError: key ``""`` for the file as a whole, the
    dotted key (with the entry's index in the reason) for an entry's key that
    is not a string; the values are validated by :func:`check_entries`."""
    path = Path(path)
    name = path.name
    text = read_text_file(path, "suite file", "")
    if path.suffix.lower() == ".json":
        try:
            data = json.loads(text, object_pairs_hook=_no_duplicate_pairs)
        except RecursionError:
            raise ScenarioError("", f"{name}: nested deeper than {MAX_DEPTH} levels") from None
        except ValueError as e:
            raise ScenarioError("", f"{name}: malformed JSON: {e}") from None
    else:
        try:
            data = yaml_load(text)
        except yaml.YAMLError as e:
            mark = getattr(e, "problem_mark", None)
            where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
            raise ScenarioError("", f"{name}: malformed YAML{where}: "
                                    f"{getattr(e, 'problem', None) or e}") from None
    try:
        check_nesting(data)
    except ScenarioError as e:
        raise ScenarioError("", f"{name}: {e.reason}") from None
    if not isinstance(data, list):
        raise ScenarioError("", f"{name}: a suite file is a list of entries (mappings of dotted scenario "
                                f"keys), got {type(data).__name__}")
    if not data:
        raise ScenarioError("", f"{name}: the list of entries is empty")
    if len(data) > MAX_ENTRIES:
        raise ScenarioError("", f"{name}: {len(data)} entries, at most {MAX_ENTRIES}")
    for i, e in enumerate(data):
        if not isinstance(e, Mapping):
            raise ScenarioError("", f"{name} entry {i}: expected a mapping of dotted scenario keys, "
                                    f"got {short_repr(e)}")
        for k in e:
            if not isinstance(k, str) or not k:
                raise ScenarioError(str(k), f"{name} entry {i}: keys must be dotted scenario keys (strings)")
    return [dict(e) for e in data]


def describe_suite(name: str, base=None, rows: int | None = None) -> str:
    """A text table of a suite (header with size, seed, purpose; one line per
    entry, or the first ``rows``; then min/max per column)."""
    spec, dist = _resolve(name)
    entries = suite(name, base)
    cols = []
    for e in entries:
        for k in e:
            if k not in cols:
                cols.append(k)
    short = {k: k.replace("vehicle.bodies.", "b").replace(".masses.", ".m").replace("swing.", "")
             for k in cols}
    of = f"of the {_name_of(dist) or 'given'} distribution"
    if spec.grid:
        how = f"a grid {of} (speed x carrier x amplitude x phase), phases half a step off the draw grid"
    else:
        how = (f"seed {spec.seed} (PCG64), {'Latin hypercube' if spec.stratified else 'i.i.d.'} {of}, "
               f"phase class {spec.split!r}")
    head = [f"suite {name!r}: {len(entries)} scenarios, {how}",
            f"  {spec.purpose}; fingerprint {suite_fingerprint(name, base)}"]
    widths = {k: max(len(short[k]), 10) for k in cols}
    line = "  ".join(["   #"] + [short[k].rjust(widths[k]) for k in cols])
    body = [line, "-" * len(line)]

    def fmt(v, k):
        return (v if isinstance(v, str) else f"{v:.10g}").rjust(widths[k])

    for i, e in enumerate(entries[: rows if rows is not None else len(entries)]):
        body.append("  ".join([f"{i:4d}"] + [fmt(e.get(k, ""), k) for k in cols]))
    if rows is not None and rows < len(entries):
        body.append(f"  ... {len(entries) - rows} more")
    body.append("-" * len(line))
    for label, f in (("min", min), ("max", max)):
        vals = []
        for k in cols:
            xs = [e[k] for e in entries if k in e and not isinstance(e[k], str)]
            vals.append(fmt(f(xs), k) if xs else "".rjust(widths[k]))
        body.append("  ".join([label.rjust(4)] + vals))
    return "\n".join(head + body)
