"""Baseline controllers (agents/): the interface, the laws, the tuning, the rollout."""
from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import terminal_entry  # noqa: F401  (registers TerminalEntry-v0)
from terminal_entry.envs.scenarios import suite
from terminal_entry.envs.vector import SB3VecEnv, TerminalEntryVectorEnv

from terminal_entry.agents import (TUNED_LAWS, BalanceLogic, Controller, ForceLimit, Passive, Skyhook, known_agents,
                    load_tuned, make_agent, tuned_params)
from terminal_entry.agents.base import ObservationView, Plant, action_dampers, plant_of
from terminal_entry.agents.rollout import Schedule, rollout
from terminal_entry.agents.tuning import Objective, train_sample, tune_best_passive

LOCAL = ["passive", "passive:5000", "best-passive", "asymmetric-passive", "balance", "force-limit",
         "skyhook"]
SENSOR_LOCAL = [s for s in LOCAL if s != "skyhook"]


@pytest.fixture(scope="module")
def env():
    e = gym.make("TerminalEntry-v0")
    yield e
    e.close()


@pytest.fixture(scope="module")
def sensors_env():
    e = gym.make("TerminalEntry-v0", observation="sensors")
    yield e
    e.close()


# ---------------------------------------------------------------- interface
@pytest.mark.parametrize("spec", LOCAL)
def test_predict_shapes_single_and_batch(env, spec):
    ctrl = make_agent(spec, env)
    assert isinstance(ctrl, Controller)
    obs, _ = env.reset(seed=1)
    a, state = ctrl.predict(obs)
    assert a.shape == (1,) and a.dtype == np.float32 and state is None
    assert env.action_space.contains(a)
    rng = np.random.default_rng(0)
    batch = np.tile(obs, (5, 1)) + rng.normal(0, 0.5, (5, obs.size)).astype(np.float32)
    a, _ = ctrl.predict(batch, state=None, episode_start=np.ones(5, bool), deterministic=True)
    assert a.shape == (5, 1) and a.dtype == np.float32
    assert np.all(np.abs(a) <= 1.0)


@pytest.mark.parametrize("spec", SENSOR_LOCAL)
def test_sensor_laws_run_on_both_modes_and_env_accepts_actions(sensors_env, spec):
    ctrl = make_agent(spec, sensors_env)
    assert ctrl.plant.mode == "sensors"
    obs, _ = sensors_env.reset(seed=2)
    total, done, k = 0.0, False, 0
    while not done:
        a, _ = ctrl.predict(obs)
        obs, r, term, trunc, info = sensors_env.step(a)
        total += r
        done = term or trunc
        k += 1
    assert k > 50 and math.isclose(total, info["summary"]["objective"], rel_tol=0, abs_tol=1e-6)


def test_full_state_law_refuses_sensors(sensors_env):
    with pytest.raises(ValueError, match="needs the full state"):
        make_agent("skyhook", sensors_env)
    with pytest.raises(ValueError, match="needs the full state"):
        Skyhook().bind(sensors_env.observation_space)
    with pytest.raises(ValueError, match="needs the full state"):
        Skyhook().bind(9)
    # a full-mode controller fed a sensors observation: a clear error, not garbage
    ctrl = make_agent("balance", gym.make("TerminalEntry-v0"))
    with pytest.raises(ValueError, match="'sensors' observation"):
        ctrl.predict(np.zeros(9, np.float32))


def test_unbound_controller_says_so():
    with pytest.raises(RuntimeError, match="bind"):
        Passive(3000).predict(np.zeros(16, np.float32))


def test_bind_finds_the_plant_through_wrappers(env):
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor
    ref = plant_of(env)
    assert ref.mode == "full" and ref.d_min < ref.d_nominal < ref.d_max
    for target in (env.unwrapped, TerminalEntryVectorEnv(2), VecMonitor(SB3VecEnv(2)),
                   DummyVecEnv([lambda: gym.make("TerminalEntry-v0")]), env.observation_space, 16):
        assert plant_of(target) == ref
    assert plant_of(gym.make("TerminalEntry-v0", observation="sensors")).mode == "sensors"


