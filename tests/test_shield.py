"""The load check around another controller (``shield:SPEC``, agents/shield.py)
and the numpy forward of an SB3 policy it rolls out."""
from __future__ import annotations

import numpy as np
import pytest

import terminal_entry  # noqa: F401  (registers TerminalEntry-v0)
from terminal_entry.agents import make_agent
from terminal_entry.agents.rollout import rollout
from terminal_entry.agents.shield import parse_shield
from terminal_entry.envs.scenarios import suite
from terminal_entry.envs.terminal_entry import TerminalEntryEnv

from conftest import cli


CARRIER = "vehicle.bodies.1.masses.0"
# two fast (short), large-swing train entries with contact: a full and a half-loaded carrier
# a shipped memoryless policy (ES; it was `learned` until the fourth final run, whose choice keeps a memory)
ES = "sb3:models/es_edges/TerminalEntry-v0_1/model.zip"
ENTRIES = [{"speed": 6.88, f"{CARRIER}.mass": 1192.4, f"{CARRIER}.inertia": 1013.54, "swing.amplitude": 0.24,
            "swing.phase": 0.0292},
           {"speed": 6.834, f"{CARRIER}.mass": 923.9, f"{CARRIER}.inertia": 785.32, "swing.amplitude": 0.1703,
            "swing.phase": 6.2252}]


def _fast_entries(n=2):
    """The fastest train entries (short episodes)."""
    return sorted(suite("train"), key=lambda e: -e["speed"])[:n]


@pytest.mark.parametrize("spec, key", [("shield", "give the controller"), ("shield:", "give the controller"),
                                       ("shield[replan=0]:learned", "replan"),
                                       ("shield[every=3]:learned", "every=3"),
                                       ("shield[replan=2:learned", "expected shield"),
                                       ("shield[loads=some]:learned", "loads='some'"),
                                       ("shield[floor=0]:learned", "floor='0'"),
                                       ("shield[floor=high]:learned", "floor='high'"),
                                       ("shield[coarse=2.5]:learned", "coarse='2.5'"),
                                       ("shield:shield:learned", "around a shield")])
def test_bad_shield_specs_are_named(spec, key):
    with pytest.raises(ValueError, match=key):
        make_agent(spec, TerminalEntryEnv())


def test_parse_shield_settings_and_inner():
    assert parse_shield("shield[replan=2,lead=5]:sb3:a/b.zip") == (
        {"replan": 2, "lead": 5, "loads": "range", "floor": 0.05, "coarse": 1.0}, "sb3:a/b.zip")
    assert parse_shield("shield:learned") == ({"replan": 4, "lead": 10, "loads": "range", "floor": 0.05,
                                               "coarse": 1.0}, "learned")
    assert make_agent(f"shield[coarse=2]:{ES}", TerminalEntryEnv()).model.settings["coarse"] == 2.0
    assert parse_shield("shield[loads=auto]:learned")[0]["loads"] == "auto"
    # the estimate's trust test is mpc's, with the shield's floor
    assert make_agent(f"shield[loads=auto,floor=0.2]:{ES}", TerminalEntryEnv()).model.settings["floor"] == 0.2
    assert make_agent(f"shield:{ES}", TerminalEntryEnv()).model.settings["floor"] == 0.05


def test_shield_refuses_memory_and_sensors():
    with pytest.raises(ValueError, match="memory"):
        make_agent("shield:mpc", TerminalEntryEnv())
    with pytest.raises(ValueError, match="full state"):
        make_agent("shield:best-passive", TerminalEntryEnv(observation="sensors"))


def test_bad_shield_spec_on_the_command_line(capsys, tmp_path):
    rc, _, err = cli(capsys, "evaluate", "shield[replan=x]:learned", "--suite", "validation", "--episodes", 1,
                     "--out", tmp_path / "ev")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "replan" in err


def test_numpy_actor_is_the_policy():
    env = TerminalEntryEnv()
    agent = make_agent(ES, env)
    act = agent.numpy_actor()
    obs = np.random.default_rng(3).normal(scale=3.0, size=(64, agent.plant.obs_dim)).astype(np.float32)
    np.testing.assert_allclose(act(obs), agent.predict(obs)[0][:, 0], atol=1e-5)


def test_shield_of_best_passive_is_best_passive():
    """Around best-passive the check compares a plan with itself: every action
    is best-passive's, whatever the verdicts."""
    env = TerminalEntryEnv(distribution=None)
    entries = _fast_entries()
    a = rollout(make_agent("shield:best-passive", env), entries, record=True)
    b = rollout(make_agent("best-passive", env), entries, record=True)
    np.testing.assert_array_equal(a.returns, b.returns)
    for x, y in zip(a.actions, b.actions):
        np.testing.assert_array_equal(x, y)


