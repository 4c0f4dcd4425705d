"""The operating envelope (issue 12): the named distributions, the ``envelope``
grid suite, suites of a named distribution, selecting a distribution in the
environment (argument and reset option), and the discrete action option."""
from __future__ import annotations

import json
import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

import terminal_entry  # noqa: F401  (registers TerminalEntry-v0)
from terminal_entry.envs import core as C
from terminal_entry.envs import scenarios as S
from terminal_entry.envs.physics.params import ScenarioError, load_scenario
from terminal_entry.envs.terminal_entry import TerminalEntryEnv
from terminal_entry.envs.vector import SB3VecEnv, TerminalEntryVectorEnv

from test_scenarios import FINGERPRINTS, LEGACY_FINGERPRINTS, PINNED_TRUMPET, PINNED_VEHICLE  # noqa: E402

# pinned as FINGERPRINTS are (test_scenarios): the draws across runs, machines and library versions
ENVELOPE_FINGERPRINTS = {"envelope": "242ffd392fa86dcf", "envelope/train": "ad2aaf73bc5e69e7",
                         "envelope/validation": "9e2fd29e3402cad1", "envelope/test": "da8c05fd62396b51"}


@pytest.fixture(scope="module")
def pinned_base():
    return load_scenario({"vehicle": PINNED_VEHICLE, "trumpet": PINNED_TRUMPET})


# --------------------------------------------------------------------------
# the distributions

def test_named_distributions_and_the_default():
    assert set(S.DISTRIBUTIONS) == {"legacy", "envelope"}
    # switched with issue 12's regeneration: the committed baselines, caches and results are the envelope draws
    assert S.DEFAULT_DISTRIBUTION_NAME == "envelope"
    assert S.DEFAULT_DISTRIBUTION is S.DISTRIBUTIONS[S.DEFAULT_DISTRIBUTION_NAME]
    assert S.LEGACY_DISTRIBUTION == S.ScenarioDistribution()
    assert S.distribution("default") is S.DEFAULT_DISTRIBUTION
    assert S.distribution("envelope") is S.ENVELOPE_DISTRIBUTION
    e = S.ENVELOPE_DISTRIBUTION
    assert e.speed == (1.0, 7.0) and e.amplitude == (0.0, 0.25) and e.phase == (0.0, 2 * math.pi)
    assert e.carrier_mass is None and e.carrier_payload == (0.0, 800.0)
    with pytest.raises(ScenarioError) as err:
        S.distribution("wide")
    assert err.value.key == "distribution"


def test_envelope_draws_cover_its_ranges(pinned_base):
    rng = np.random.Generator(np.random.PCG64(0))
    ck = S.carrier_key(pinned_base)
    draws = [S.ENVELOPE_DISTRIBUTION.sample(rng, pinned_base) for _ in range(2000)]
    speed = np.array([d["speed"] for d in draws])
    mass = np.array([d[ck] for d in draws])
    amp = np.array([d["swing.amplitude"] for d in draws])
    assert 1.0 <= speed.min() < 1.05 and 6.95 < speed.max() <= 7.0
    assert 400.0 <= mass.min() < 410.0 and 1190.0 < mass.max() <= 1200.0     # empty to +800 kg
    assert 0.0 <= amp.min() < 0.005 and 0.245 < amp.max() <= 0.25
    for d in draws[:50]:        # the inertia follows the mass (same radius of gyration)
        assert d[ck[:-4] + "inertia"] == pytest.approx(340.0 * d[ck] / 400.0, abs=0.01)
    # payloads are kilograms on the set's own carrier, whatever the hanger
    for name in S.available_parameter_sets():
        s = S._parameter_set(name)
        m0 = S.value_at(s.data, S.carrier_key(s))
        d = S.ScenarioDistribution(carrier_mass=None, carrier_payload=(0.0, 800.0))
        m = d.sample(np.random.Generator(np.random.PCG64(1)), s)[S.carrier_key(s)]
        assert m0 <= m <= m0 + 800.0