def test_sb3_evaluate_policy(env):
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv
    venv = DummyVecEnv([lambda: gym.make("TerminalEntry-v0")])
    for spec in ("best-passive", "skyhook"):
        ctrl = make_agent(spec, venv)
        rewards, lengths = evaluate_policy(ctrl, venv, n_eval_episodes=2, return_episode_rewards=True,
                                           warn=False)
        assert len(rewards) == 2 and all(np.isfinite(rewards)) and min(lengths) > 50


def test_passive_reproduces_constant_action(env):
    ctrl = make_agent("passive:5000", env)
    obs, _ = env.reset(seed=3)
    a, _ = ctrl.predict(obs)
    want = np.float32(env.unwrapped.damper_action(5000.0))
    assert a.tobytes() == np.array([want], np.float32).tobytes()
    # same episode with the controller and with the constant action: identical returns
    rets = []
    for policy in (lambda o: ctrl.predict(o)[0], lambda o: np.array([want], np.float32)):
        obs, _ = env.reset(seed=3)
        total, done = 0.0, False
        while not done:
            obs, r, term, trunc, info = env.step(policy(obs))
            total += r
            done = term or trunc
        assert info["damper_command"] == pytest.approx(5000.0, rel=1e-5)
        rets.append(total)
    assert rets[0] == rets[1]
    # "passive" alone: the scenario's nominal coefficient
    assert make_agent("passive", env).coefficient == plant_of(env).d_nominal


# ---------------------------------------------------------------- laws
def _dampers(ctrl, obs):
    a, _ = ctrl.predict(obs)
    return action_dampers(a[:, 0], ctrl.plant.d_min, ctrl.plant.d_max)


@pytest.mark.parametrize("d_off", [None, 12000.0])
def test_balance_logic_switches_as_its_formula_says(env, d_off):
    ctrl = BalanceLogic(gain=1.3, d_off=d_off).bind(env)
    pl = ctrl.plant
    view = ObservationView(pl)
    phi = np.array([0.01, 0.01, -0.01, -0.01, 0.0, 0.02, 0.015, 1e-4])
    dphi = np.array([0.05, -0.05, -0.05, 0.05, 0.0, -1e-4, -0.005, -0.4])
    obs = view.encode(phi_T=phi, dphi_T=dphi)
    q = view(obs)
    soft = pl.d_min if d_off is None else d_off
    with np.errstate(divide="ignore", invalid="ignore"):
        want = np.where(q.phi_T * q.dphi_T >= 0, soft,
                        np.clip(1.3 * pl.spring_moment * np.abs(q.phi_T)
                                / (pl.damper_lever ** 2 * np.abs(q.dphi_T)), soft, pl.d_max))
    got = _dampers(ctrl, obs)
    np.testing.assert_allclose(got, want, rtol=2e-6)
    # deflecting (and at rest): soft; returning: the balance coefficient, never softer
    assert np.all(got[[0, 2, 4]] == pytest.approx(soft, rel=2e-6))
    assert np.all(got[[1, 3, 5, 6, 7]] >= soft * (1 - 2e-6))
    assert got[5] == pytest.approx(pl.d_max, rel=2e-6)          # near the turning point: hard
    assert soft * 1.01 < got[6] < pl.d_max * 0.99                # in range: the balanced moment


