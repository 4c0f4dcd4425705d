"""TerminalEntry-v0, the native vector environment and its SB3 adapter (issue 3)."""
from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
import gymnasium as gym
from gymnasium.vector import AutoresetMode

from terminal_entry import envs
from terminal_entry.envs.terminal_entry import TerminalEntryEnv
from terminal_entry.envs import core as C
from terminal_entry.envs.vector import PARALLEL_MIN_ROWS, SB3VecEnv, TerminalEntryVectorEnv

from env_helpers import hanger_params

TOL = 1e-12


def lockstep(n, steps, seed, kwargs, mode=AutoresetMode.NEXT_STEP, parallel=False):
    """Step a vector env and n single envs with the same actions, the singles
    autoreset the way ``mode`` defines; compare everything."""
    venv = TerminalEntryVectorEnv(n, autoreset_mode=mode, **kwargs)
    if parallel:   # the multi-threaded kernel (used from PARALLEL_MIN_ROWS rows on)
        venv._kernel = C.batch_step
    singles = [TerminalEntryEnv(**kwargs) for _ in range(n)]
    obs, _ = venv.reset(seed=seed)
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=seed + i)
        assert np.abs(o - obs[i]).max() <= TOL
    rng = np.random.default_rng(seed)
    pending = [False] * n
    ends = 0
    for _ in range(steps):
        acts = rng.uniform(-1.2, 1.2, (n, 1)).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(acts)
        assert obs.dtype == np.float32 and rew.shape == (n,) and not trunc.any()
        for i, e in enumerate(singles):
            if mode == AutoresetMode.NEXT_STEP and pending[i]:
                o, _ = e.reset()
                r, t, si = 0.0, False, None
            else:
                o, r, t, _, si = e.step(acts[i])
            if mode == AutoresetMode.SAME_STEP and t:
                assert np.abs(info["final_obs"][i] - o).max() <= TOL
                assert info["_final_obs"][i]
                assert info["final_info"]["summary"]["objective"][i] == pytest.approx(
                    si["summary"]["objective"], rel=TOL)
                o, _ = e.reset()
            pending[i] = t
            ends += t
            assert np.abs(o - obs[i]).max() <= TOL
            assert abs(r - rew[i]) <= TOL * max(1.0, abs(r))
            assert t == term[i]
            if si is not None:
                assert info["_reward_energy"][i]
                assert abs(info["reward_energy"][i] - si["reward_energy"]) <= TOL
                assert abs(info["peak_rise"][i] - si["peak_rise"]) <= TOL * max(1.0, si["peak_rise"])
                if t and mode == AutoresetMode.NEXT_STEP:
                    assert info["summary"]["objective"][i] == pytest.approx(si["summary"]["objective"], rel=TOL)
                    assert info["status"][i] == si["status"]
    return ends


@pytest.mark.parametrize("parallel", [False, True])
def test_vector_equals_single_in_lockstep_with_next_step_autoreset(parallel):
    # speeds vary, so rows end at different steps
    ends = lockstep(4, 560, seed=21, kwargs={}, parallel=parallel)
    assert ends >= 8          # autoreset exercised on every row, more than once


def test_parallel_and_serial_kernels_agree_bitwise():
    a = TerminalEntryVectorEnv(PARALLEL_MIN_ROWS)
    b = TerminalEntryVectorEnv(PARALLEL_MIN_ROWS)
    assert a._kernel is C.batch_step
    b._kernel = C.batch_step_serial
    a.reset(seed=2)
    b.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(230):
        acts = rng.uniform(-1, 1, (PARALLEL_MIN_ROWS, 1)).astype(np.float32)
        ra, rb = a.step(acts), b.step(acts)
        for u, v in zip(ra[:3], rb[:3]):
            assert u.tobytes() == v.tobytes()


def test_vector_equals_single_same_step_autoreset_sensors_with_noise():
    ends = lockstep(3, 450, seed=4, kwargs={"observation": "sensors", "sensor_noise": 0.02,
                                            "sensor_delay": 0.01, "params": hanger_params("gondola_double")},
                    mode=AutoresetMode.SAME_STEP)
    assert ends >= 4


def test_disabled_autoreset_and_reset_mask():
    venv = TerminalEntryVectorEnv(2, autoreset_mode="Disabled", distribution=None)
    venv.reset(seed=0, options={"scenarios": [{"speed": 6.0}, {"speed": 3.0}]})
    acts = np.zeros((2, 1), np.float32)
    while True:
        _, _, term, _, info = venv.step(acts)
        if term[0]:
            break
    assert not term[1] and info["status"][0] == "rail_end" and info["_summary"][0]
    with pytest.raises(RuntimeError, match="reset_mask"):
        venv.step(acts)
    obs, info = venv.reset(options={"reset_mask": np.array([True, False])})
    assert info["_E_ref"].tolist() == [True, False]
    s = venv.scenarios[0]
    assert obs[0, 8] == pytest.approx(-s.data["approach"] / s.length, rel=1e-6)   # row 0 back at the start
    assert venv.row_state(0)[0] == 0.0 and venv.row_state(1)[0] > 0.0
    venv.step(acts)