def test_envelope_amplitude_is_admissible_on_every_set_and_load():
    """0.25 rad fits the narrowest mouth of every parameter set at both ends
    of the payload (the mouth limit does not depend on the line speed), so the
    envelope needs no per-speed or per-set cap; validate() checks the corners."""
    for name in S.available_parameter_sets():
        S.ENVELOPE_DISTRIBUTION.validate(name)
        s = S._parameter_set(name)
        info = S._base_info(s, S.ENVELOPE_DISTRIBUTION)
        for extra in (0.0, 800.0):
            m = info["mass"] + extra
            loaded = s.replace({info["carrier_key"]: m, info["inertia_key"]: info["inertia"] * m / info["mass"]})
            assert S.max_amplitude(loaded) > 0.25, (name, extra)
    # a mouth too narrow for 0.25 rad is refused, naming the key
    narrow = load_scenario({"vehicle": PINNED_VEHICLE, "trumpet": {**PINNED_TRUMPET, "profile": {
        **PINNED_TRUMPET["profile"], "half_width": [0.012, 0.03, 0.06, 0.08]}}})
    with pytest.raises(ScenarioError) as e:
        S.ENVELOPE_DISTRIBUTION.validate(narrow)
    assert e.value.key == "swing.amplitude"


def test_payload_validation_and_config_round_trip():
    with pytest.raises(ScenarioError) as e:
        S.ScenarioDistribution(carrier_payload=(0.0, 800.0))      # carrier_mass left at its default
    assert e.value.key == "carrier_payload"
    with pytest.raises(ScenarioError) as e:
        S.ScenarioDistribution(carrier_mass=None, carrier_payload=(800.0, 0.0))
    assert e.value.key == "carrier_payload"
    with pytest.raises(ScenarioError) as e:       # unloads below the masses' range
        S.ScenarioDistribution(carrier_mass=None, carrier_payload=(-1000.0, 0.0)).validate()
    assert e.value.key.endswith(".mass")
    d = S.ENVELOPE_DISTRIBUTION
    assert S.ScenarioDistribution.from_dict(json.loads(json.dumps(d.to_dict()))) == d
    assert pickle.loads(pickle.dumps(d)) == d
    assert "carrier_payload" not in S.LEGACY_DISTRIBUTION.to_dict()     # older configs read the same


# --------------------------------------------------------------------------
# suites

def test_legacy_suites_unchanged(pinned_base):
    """legacy/NAME is the suite every committed result was measured on, whatever the default."""
    for name, fp in LEGACY_FINGERPRINTS.items():
        assert S.suite_fingerprint(f"legacy/{name}", pinned_base) == fp
        assert S.suite(name, pinned_base, distribution="legacy") == S.suite(f"legacy/{name}", pinned_base)
        assert S.suite(name, pinned_base) == S.suite(f"{S.DEFAULT_DISTRIBUTION_NAME}/{name}", pinned_base)


def test_suites_of_the_envelope(pinned_base):
    for name, fp in ENVELOPE_FINGERPRINTS.items():
        assert S.suite_fingerprint(name, pinned_base) == fp
    for name in S.DRAWN_SUITES:
        assert FINGERPRINTS[name] == ENVELOPE_FINGERPRINTS[f"envelope/{name}"]     # the default's
        a = S.suite(f"envelope/{name}", pinned_base)
        assert a == S.suite(name, pinned_base, distribution="envelope")
        assert a == S.suite(name, pinned_base, distribution=S.ENVELOPE_DISTRIBUTION)
        assert len(a) == S.SUITES[name].size
        # the same uniforms as the default suite: the same phases (the phase range is the same)
        assert [e["swing.phase"] for e in a] == [e["swing.phase"] for e in S.suite(name, pinned_base)]
        assert min(e["speed"] for e in a) < 2.0 and max(e["speed"] for e in a) > 6.0
    assert S.is_suite("envelope/test") and S.held_out("envelope/test") and S.held_out("envelope")
    assert S.held_out("test") and not S.held_out("envelope/validation") and not S.held_out("train")
    for bad in ("wide/test", "envelope/envelope", "envelope/", "/test", "nonesuch"):
        assert not S.is_suite(bad)
        with pytest.raises(ScenarioError) as e:
            S.suite(bad)
        assert e.value.key == "suite"
    with pytest.raises(ScenarioError):
        S.suite("envelope/test", distribution="legacy")        # named twice
    with pytest.raises(ScenarioError):
        S.suite("envelope", distribution="legacy")             # the grid is the envelope's own


def test_envelope_grid(pinned_base):
    g = S.suite("envelope", pinned_base)
    assert len(g) == S.SUITES["envelope"].size == 102
    ck = S.carrier_key(pinned_base)
    assert {e["speed"] for e in g} == {1.0, 4.0, 7.0}
    assert {e[ck] for e in g} == {400.0, 1200.0}
    assert {e["swing.amplitude"] for e in g} == {0.0, 0.125, 0.25}
    for v in (1.0, 4.0, 7.0):
        for m in (400.0, 1200.0):
            cell = [e for e in g if e["speed"] == v and e[ck] == m]
            assert sorted(e["swing.amplitude"] for e in cell) == [0.0] + [0.125] * 8 + [0.25] * 8
            phases = sorted(e["swing.phase"] for e in cell if e["swing.amplitude"] == 0.25)
            assert np.allclose(np.diff(phases), 2 * math.pi / 8, atol=2e-4)
    # every grid phase lies half a step off the draw grid: no draw of any split can equal it
    for e in g:
        k = e["swing.phase"] / S.PHASE_STEP
        assert abs(k - math.floor(k) - 0.5) < 1e-6
    assert S.suite("envelope", pinned_base) == g          # deterministic
    S.check_disjoint(("legacy/train", "legacy/validation", "legacy/test", "envelope", "envelope/train",
                      "envelope/validation", "envelope/test"), pinned_base)


