"""The scenario distribution of reset and the named evaluation suites."""
import json
import math
import pickle
import random

import numpy as np
import pytest

from terminal_entry.envs import scenarios as S
from terminal_entry.envs.physics.params import ScenarioError, load_scenario

# Exact figures never come from configs/params/reference.yaml (it may be
# re-calibrated; the suites' carrier masses follow it). The pinned fingerprints
# use PINNED_BASE, whose vehicle is given in full: they pin the draws across
# runs, machines and library versions (a change here changes every reported
# comparison).
PINNED_VEHICLE = {
    "hanger": "articulated",
    "bodies": [{"length": 3.0, "masses": [{"mass": 150.0, "distance": 0.1, "inertia": 5.0},
                                          {"mass": 100.0, "distance": 1.5, "inertia": 75.0}]},
               {"masses": [{"mass": 400.0, "distance": 1.2, "inertia": 340.0}]}],
    "joints": [{"stiffness": 3200.0, "damping": 3000.0}],
    "rope_torsion": {"stiffness": 0.0, "damping": 0.0},
    "sheave": {"distance": 0.35, "radius": 0.0},
}
PINNED_TRUMPET = {
    "inertia": 275.0, "spring": {"stiffness": 9000.0, "lever": 4.5},
    "damper": {"coefficient": 2200.0, "lever": 4.5, "min": 500.0, "max": 80000.0},
    "profile": {"shape": "polyline", "stations": [0.0, 1.08, 2.16, 3.24],
                "half_width": [0.012, 0.03, 0.06, 0.107]},
    "rail_length": 1.0,
}
# the default (envelope) draws; LEGACY_FINGERPRINTS: the same suites from ``legacy``, the
# default up to issue 11, on which every result before the switch was measured
FINGERPRINTS = {"train": "ad2aaf73bc5e69e7", "validation": "9e2fd29e3402cad1",
                "test": "da8c05fd62396b51"}
LEGACY_FINGERPRINTS = {"train": "a9dcd52a33667e4a", "validation": "951f0580d9cf45c5",
                       "test": "98732234821d1e14"}


@pytest.fixture(scope="module")
def pinned_base():
    return load_scenario({"vehicle": PINNED_VEHICLE, "trumpet": PINNED_TRUMPET})


def _carrier(s):
    return s.data["vehicle"]["bodies"][-1]["masses"][-1]


def test_suite_names_and_sizes():
    assert S.suite_names() == ("train", "validation", "test", "envelope")
    assert set(S.SUITES) == set(S.suite_names())
    sizes = {n: len(S.suite(n)) for n in S.suite_names()}
    assert sizes == {"train": 200, "validation": 100, "test": 250, "envelope": 102}
    assert sizes["test"] >= 200
    seeds = [S.SUITES[n].seed for n in S.DRAWN_SUITES]
    assert len(set(seeds)) == len(seeds)


@pytest.mark.parametrize("name", ["train", "validation", "test"])
def test_suite_deterministic(name, pinned_base):
    a = S.suite(name)
    S._suite_cached.cache_clear()
    b = S.suite(name)
    assert a == b
    assert a is not b and a[0] is not b[0]     # callers get their own copies
    a[0]["speed"] = -1.0
    assert S.suite(name)[0]["speed"] != -1.0
    # the same base given as a name, a Scenario or None gives the same entries
    assert S.suite(name, base=load_scenario()) == b == S.suite(name, "reference")
    assert S.suite_fingerprint(name, pinned_base) == FINGERPRINTS[name]


@pytest.mark.parametrize("name", ["train", "validation", "test"])
def test_suite_values_rounded_and_in_range(name, pinned_base):
    d = S.SUITES[name].distribution
    ref = load_scenario()
    m0 = _carrier(ref)["mass"]
    ck = S.carrier_key(ref)
    for e in S.suite(name):
        assert set(e) == {"speed", ck, ck[:-4] + "inertia", "swing.amplitude", "swing.phase"}
        assert all(type(v) is float for v in e.values())
        assert json.loads(json.dumps(e)) == e
        assert round(e["speed"], 3) == e["speed"] and d.speed[0] <= e["speed"] <= d.speed[1]
        assert round(e["swing.amplitude"], 4) == e["swing.amplitude"]
        assert d.amplitude[0] <= e["swing.amplitude"] <= d.amplitude[1]
        assert 0.0 <= e["swing.phase"] < 2 * math.pi
        lo, hi = ((m0 + d.carrier_payload[0], m0 + d.carrier_payload[1]) if d.carrier_payload is not None
                  else (d.carrier_mass[0] * m0, d.carrier_mass[1] * m0))
        assert lo <= e[ck] <= hi
        assert round(e[ck], 1) == e[ck]
    for e in S.suite(name, pinned_base, distribution="legacy"):
        assert 400.0 <= e["vehicle.bodies.1.masses.0.mass"] <= 800.0