def test_force_limit_and_skyhook_formulas(env):
    pl = plant_of(env)
    view = ObservationView(pl)
    dphi = np.array([0.0, 0.01, 0.2, -0.5, 2.0])
    obs = view.encode(dphi_T=dphi)
    got = _dampers(ForceLimit(6000.0).bind(env), obs)
    with np.errstate(divide="ignore"):
        want = np.clip(6000.0 / (pl.damper_lever * np.abs(dphi)), pl.d_min, pl.d_max)
    np.testing.assert_allclose(got, want, rtol=2e-6)
    # skyhook: hard only while sheave and trumpet move the same way
    v = np.array([0.1, 0.1, -0.1, 0.0, 0.1])
    w = np.array([0.05, -0.05, -0.05, 0.05, 0.0])
    phi1 = 0.05
    dphi1 = v / (pl.sheave_distance * math.cos(phi1))
    obs = view.encode(phi_1=phi1, dphi_1=dphi1, dphi_T=w)
    got = _dampers(Skyhook(c_sky=2e5, d_off=2000.0).bind(env), obs)
    on = np.clip(2e5 * np.abs(v) / (pl.damper_lever * np.maximum(np.abs(w), 1e-300)), 2000.0, pl.d_max)
    want = np.where(v * w > 0, on, 2000.0)
    np.testing.assert_allclose(got, want, rtol=2e-5)


def test_observation_view_decodes_physical_units(env):
    pl = plant_of(env)
    view = ObservationView(pl)
    obs = view.encode(phi_T=0.01, dphi_T=-0.1, contact_force=25000.0, speed=4.5, damper=8000.0, phi_2=0.1)
    q = view(obs)
    assert q.phi_T[0] == pytest.approx(0.01, rel=1e-6) and q.dphi_T[0] == pytest.approx(-0.1, rel=1e-6)
    assert q.contact_force[0] == pytest.approx(25000.0, rel=1e-6) and q.speed[0] == pytest.approx(4.5, rel=1e-6)
    assert q.damper[0] == pytest.approx(8000.0, rel=1e-5) and q.phi_2[0] == pytest.approx(0.1, rel=1e-6)
    # the real observation: the trumpet at rest before the mouth, the sheave's position < 0
    o, _ = env.reset(seed=0)
    q = view(o)
    assert q.phi_T[0] == 0 and q.position[0] < 0 and q.damper[0] == pytest.approx(pl.d_nominal, rel=1e-5)
    sv = ObservationView(Plant.reference("sensors"))
    with pytest.raises(ValueError, match="not observed in 'sensors' mode"):
        sv(np.zeros(9)).phi_1


class _Counter(Controller):
    """A toy controller with memory: counts the steps of each episode."""

    name = "counter"
    state_size = 1

    def damper(self, q, state):
        state = state + 1.0
        return np.full(q.n, 1000.0 * state[:, 0]), state


def test_memory_follows_the_sb3_state_convention(env):
    ctrl = _Counter().bind(env)
    obs = np.zeros((3, 16), np.float32)
    _, s = ctrl.predict(obs)                                   # state None: fresh
    assert s[:, 0].tolist() == [1, 1, 1]
    _, s = ctrl.predict(obs, state=s, episode_start=np.array([False, True, False]))
    assert s[:, 0].tolist() == [2, 1, 2]


# ---------------------------------------------------------------- registry
def test_unknown_agent_name_lists_the_known_ones(env):
    with pytest.raises(ValueError) as e:
        make_agent("hyperdamper", env)
    msg = str(e.value)
    assert "\n" not in msg and "unknown agent 'hyperdamper'" in msg
    for k in ("best-passive", "balance", "oracle", "sb3:PATH.zip"):
        assert k in msg
    assert set(known_agents()) >= {"best-passive", "skyhook", "force-limit", "asymmetric-passive"}
    for bad in ("passive:-3", "passive:abc", "balance:gain=1,zeta=2", "sb3"):
        with pytest.raises(ValueError):
            make_agent(bad, env)


def test_tuned_file_exists_and_loads(env):
    data = load_tuned()
    assert data["sample"]["suite"] == "train" and len(data["sample"]["indices"]) == data["sample"]["n"]
    assert "command" in data
    for name, (cls, names) in TUNED_LAWS.items():
        params = tuned_params(name)
        ctrl = make_agent(name, env)
        assert isinstance(ctrl, cls) and ctrl.name == name
        for k in names:
            assert getattr(ctrl, k) == pytest.approx(params[k])
    bp = data["controllers"]["best-passive"]
    assert bp["sweep"]["optimum_ge_every_point"]
    assert make_agent("balance:gain=2,d_off=1000", env).params() == {"gain": 2.0, "d_off": 1000.0}