def test_vector_bitwise_reproducible_and_pickles():
    def roll(v, k):
        out = []
        rng = np.random.default_rng(3)
        for _ in range(k):
            out.append(v.step(rng.uniform(-1, 1, (v.num_envs, 1)).astype(np.float32))[:3])
        return out

    a = TerminalEntryVectorEnv(5)
    b = TerminalEntryVectorEnv(5)
    a.reset(seed=9)
    b.reset(seed=9)
    ra, rb = roll(a, 230), roll(b, 230)
    for x, y in zip(ra, rb):
        for u, v in zip(x, y):
            assert u.tobytes() == v.tobytes()
    c = pickle.loads(pickle.dumps(a))
    for x, y in zip(roll(a, 50), roll(c, 50)):
        for u, v in zip(x, y):
            assert u.tobytes() == v.tobytes()


def test_make_vec_vector_entry_point_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        venv = gym.make_vec("TerminalEntry-v0", num_envs=2, vectorization_mode="vector_entry_point",
                            params=hanger_params("chair"))
        assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        assert venv.single_observation_space == TerminalEntryEnv().observation_space
        obs, _ = venv.reset(seed=0)
        assert venv.observation_space.contains(obs)
        assert venv.unwrapped.scenarios[0].nbodies == 1
        venv.step(venv.action_space.sample())
        venv.close()


def test_vector_bad_actions():
    venv = TerminalEntryVectorEnv(3)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"rows \[1\]"):
        venv.step(np.array([[0.0], [np.nan], [0.0]], np.float32))
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((2, 1), np.float32))
    with pytest.raises(ValueError, match="num_envs"):
        TerminalEntryVectorEnv(0)
    with pytest.raises(ValueError, match="autoreset_mode"):
        TerminalEntryVectorEnv(2, autoreset_mode="sometimes")


def test_sb3_adapter_matches_vector_env_and_trains():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    sb = SB3VecEnv(3)
    sb.seed(17)
    obs = sb.reset()
    ref = TerminalEntryVectorEnv(3, autoreset_mode=AutoresetMode.SAME_STEP)
    robs, _ = ref.reset(seed=17)
    assert np.array_equal(obs, robs)
    acts = np.full((3, 1), 0.2, np.float32)
    done_seen = False
    for _ in range(260):
        obs, rew, done, infos = sb.step(acts)
        robs, rrew, rterm, _, rinfo = ref.step(acts)
        assert np.array_equal(obs, robs) and np.allclose(rew, rrew) and np.array_equal(done, rterm)
        assert len(infos) == 3 and "reward_peak" in infos[0]
        for i in np.flatnonzero(done):
            done_seen = True
            assert np.array_equal(infos[i]["terminal_observation"], rinfo["final_obs"][i])
            assert infos[i]["TimeLimit.truncated"] is False
            assert "peak_contact_force" in infos[i]["summary"]
    assert done_seen
    model = PPO("MlpPolicy", VecMonitor(SB3VecEnv(4)), n_steps=64, batch_size=64, n_epochs=1, seed=0,
                device="cpu")
    model.learn(256)


def test_sb3_adapter_attributes_and_methods_per_index_as_dummy_vec_env():
    """get_attr / set_attr / env_method act on the indexed entries only, as
    DummyVecEnv does on its sub-environments, and reach the single
    environment's own methods."""
    from stable_baselines3.common.vec_env import DummyVecEnv
    sb = SB3VecEnv(3)
    dummy = DummyVecEnv([lambda: TerminalEntryEnv() for _ in range(3)])
    sb.seed(5)
    dummy.seed(5)
    sb.reset()
    dummy.reset()
    for _ in range(40):
        acts = np.array([[-0.5], [0.0], [0.7]], np.float32)
        sb.step(acts)
        dummy.step(acts)
    for vec in (sb, dummy):
        assert len(vec.get_attr("scenario")) == 3 and len(vec.get_attr("scenario", [2])) == 1
    speeds = [s.data["speed"] for s in sb.get_attr("scenario")]
    assert speeds == [s.data["speed"] for s in dummy.get_attr("scenario")]
    assert len(set(speeds)) == 3          # three different entries, not one vector thrice
    for vec in (sb, dummy):
        summaries = vec.env_method("episode_summary", indices=[0, 2])
        assert len(summaries) == 2 and "peak_contact_force" in summaries[0]
    a = [s["peak_contact_force"] for s in sb.env_method("episode_summary")]
    b = [s["peak_contact_force"] for s in dummy.env_method("episode_summary")]
    assert np.allclose(a, b, rtol=1e-12, atol=0)
    sa, da = sb.get_attr("state", 1)[0], dummy.get_attr("state", 1)[0]
    assert np.allclose(sa, da, rtol=0, atol=1e-12)
    assert sb.env_method("damper_coefficient", 0.0, indices=1) == \
        dummy.env_method("damper_coefficient", 0.0, indices=1)
    # set_attr honours indices: only entry 1 gets the value
    for vec in (sb, dummy):
        vec.set_attr("tag", "x", indices=[1])
        assert vec.get_attr("tag", 1) == ["x"]
        with pytest.raises(AttributeError):
            vec.get_attr("tag", 0)
    with pytest.raises(AttributeError, match="damper_cofficient"):
        sb.env_method("damper_cofficient", 0.0)
    with pytest.raises(IndexError, match="indices"):
        sb.get_attr("scenario", [3])
    with pytest.raises(ValueError, match="observation_space"):
        sb.set_attr("observation_space", None, indices=[0])
    assert sb.get_attr("observation_space")[0] == dummy.get_attr("observation_space")[0]
