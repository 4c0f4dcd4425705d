"""Property-based fuzzing of every input path (issue 13): scenario files,
``--set`` values, ``reset`` options and actions. Every case either runs or is
refused with one ``ValueError`` line (``ScenarioError`` for scenario keys:
the CLI's exit status 2), never another exception, and each call stays under
``LIMIT_S``. The in-process functions are the ones the CLI calls; a few CLI
cases run as the command."""
from __future__ import annotations

import math
import subprocess
import sys
import time
from datetime import timedelta

import numpy as np
import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

from terminal_entry.envs.physics import params as P  # noqa: E402
from terminal_entry.envs.physics.params import ScenarioError, load_scenario  # noqa: E402
from terminal_entry.training.commands import parse_sets  # noqa: E402

LIMIT_S = 2.0          # per validation call (a valid reference scenario validates in ~5 ms)
SETTINGS = settings(max_examples=150, deadline=timedelta(seconds=LIMIT_S), derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _dotted_keys(schema=P.SCHEMA, prefix=""):
    for k, v in schema.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            yield from _dotted_keys(v, key + ".")
        elif isinstance(v, list):
            for i in (0, 1, 2):
                yield from _dotted_keys(v[0], f"{key}.{i}.")
        else:
            yield key
            if getattr(v, "is_list", False):
                yield key + ".0"


KEYS = sorted(set(_dotted_keys()))
numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(min_value=-10 ** 400,
                                                                              max_value=10 ** 400),
                    st.sampled_from([1e-300, 1e300, -0.0, 5e-324, 2.5e-4, 3.0, 1e-8, 12.0, 0.1]))
scalars = st.one_of(numbers, st.booleans(), st.none(), st.text(max_size=30))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=6),
                                                       st.dictionaries(st.text(max_size=8), inner, max_size=4)),
                      max_leaves=20)
keys = st.one_of(st.sampled_from(KEYS), st.text(max_size=20))


def _one_line(e: BaseException) -> None:
    text = str(e)
    assert "\n" not in text and len(text) < 400, text


def _validate(call):
    t0 = time.perf_counter()
    try:
        s = call()
    except ScenarioError as e:
        _one_line(e)
        return None
    finally:
        assert time.perf_counter() - t0 < LIMIT_S
    # what validates has a bounded run
    assert s.t_end / s.data["output"]["dt"] <= P.MAX_OUTPUT_ROWS and s.t_end <= 1200.0
    return s


load_scenario()   # warm: imports and compiled geometry outside the timed examples


@SETTINGS
@given(st.dictionaries(keys, values, max_size=4))
def test_dotted_overrides(over):
    _validate(lambda: load_scenario(None, over))


@SETTINGS
@given(st.dictionaries(keys, st.text(max_size=40), max_size=3))
def test_set_values(items):
    _validate(lambda: load_scenario(None, parse_sets([f"{k}={v}" for k, v in items.items()])))


scenario_docs = st.fixed_dictionaries({}, optional={
    "speed": values, "approach": values, "output": st.fixed_dictionaries({}, optional={"dt": values}),
    "vehicle": st.fixed_dictionaries({}, optional={"hanger": values, "bodies": values, "joints": values}),
    "trumpet": st.fixed_dictionaries({}, optional={"inertia": values, "profile": values, "rail_length": values}),
    "swing": st.dictionaries(st.sampled_from(["amplitude", "phase", "angles", "rates"]), values),
    "contact": st.dictionaries(st.sampled_from(["model", "stiffness", "damping", "restitution"]), values),
})


@SETTINGS
@given(st.one_of(scenario_docs.map(lambda d: yaml.safe_dump(d).encode()), st.binary(max_size=300),
                 st.text(max_size=300).map(str.encode)))
def test_scenario_files(tmp_path_factory, blob):
    path = tmp_path_factory.mktemp("fuzz") / "s.yaml"
    path.write_bytes(blob)
    _validate(lambda: load_scenario(path))


def _env():
    import gymnasium as gym
    import terminal_entry  # noqa: F401
    return gym.make("TerminalEntry-v0").unwrapped


ENV = _env()
ENV.reset(seed=0)


@SETTINGS
@given(st.dictionaries(keys, values, max_size=3))
def test_reset_options(options):
    t0 = time.perf_counter()
    try:
        ENV.reset(seed=1, options=options)
    except ValueError as e:
        _one_line(e)
        ENV.reset(seed=0)
    assert time.perf_counter() - t0 < LIMIT_S
    s = ENV.scenario
    assert s.t_end / s.data["output"]["dt"] <= P.MAX_OUTPUT_ROWS


actions = st.one_of(values, st.complex_numbers(), numbers.map(lambda x: np.array([x], dtype=object)),
                    st.floats(-10, 10).map(lambda x: np.array([x], np.float32)),
                    st.lists(st.floats(), max_size=3).map(np.array))


@SETTINGS
@given(actions)
def test_actions(action):
    try:
        _, _, terminated, truncated, _ = ENV.step(action)
    except ValueError as e:
        _one_line(e)
    else:
        if terminated or truncated:
            ENV.reset(seed=0)


# the command itself: exit 2 with one line, or a run (exit 0); never a traceback
CLI_CASES = [b"speed: 1e-300\n", b"approach: 1e300\n", b"output: {dt: 1.0e-300}\n", b"output: {dt: 1.0e300}\n",
             b"speed: " + b"9" * 400 + b"\n", b"speed: \xff\xfe\n", b"a: " + b"[" * 5000 + b"]" * 5000,
             b"? [a, b]\n: 1\n", b"vehicle: {bodies: [{masses: [{mass: 1.0e300, distance: 1}]}]}\n",
             b"speed: &a [1, 2]\napproach: *a\n", b"speed: 4.5\n"]


@pytest.mark.parametrize("blob", CLI_CASES, ids=lambda b: b[:24].decode("latin-1"))
def test_cli_runs_or_exits_2_with_one_line(tmp_path, blob):
    src = tmp_path / "s.yaml"
    src.write_bytes(blob)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "terminal_entry.training.cli", "simulate", str(src),
                        "--out", str(tmp_path / "o.csv")], capture_output=True, text=True, timeout=120)
    assert time.perf_counter() - t0 < 60
    assert "Traceback" not in r.stderr
    if r.returncode == 0:
        assert (tmp_path / "o.csv").is_file()
    else:
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert not (tmp_path / "o.csv").exists()


def test_the_ranges_hold_the_project_own_inputs():
    """Every parameter set and every suite entry is inside the ranges."""
    from terminal_entry.envs import scenarios as S
    for name in P.PARAMETER_SETS:
        load_scenario(name)
    for suite in ("train", "validation", "test"):
        for e in S.suite(suite):
            S.build_scenario(e)
    assert math.isfinite(load_scenario().t_end)