# ---------------------------------------------------------------- rollout, tuning
def test_rollout_matches_single_env_and_is_chunk_independent(env):
    entries = suite("train")[:5]
    ctrl = make_agent("balance", env)
    a = rollout(ctrl, entries, chunk=2, record=True)
    b = rollout(ctrl, entries, chunk=16)
    assert a.returns.tobytes() == b.returns.tobytes()
    for i, s in enumerate(a.summaries):
        assert a.returns[i] == pytest.approx(s["objective"], abs=1e-9) and a.status[i] == "rail_end"
        assert len(a.actions[i]) == a.steps[i]
    # entry 0 in the single environment, the same controller
    e = gym.make("TerminalEntry-v0", distribution=None)
    obs, _ = e.reset(options=entries[0])
    total, done, k = 0.0, False, 0
    while not done:
        act, _ = ctrl.predict(obs)
        assert act[0] == a.actions[0][k]
        obs, r, term, trunc, _ = e.step(act)
        total += r
        done = term or trunc
        k += 1
    assert k == a.steps[0] and total == pytest.approx(a.returns[0], abs=1e-12)
    # replaying the recorded schedules open-loop gives the same returns
    c = rollout(Schedule(a.actions), entries, chunk=3)
    np.testing.assert_array_equal(c.returns, a.returns)


def test_best_passive_optimizer_beats_the_sweep_and_does_not_start_from_it():
    _, entries = train_sample(8, seed=1)
    pl = Plant.reference("full")
    entry, (coefs, sweep) = tune_best_passive(entries, pl, sweep_points=21, xatol=2e-3)
    best = entry["mean_return"]
    assert best >= sweep.max()
    assert entry["sweep"]["optimum_ge_every_point"]
    # the optimizer's own start: the bounded method's first golden-section point, not the sweep's best
    lo, hi = math.log(pl.d_min), math.log(pl.d_max)
    first = entry["optimizer"]["evaluations"][0][0]
    assert first == pytest.approx(math.exp(lo + (3 - math.sqrt(5)) / 2 * (hi - lo)), rel=1e-9)
    assert not np.isclose(first, coefs[int(np.argmax(sweep))], rtol=1e-3)
    # on this sample the optimum sits at the top of the range: said, and taken exactly
    if entry["at_range_bound"]:
        assert entry["bound_check"]["coefficient"] in (pl.d_min, pl.d_max)
    # the optimum is a point of the passive family on the same sample
    assert Objective(entries, Passive).mean(entry["params"]["coefficient"]) == pytest.approx(best, abs=1e-12)


def test_sb3_agent_round_trip_and_normalization(tmp_path):
    """sb3:PATH gives the saved model's own actions, on observations normalized
    with the VecNormalize statistics saved beside it."""
    import pickle

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from eval_helpers import save_random_ppo
    from terminal_entry.training.evaluate import make_env

    path = tmp_path / "model.zip"
    save_random_ppo(path)
    env = make_env({})
    venv = VecNormalize(DummyVecEnv([lambda: make_env({})]), norm_reward=False)
    venv.reset()
    for _ in range(20):
        venv.step(np.zeros((1, 1), dtype=np.float32))
    with open(tmp_path / "vecnormalize.pkl", "wb") as f:
        pickle.dump(venv, f)
    agent = make_agent(f"sb3:{path}", env)
    model = PPO.load(path, device="cpu")
    obs = np.stack([env.reset(seed=i)[0] for i in range(4)])
    want, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    got, _ = agent.predict(obs)
    np.testing.assert_array_equal(got, np.clip(want, -1, 1).astype(np.float32))
    assert agent.params()["normalized"]


def test_sb3_agent_bad_files(tmp_path):
    env = gym.make("TerminalEntry-v0")
    with pytest.raises(ValueError, match="no such model file"):
        make_agent(f"sb3:{tmp_path / 'missing.zip'}", env)
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a Stable-Baselines3 model"):
        make_agent(f"sb3:{bad}", env)