def test_envelope_corners_run_on_every_set():
    """The grid's hardest corners (7 m/s, full payload, 0.25 rad) run to the rail
    end at both damper limits on every parameter set: no entry meets the mouth
    behind a lip, none blows up."""
    for base in S.available_parameter_sets():
        entries = [e for e in S.suite("envelope", base) if e["speed"] == 7.0 and e["swing.amplitude"] == 0.25]
        n = len(entries)
        for a in (-1.0, 1.0):
            v = TerminalEntryVectorEnv(n, params=base, distribution=None)
            v.reset(seed=0, options={"scenarios": entries})
            done = np.zeros(n, bool)
            while not done.all():
                _, _, term, _, info = v.step(np.full((n, 1), a, np.float32))
                for r in np.flatnonzero(term & ~done):
                    assert info["status"][r] == "rail_end", (base, a, entries[r])
                done |= term


# --------------------------------------------------------------------------
# the environment: choosing the distribution

def _draws(env, n=5, options=None):
    out = []
    for i in range(n):
        _, info = env.reset(seed=100 + i, options=options)
        out.append(info["overrides"])
    return out


def test_env_distribution_by_name():
    env = TerminalEntryEnv(distribution="envelope")
    ref = TerminalEntryEnv(distribution=S.ENVELOPE_DISTRIBUTION)
    assert _draws(env) == _draws(ref)
    assert _draws(TerminalEntryEnv()) == _draws(TerminalEntryEnv(distribution=S.DEFAULT_DISTRIBUTION_NAME))
    assert _draws(TerminalEntryEnv(distribution="legacy")) != _draws(env)
    # a suite of the envelope, and the grid by its suite name (the distribution's name comes first)
    env = TerminalEntryEnv(distribution="envelope/validation")
    assert all(d in S.suite("envelope/validation") for d in _draws(env))
    env = TerminalEntryEnv(distribution="suite:envelope")
    assert all(d in S.suite("envelope") for d in _draws(env))
    with pytest.raises(ScenarioError) as e:
        TerminalEntryEnv(distribution="wide/test")
    assert e.value.key.startswith("distribution")


def test_reset_option_distribution():
    """``reset(options={"distribution": ...})`` draws this episode from another
    distribution with the same generator; later resets use the argument's."""
    env = TerminalEntryEnv(distribution="legacy")
    a = _draws(env, options={"distribution": "envelope"})
    assert a == _draws(TerminalEntryEnv(distribution="envelope"))
    assert all("distribution" not in d for d in a)
    assert _draws(env) == _draws(TerminalEntryEnv(distribution="legacy")) != a
    # with scenario keys: drawn from the envelope, then the keys set exactly
    _, info = env.reset(seed=3, options={"distribution": "envelope", "speed": 6.9})
    assert info["overrides"]["speed"] == 6.9 and env.scenario.data["speed"] == 6.9
    m = info["overrides"]["vehicle.bodies.1.masses.0.mass"]
    assert env.scenario.data["vehicle"]["bodies"][1]["masses"][0]["mass"] == m
    with pytest.raises(ScenarioError) as e:
        env.reset(seed=0, options={"distribution": "wide"})
    assert e.value.key.startswith("options.distribution")
    # a mapping of ranges, and None (nothing drawn: the base scenario), are not mixed up in the cache
    env.reset(seed=0, options={"distribution": None})
    assert env.scenario.data == env.core.base.data
    _, info = env.reset(seed=0, options={"distribution": {"speed": (6.5, 6.6)}})
    assert 6.5 <= info["overrides"]["speed"] <= 6.6
    # the vector environment: per-row options
    v = TerminalEntryVectorEnv(3, distribution="legacy")
    v.reset(seed=100, options={"scenarios": [{"distribution": "envelope"}, None, {"distribution": "envelope"}]})
    single = TerminalEntryEnv(distribution="envelope")
    single.reset(seed=102)
    assert v.scenarios[2].data == single.scenario.data
    single = TerminalEntryEnv(distribution="legacy")
    single.reset(seed=101)
    assert v.scenarios[1].data == single.scenario.data