@pytest.mark.parametrize("name", ["train", "validation", "test"])
def test_every_suite_entry_is_valid(name):
    for e in S.suite(name):
        s = S.build_scenario(e)
        assert s.data["speed"] == e["speed"]
        assert s.data["swing"]["amplitude"] <= S.max_amplitude(s)
        # the same through the public loader
        load_scenario(None, e)


def test_riskiest_entries_simulate():
    """The entries closest to the mouth limit run through the simulator."""
    from terminal_entry.envs.physics.run import simulate
    for name in S.suite_names():
        entries = S.suite(name)
        ratio = [e["swing.amplitude"] / S.max_amplitude(S.build_scenario(e)) for e in entries]
        for i in np.argsort(ratio)[-2:]:
            simulate(S.build_scenario(entries[i]))


def _phase_k(e):
    k = round(e["swing.phase"] / S.PHASE_STEP)
    assert abs(k * S.PHASE_STEP - e["swing.phase"]) < 1e-9
    return k


def test_test_suite_disjoint_by_construction():
    S.check_disjoint()
    train = {json.dumps(e, sort_keys=True) for e in S.suite("train") + S.suite("validation")}
    assert not any(json.dumps(e, sort_keys=True) in train for e in S.suite("test"))
    assert all(_phase_k(e) % 4 == 0 for e in S.suite("train"))
    assert all(_phase_k(e) % 4 == 2 for e in S.suite("validation"))
    assert all(_phase_k(e) % 2 == 1 for e in S.suite("test"))
    # training resets draw on the train class only: never a test/validation scenario
    rng = np.random.Generator(np.random.PCG64(0))
    ks = [_phase_k(S.DEFAULT_DISTRIBUTION.sample(rng)) for _ in range(3000)]
    assert all(k % 4 == 0 for k in ks)
    assert max(ks) * S.PHASE_STEP > 6.2 and min(ks) * S.PHASE_STEP < 0.1


def test_stratified_suites_cover_the_ranges():
    for name in ("validation", "test"):
        entries = S.suite(name)
        n = len(entries)
        d = S.SUITES[name].distribution
        for key, (lo, hi) in (("speed", d.speed), ("swing.amplitude", d.amplitude),
                              ("swing.phase", d.phase)):
            u = (np.array([e[key] for e in entries]) - lo) / (hi - lo)
            counts = np.bincount(np.minimum((u * n).astype(int), n - 1), minlength=n)
            assert counts.max() <= 2   # one per stratum, up to rounding at the edges


def test_sample_uses_only_the_given_rng():
    d = S.ScenarioDistribution(relative={"trumpet.spring.stiffness": (0.8, 1.2)})
    np.random.seed(123)
    random.seed(123)
    np_state = np.random.get_state()
    py_state = random.getstate()
    r1 = np.random.Generator(np.random.PCG64(7))
    r2 = np.random.Generator(np.random.PCG64(7))
    a = [d.sample(r1) for _ in range(20)]
    b = [d.sample(r2) for _ in range(20)]
    assert a == b
    assert np.random.get_state()[1].tolist() == np_state[1].tolist()
    assert random.getstate() == py_state
    # exactly one rng.random(ndims) per draw
    r3 = np.random.Generator(np.random.PCG64(7))
    for _ in range(20):
        r3.random(d.ndims)
    assert r1.random() == r3.random()
    with pytest.raises(TypeError):
        d.sample(np.random.RandomState(0))


def test_pickle_and_config_round_trip():
    d = S.ScenarioDistribution(speed=(2.5, 5.0), amplitude=(0.1, 0.15), params=["reference"],
                               relative={"trumpet.damper.lever": [0.9, 1.1],
                                         "trumpet.spring.stiffness": (0.8, 1.2)})
    assert pickle.loads(pickle.dumps(d)) == d
    hash(d)
    cfg = d.to_dict()
    assert S.ScenarioDistribution.from_dict(json.loads(json.dumps(cfg))) == d
    assert S.ScenarioDistribution.from_dict(S.DEFAULT_DISTRIBUTION.to_dict()) == S.DEFAULT_DISTRIBUTION
    assert pickle.loads(pickle.dumps(S.DEFAULT_DISTRIBUTION)) == S.DEFAULT_DISTRIBUTION
    with pytest.raises(AttributeError):
        d.speed = (1.0, 2.0)