def test_shield_overrides_a_bad_damper_and_keeps_a_good_policy():
    """A damper held at its minimum lets the swing hit the trumpet hard and
    loses to best-passive: the check rejects it where it would, and the entry
    returns at least about best-passive's. The learned policy keeps some of its own actions in these
    corner entries (fast, large swings), not all."""
    env = TerminalEntryEnv(distribution=None)
    entries = ENTRIES
    bp = rollout(make_agent("best-passive", env), entries)
    raw = rollout(make_agent("passive:1125", env), entries)
    shield = make_agent("shield:passive:1125", env)
    held = rollout(shield, entries, record=True)
    assert np.all(raw.returns < bp.returns - 1.0)                   # the premise: a bad damper
    assert np.all(held.returns >= bp.returns - 0.02)                # (here even above: the soft damper
    assert shield.stats["checks_failed"] > 0                         # is kept where it is the better one)
    pol = make_agent(f"shield:{ES}", env)
    mine = rollout(pol, entries, record=True)
    own = rollout(make_agent(ES, env), entries, record=True)
    kept = np.mean(np.concatenate([np.isclose(x, y) for x, y in zip(mine.actions, own.actions)]))
    assert 0.1 < kept < 1.0                       # its own actions where they pass, not everywhere
    assert np.all(mine.returns >= bp.returns - 0.02)
    assert pol.params()["inner"].endswith(ES.split(":", 1)[1])


def test_loads_auto_checks_the_estimate_and_its_neighbours_after_contact():
    """loads=auto: the full range until the sheave touches the trumpet, then
    mpc's online estimate (the grid load nearest the carrier's, as mpc's own
    estimate finds on these entries) and its neighbours within the range."""
    env = TerminalEntryEnv(distribution=None)
    for entry in ENTRIES:
        ctrl = make_agent("shield[loads=auto,replan=10]:best-passive", env)
        seen = []
        check_loads = ctrl.check_loads
        ctrl.check_loads = lambda q, i, state: seen.append(check_loads(q, i, state)) or seen[-1]
        rollout(ctrl, [entry])
        lo, hi = ctrl.model.carrier_range
        m = min(ctrl.model.mass_grid, key=lambda x: abs(x - entry[f"{CARRIER}.mass"]))
        assert seen[0] == ctrl.loads == (lo, 0.5 * (lo + hi), hi)
        assert seen[-1] == tuple(x for x in (m - ctrl.band, m, m + ctrl.band) if lo <= x <= hi)
        assert ctrl.stats["checks"] > 0


def _steps(ctrl, entry):
    """(observation, state before, action, state after) of every control step
    of ``ctrl`` on ``entry``, one vector-environment row."""
    from terminal_entry.envs.vector import TerminalEntryVectorEnv
    venv = TerminalEntryVectorEnv(1, autoreset_mode="NextStep")
    ctrl.bind(venv)
    obs, _ = venv.reset(seed=0, options={"scenarios": [entry]})
    state, start, out = ctrl.initial_state(1), np.ones(1, dtype=bool), []
    while True:
        before = state.copy()
        act, state = ctrl.predict(obs, state=state, episode_start=start)
        out.append((obs.copy(), before, act[:, 0].copy(), state.copy()))
        obs, _, term, trunc, _ = venv.step(act)
        start = np.zeros(1, dtype=bool)
        if term[0] or trunc[0]:
            return out


def test_a_plan_value_policy_held_for_rollouts_acts_as_it_did_at_that_step():
    """The shipped plan-value policy keeps mpc's load estimate: held as its
    memory stands after a step (rollout_actor), it takes that step's action
    on that step's observation, and its held loads are the ones it rated
    and checked under, without new evidence (the state is not touched)."""
    from terminal_entry.agents.plan_values import PlanValues
    pol = make_agent("learned", TerminalEntryEnv())
    assert isinstance(pol, PlanValues) and pol.state_size and pol.mass_input
    seen_contact = False
    for obs, before, act, after in _steps(pol, ENTRIES[0]):
        q = pol.view(obs)
        assert pol.held_loads(after, 0) == pol.loads_of(q, 0, before.copy())
        frozen = after.copy()
        np.testing.assert_array_equal(pol.rollout_actor(after[0])(obs).astype(np.float32), act)
        np.testing.assert_array_equal(after, frozen)
        seen_contact |= pol.estimator.estimated(after, 0)
    assert seen_contact                                 # the estimate moved along the entry


def test_the_shield_wraps_the_shipped_policy_with_memory():
    """shield:learned around the plan-value policy with the load estimate:
    the inner memory rides after the shield's columns, sees every step and
    records the command the plant got, the check's where it overrode; the
    entries return at least about best-passive's and keep some of the
    policy's own commands."""
    from terminal_entry.agents.mpc import S_PREV_A
    from terminal_entry.agents.shield import S_IN
    env = TerminalEntryEnv(distribution=None)
    sh = make_agent("shield:learned", env)
    assert sh.inner.state_size and sh.state_size == S_IN + sh.inner.state_size
    overridden = 0
    for entry in ENTRIES:
        steps = _steps(sh, entry)
        own = _steps(make_agent("learned", env), entry)
        for (_, _, act, after), (_, _, mine, _) in zip(steps, own):
            assert after[0, S_IN + S_PREV_A] == act[0]          # what the estimate predicts from
        overridden += sum(float(a[0]) != float(b[0]) for (_, _, a, _), (_, _, b, _) in zip(steps, own))
    assert overridden > 0 and sh.stats["checks_failed"] > 0
    bp = rollout(make_agent("best-passive", env), ENTRIES)
    mine = rollout(make_agent("shield:learned", env), ENTRIES, record=True)
    own = rollout(make_agent("learned", env), ENTRIES, record=True)
    assert np.all(mine.returns >= bp.returns - 0.02)
    kept = np.mean(np.concatenate([np.isclose(x, y) for x, y in zip(mine.actions, own.actions)]))
    assert 0.1 < kept < 1.0