# --------------------------------------------------------------------------
# the discrete action option

def _episode(env, actions_of, seed=5, options=None):
    env.reset(seed=seed, options=options)
    rews, dcmd, t = [], [], 0
    while True:
        _, r, term, _, info = env.step(actions_of(t))
        rews.append(r)
        dcmd.append(info["damper_command"])
        t += 1
        if term:
            return np.array(rews), np.array(dcmd), info["summary"]


def test_discrete_levels_and_space():
    env = TerminalEntryEnv(action="discrete:5")
    assert env.action_space == gym.spaces.Discrete(5)
    assert env.core.levels.dtype == np.float64 and env.core.levels.tolist() == [-1.0, -0.5, 0.0, 0.5, 1.0]
    env.reset(seed=0)
    dmin, dmax = env.scenario.data["trumpet"]["damper"]["min"], env.scenario.data["trumpet"]["damper"]["max"]
    ds = [env.damper_coefficient(k) for k in range(5)]
    assert ds[0] == dmin and ds[-1] == dmax                   # the limits exactly
    assert np.allclose(np.diff(np.log(ds)), math.log(dmax / dmin) / 4)    # log-spaced
    assert TerminalEntryEnv().action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    for bad in ("discrete", "discrete:1", "discrete:x", "discrete:2000", "discrete:\u00b2", "bang", 3):
        with pytest.raises(ValueError) as e:
            TerminalEntryEnv(action=bad)
        assert str(e.value).startswith("action:")


def test_discrete_equals_continuous_at_the_levels():
    """Level k is exactly the continuous action levels[k]: same rewards, same
    commands, same summary, bit for bit; bang-bang commands only d_min and d_max."""
    sched = [0, 1, 1, 0, 2, 2, 1] * 200
    d = TerminalEntryEnv(action="discrete:3")
    c = TerminalEntryEnv()
    rd, dd, sd = _episode(d, lambda t: sched[t])
    levels = d.core.levels
    rc, dc, sc = _episode(c, lambda t: np.array([levels[sched[t]]], np.float32))
    assert np.array_equal(rd, rc) and np.array_equal(dd, dc) and sd == sc
    bb = TerminalEntryEnv(action="discrete:2")
    _, dcmd, _ = _episode(bb, lambda t: t % 2)
    assert set(dcmd.tolist()) == {1125.0, 180000.0}


def test_discrete_action_checks():
    env = TerminalEntryEnv(action="discrete:3")
    env.reset(seed=0)
    for ok in (0, 2, np.int64(1), np.array(1), np.array([2])):
        env.step(ok)
    for bad in (3, -1, 0.5, np.array([1, 2]), "1", True):
        with pytest.raises(ValueError) as e:
            env.step(bad)
        assert str(e.value).startswith("action")


def test_discrete_vector_env_equals_single_envs():
    n = 4
    v = TerminalEntryVectorEnv(n, action="discrete:4", distribution="envelope", autoreset_mode="SameStep")
    assert v.action_space == gym.spaces.MultiDiscrete([4] * n)
    singles = [TerminalEntryEnv(action="discrete:4", distribution="envelope") for _ in range(n)]
    v.reset(seed=11)
    for i, s in enumerate(singles):
        s.reset(seed=11 + i)
    rng = np.random.default_rng(0)
    for _ in range(150):
        k = rng.integers(0, 4, size=n)
        _, rew, term, _, _ = v.step(k)
        for i, s in enumerate(singles):
            _, r, t, _, _ = s.step(int(k[i]))
            assert r == rew[i] and t == term[i]
            if t:
                s.reset()          # the single env's own generator, as the vector row's autoreset
    with pytest.raises(ValueError) as e:
        v.step(np.array([0, 1, 4, 0]))
    assert "rows [2]" in str(e.value)
    # SB3: a Discrete action space, int actions
    sb = SB3VecEnv(2, action="discrete:2")
    assert sb.action_space == gym.spaces.Discrete(2)
    sb.reset()
    obs, rew, done, infos = sb.step(np.array([0, 1]))
    assert obs.dtype == np.float32 and infos[0]["damper_command"] == 1125.0 and infos[1]["damper_command"] == 180000.0


def test_discrete_env_passes_the_gymnasium_checker():
    from gymnasium.utils.env_checker import check_env
    env = gym.make("TerminalEntry-v0", action="discrete:3", distribution="envelope")
    check_env(env.unwrapped, skip_render_check=True)
    assert C.action_levels("continuous") is None