def test_sample_contract(pinned_base):
    rng = np.random.Generator(np.random.PCG64(1))
    d = S.ScenarioDistribution(relative={"trumpet.spring.stiffness": (0.8, 1.2)})
    base = load_scenario({"vehicle": PINNED_VEHICLE, "trumpet": {"spring": {"stiffness": 20000.0}}})
    for _ in range(50):
        e = d.sample(rng, base)
        assert "params" not in e
        assert all(type(v) is float for v in e.values())
        assert 16000.0 <= e["trumpet.spring.stiffness"] <= 24000.0
        s = S.build_scenario(e, base)
        assert s.data["trumpet"]["spring"]["stiffness"] == e["trumpet.spring.stiffness"]
        c = _carrier(s)
        assert 400.0 <= c["mass"] <= 800.0
        assert c["inertia"] == pytest.approx(340.0 * c["mass"] / 400.0, abs=0.01)
    # absolute carrier mass, inertia kept
    d = S.ScenarioDistribution(carrier_mass=(500.0, 600.0), carrier_mass_relative=False,
                               carrier_inertia_follows=False, speed=None)
    e = d.sample(rng, pinned_base)
    assert set(e) == {"vehicle.bodies.1.masses.0.mass", "swing.amplitude", "swing.phase"}
    assert 500.0 <= e["vehicle.bodies.1.masses.0.mass"] <= 600.0
    # the hanger varies: "params" names the set the overrides apply to
    sets = S.available_parameter_sets()
    d = S.ScenarioDistribution(params=sets)
    d.validate()
    seen = set()
    for _ in range(40):
        e = d.sample(rng)
        seen.add(e["params"])
        s = S.build_scenario(e, base="ignored-when-params-given.yaml")
        assert s.data["vehicle"]["bodies"][-1]["masses"][-1]["mass"] == e[S.carrier_key(s)]
    assert seen == set(sets)


@pytest.mark.parametrize("name", S.available_parameter_sets())
def test_suites_on_every_parameter_set(name):
    S.DEFAULT_DISTRIBUTION.validate(name)
    entries = S.suite("validation", base=name)
    s = S.build_scenario(entries[0], name)
    assert S.carrier_key(s) in entries[0]
    assert [e["swing.phase"] for e in entries] == [e["swing.phase"] for e in S.suite("validation")]


def test_carrier_key_follows_the_hanger(pinned_base):
    assert S.carrier_key(pinned_base) == "vehicle.bodies.1.masses.0.mass"
    rigid = load_scenario({"vehicle": {"hanger": "rigid", "joints": [], "bodies": [{"masses": [
        {"mass": 150.0, "distance": 0.1}, {"mass": 50.0, "distance": 1.0},
        {"mass": 500.0, "distance": 4.0, "inertia": 300.0}]}]}})
    assert S.carrier_key(rigid) == "vehicle.bodies.0.masses.2.mass"
    e = S.ScenarioDistribution().sample(np.random.Generator(np.random.PCG64(3)), rigid)
    assert 500.0 <= e["vehicle.bodies.0.masses.2.mass"] <= 1000.0
    S.build_scenario(e, rigid)
    entries = S.suite("validation", base=rigid)
    assert len(entries) == 100 and "vehicle.bodies.0.masses.2.mass" in entries[0]


@pytest.mark.parametrize("kwargs, key", [
    (dict(speed=(6.0, 2.0)), "speed"),
    (dict(speed=(-1.0, 2.0)), "speed"),
    (dict(speed=(1.0, float("nan"))), "speed"),
    (dict(speed="fast"), "speed"),
    (dict(carrier_mass=(-1.0, 2.0)), "carrier_mass"),
    (dict(carrier_mass=(2.0, 1.0)), "carrier_mass"),
    (dict(amplitude=(0.2, 0.1)), "swing.amplitude"),
    (dict(amplitude=(-0.1, 0.1)), "swing.amplitude"),
    (dict(amplitude=(0.1, 2.0)), "swing.amplitude"),
    (dict(phase=(1.0, 1.0)), "swing.phase"),
    (dict(params=["nonesuch"]), "params"),
    (dict(params=[]), "params"),
    (dict(relative={"trumpet.spring.stiffness": (1.2, 0.8)}), "trumpet.spring.stiffness"),
    (dict(relative={"trumpet.spring.stiffness": (-1.0, 0.8)}), "trumpet.spring.stiffness"),
    (dict(relative={"speed": (0.9, 1.1)}), "speed"),
    (dict(relative={"swing.amplitude": (0.9, 1.1)}), "swing.amplitude"),
    (dict(carrier_mass_relative="yes"), "carrier_mass_relative"),
])
def test_invalid_ranges_name_the_key(kwargs, key):
    with pytest.raises(ScenarioError) as e:
        S.ScenarioDistribution(**kwargs)
    assert e.value.key == key
    assert key in str(e.value)


