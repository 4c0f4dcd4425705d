"""The oracle (agents/oracle.py): at least as good as every warm start, exact
replay through the real environment, a real gain on hard scenarios, the cache,
and a small version of benchmarks/oracle_suite.py."""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import terminal_entry  # noqa: F401  (registers TerminalEntry-v0)
from terminal_entry.agents import oracle as O
from terminal_entry.envs import core as C
from terminal_entry.envs import scenarios as S
from terminal_entry.envs.vector import TerminalEntryVectorEnv

# test-suite entries with trumpet contact (the damper has authority) and large
# oracle gains at full budget (about 18 % and 15 %)
HARD = (0, 13)
# the baselines' warm starts without mpc (seconds per entry) and a short global search
SMALL = O.OracleSettings(budget_steps=8000, global_steps=4000,
                         warm_specs=tuple(s for s in O.WARM_SPECS if not s.startswith("mpc")))


@pytest.fixture(scope="module")
def entries():
    return S.suite("test")


@pytest.fixture(scope="module")
def core():
    return C.EnvCore(distribution=None)


@pytest.fixture(scope="module")
def planned(core, entries):
    """One small-budget optimization per hard scenario (shared by the tests)."""
    return {i: O.optimize_schedule(core, entries[i], SMALL) for i in HARD}


def _play(env, ctrl, entry):
    obs, _ = env.reset(options=entry)
    state, ret, start = None, 0.0, True
    while True:
        a, state = ctrl.predict(obs, state, episode_start=np.array([start]))
        start = False
        obs, r, term, trunc, info = env.step(a)
        ret += r
        if term or trunc:
            return ret, info


def test_at_least_every_warm_start(planned):
    for i, res in planned.items():
        assert len(res.warm_starts) >= O.N_CONSTANT + 1
        assert res.ret >= max(res.warm_starts.values())
        assert res.best_warm_return == max(res.warm_starts.values())
        assert res.gain >= 0.0


def test_warm_start_returns_are_the_controllers(core, entries, planned):
    """A controller's warm-start return (its realized schedule replayed by the
    oracle's driver) equals its own rollout's return."""
    try:
        from terminal_entry.agents import make_agent
        from terminal_entry.agents.rollout import rollout
        from terminal_entry.envs.terminal_entry import TerminalEntryEnv
        kw = O.env_kwargs_of(core)
        ctrl = make_agent("best-passive", TerminalEntryEnv(distribution=None, **kw))
    except Exception as e:          # baselines not tuned in this checkout
        pytest.skip(f"best-passive not available: {e}")
    i = HARD[0]
    assert "best-passive" in planned[i].warm_starts
    ref = rollout(ctrl, [entries[i]], env_kwargs=kw).returns[0]
    assert planned[i].warm_starts["best-passive"] == pytest.approx(ref, abs=1e-9)


def test_gain_on_hard_scenarios(planned):
    gains = [res.gain_pct for res in planned.values()]
    assert max(gains) > 0.5, gains


def test_replay_through_single_env_reproduces_return(planned, entries, tmp_path):
    env = gym.make("TerminalEntry-v0", distribution=None)
    ctrl = O.OracleController(env, SMALL, cache_dir=tmp_path)
    for i, res in planned.items():
        ctrl.store(entries[i], res)              # the module's optimization, via the cache
        got = ctrl.plan(entries[i])
        assert got.ret == res.ret
        ret, info = _play(env, ctrl, entries[i])
        assert ret == pytest.approx(res.ret, abs=1e-9)
        assert info["summary"]["objective"] == pytest.approx(res.ret, abs=1e-9)


def test_vector_env_rows(planned, entries, tmp_path):
    """plan(list) gives one schedule per row of a vector environment."""
    venv = TerminalEntryVectorEnv(len(HARD), distribution=None)
    ctrl = O.OracleController(venv, SMALL, cache_dir=tmp_path)
    for i, res in planned.items():
        ctrl.store(entries[i], res)
    ctrl.plan([entries[i] for i in HARD])
    obs, _ = venv.reset(options={"scenarios": [entries[i] for i in HARD]})
    state = None
    acc = np.zeros(len(HARD))
    alive = np.ones(len(HARD), dtype=bool)
    while alive.any():                          # a row that ended is ignored from then on
        a, state = ctrl.predict(obs, state)
        obs, r, term, trunc, _ = venv.step(a)
        acc += np.where(alive, r, 0.0)
        alive &= ~term
    assert acc == pytest.approx([planned[i].ret for i in HARD], abs=1e-9)