@pytest.mark.parametrize("kwargs, key", [
    (dict(amplitude=(0.05, 1.5)), "swing.amplitude"),      # beyond what any mouth admits
    (dict(relative={"trumpet.nonesuch": (0.9, 1.1)}), "trumpet.nonesuch"),
    (dict(relative={"vehicle.bodies.1.masses.0.mass": (0.9, 1.1)}), "vehicle.bodies.1.masses.0.mass"),
    (dict(relative={"trumpet.profile.shape": (0.9, 1.1)}), "trumpet.profile.shape"),
    (dict(relative={"trumpet.damper.min": (0.9, 1e3)}), "trumpet.damper.max"),
    (dict(relative={"trumpet.damper.min": (0.9, 10.0)}), "trumpet.damper.coefficient"),
    (dict(relative={"trumpet.rail_length": (0.5, 1.0)}, speed=(2.0, 2.0), amplitude=(0.1, 0.1)), None),
])
def test_validate_names_the_key(kwargs, key, pinned_base):
    d = S.ScenarioDistribution(**kwargs)
    if key is None:
        d.validate(pinned_base)      # fixed values (low == high) are fine
        return
    with pytest.raises(ScenarioError) as e:
        d.validate(pinned_base)
    assert e.value.key == key


def test_validate_checks_the_mouth_at_the_corners(pinned_base):
    """The amplitude limit is checked at every corner of the other ranges."""
    a0 = S.max_amplitude(pinned_base)
    ck = S.carrier_key(pinned_base)
    m = _carrier(pinned_base)["mass"]
    # a heavier carrier (same inertia) swings its sheave further for the same amplitude
    a_loaded = S.max_amplitude(pinned_base.replace({ck: 4 * m}))
    assert a_loaded < a0
    mid = round(0.5 * (a0 + a_loaded), 4)
    S.ScenarioDistribution(carrier_mass=(1.0, 1.0), amplitude=(0.05, mid)).validate(pinned_base)
    cases = [
        (dict(carrier_mass=(1.0, 4.0), carrier_inertia_follows=False, amplitude=(0.05, mid)), "loaded carrier"),
        (dict(relative={"vehicle.sheave.distance": (1.0, 1.5)}, amplitude=(0.05, round(0.95 * a0, 4))),
         "longer sheave lever"),
        (dict(relative={"trumpet.profile.half_width.3": (0.5, 1.0)}, amplitude=(0.05, round(0.95 * a0, 4))),
         "narrower mouth"),
    ]
    for kwargs, what in cases:
        kwargs.setdefault("carrier_mass", (1.0, 1.0))
        with pytest.raises(ScenarioError) as e:
            S.ScenarioDistribution(**kwargs).validate(pinned_base)
        assert e.value.key == "swing.amplitude", what
    # the bound is conservative: a swing at the limit runs through the simulator
    from terminal_entry.envs.physics.run import simulate
    for phase in (0.0, 1.0, 2.0, 3.0, 4.0, 5.0):
        simulate(pinned_base, {"swing.amplitude": a0, "swing.phase": phase, "speed": 2.0})


def test_from_dict_unknown_key():
    with pytest.raises(ScenarioError) as e:
        S.ScenarioDistribution.from_dict({"speeed": [2, 3]})
    assert e.value.key == "speeed"


def test_missing_parameter_set_is_a_clear_error(monkeypatch, tmp_path):
    monkeypatch.setattr(S, "PARAMS_DIR", tmp_path)
    S._parameter_set.cache_clear()
    try:
        d = S.ScenarioDistribution(params=("reference", "gondola"))
        with pytest.raises(ScenarioError) as e:
            d.validate()
        assert e.value.key == "params" and "not available" in str(e.value)
        with pytest.raises(ScenarioError):
            S.build_scenario({"params": "chair", "speed": 3.0})
    finally:
        S._parameter_set.cache_clear()


def test_unknown_suite():
    with pytest.raises(ScenarioError) as e:
        S.suite("nonesuch")
    assert e.value.key == "suite"


def test_describe_suite():
    text = S.describe_suite("test", rows=3)
    assert "250 scenarios" in text and "20303" in text and FINGERPRINTS["test"] in text
    assert "... 247 more" in text and "min" in text and "max" in text
    full = S.describe_suite("validation")
    assert len(full.splitlines()) == 2 + 2 + 100 + 1 + 2