def test_cache_round_trip(planned, core, entries, tmp_path, monkeypatch):
    i = HARD[0]
    ctrl = O.OracleController(core, SMALL, cache_dir=tmp_path)
    ctrl.store(entries[i], planned[i])
    files = list(tmp_path.glob("*.json"))
    assert len(files) == 1
    assert files[0].stem == O.cache_key(core, entries[i], SMALL)

    def boom(*a, **k):
        raise AssertionError("re-optimized although cached")

    monkeypatch.setattr(O, "optimize_schedule", boom)
    again = O.OracleController(core, SMALL, cache_dir=tmp_path).plan(entries[i])
    np.testing.assert_array_equal(again.schedule, planned[i].schedule)
    assert again.ret == planned[i].ret
    # another setting is another key; a corrupt or stale file is replanned
    assert O.cache_key(core, entries[i], O.OracleSettings(budget_steps=9000)) != files[0].stem
    data = json.loads(files[0].read_text())
    data["ret"] += 0.1                                         # stale: replay disagrees
    files[0].write_text(json.dumps(data))
    assert O.OracleController(core, SMALL, cache_dir=tmp_path).load_cached(entries[i]) is None
    files[0].write_text("{not json")
    assert O.OracleController(core, SMALL, cache_dir=tmp_path).load_cached(entries[i]) is None


def test_deterministic(core, entries, planned):
    i = HARD[1]
    again = O.optimize_schedule(core, entries[i], SMALL)
    np.testing.assert_array_equal(again.schedule, planned[i].schedule)
    assert again.rollouts == planned[i].rollouts


def test_predict_needs_plan(entries, tmp_path):
    env = gym.make("TerminalEntry-v0", distribution=None)
    ctrl = O.OracleController(env, SMALL, cache_dir=tmp_path)
    obs, _ = env.reset(options=entries[1])
    with pytest.raises(RuntimeError, match="plan"):
        ctrl.predict(obs)


def test_predict_refuses_wrong_scenario(planned, entries, tmp_path):
    env = gym.make("TerminalEntry-v0", distribution=None)
    ctrl = O.OracleController(env, SMALL, cache_dir=tmp_path)
    ctrl.store(entries[HARD[0]], planned[HARD[0]])
    ctrl.plan(entries[HARD[0]])
    obs, _ = env.reset(options=entries[HARD[1]])
    with pytest.raises(RuntimeError, match="plan"):
        ctrl.predict(obs)


def test_make_agent_oracle():
    from terminal_entry.agents import make_agent
    env = gym.make("TerminalEntry-v0", distribution=None)
    ctrl = make_agent("oracle:budget_steps=5000", env)
    assert isinstance(ctrl, O.OracleController)
    assert ctrl.settings.budget_steps == 5000
    with pytest.raises(ValueError):
        make_agent("oracle:nonsense", env)


def test_no_contact_scenario_keeps_best_constant(core, entries):
    """A scenario without trumpet contact has nothing to optimize (the damper
    cannot act): the oracle is its best warm start, at no optimization cost."""
    i = 4
    res = O.optimize_schedule(core, entries[i], O.OracleSettings(budget_steps=8000, warm_specs=()))
    assert res.window == (-1, -1)
    assert res.ret == res.best_warm_return


def test_oracle_suite_script_small(tmp_path):
    """CI version of benchmarks/oracle_suite.py (3 scenarios, small budget)."""
    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "benchmarks"))
    try:
        import oracle_suite
    finally:
        sys.path.pop(0)
    out = tmp_path / "out"
    rc = oracle_suite.main(["--suite", "test", "--n", "3", "--budget", "4000", "--out", str(out),
                            "--cache", "none", "--global-steps", "2000",
                            "--warm", "best-passive,skyhook,scheduled-passive"])
    summary = json.loads((out / "oracle_test.json").read_text())
    assert summary["n_scenarios"] == 3
    assert rc == (0 if summary["criterion_met"] else 1)
    assert summary["share_gain_above_threshold"] >= 1 / 3      # scenario 0 gains ~18 %
    assert summary["min_gain_abs"] >= 0.0
    lines = (out / "oracle_test.csv").read_text().strip().splitlines()
    assert len(lines) == 4 and "gain_pct" in lines[0]
    assert os.path.getsize(out / "oracle_test_gain.png") > 1000
