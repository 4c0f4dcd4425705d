"""TerminalEntry-v0, the single environment (issue 3)."""
from __future__ import annotations

import math
import pickle
import re
import warnings

import numpy as np
import pytest
import gymnasium as gym
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from terminal_entry import envs
from terminal_entry.envs import core as C
from terminal_entry.envs.physics import layout as Lo
from terminal_entry.envs.physics.params import ScenarioError, load_scenario
from terminal_entry.envs.physics.run import simulate
from terminal_entry.envs.render import display_available
from terminal_entry.envs.terminal_entry import TerminalEntryEnv

from env_helpers import HANGER_SETS, hanger_params

MODES = ("full", "sensors")


def run_episode(env, actions, seed=None, options=None):
    """(observations, rewards, infos) of one episode with the given action
    sequence (cycled)."""
    obs, info = env.reset(seed=seed, options=options)
    out_o, out_r, out_i = [obs], [], [info]
    k = 0
    while True:
        obs, r, term, trunc, info = env.step(actions[k % len(actions)])
        out_o.append(obs)
        out_r.append(r)
        out_i.append(info)
        k += 1
        assert not trunc
        if term:
            return out_o, out_r, out_i


def random_actions(n=64, seed=0, lo=-1.0, hi=1.0):
    return list(np.random.default_rng(seed).uniform(lo, hi, (n, 1)).astype(np.float32))


# --------------------------------------------------------------------------
# registration

def test_registered_on_import():
    spec = gym.spec("TerminalEntry-v0")
    assert spec.entry_point == "terminal_entry.envs.terminal_entry:TerminalEntryEnv"
    assert spec.vector_entry_point == "terminal_entry.envs.vector:TerminalEntryVectorEnv"
    env = gym.make("TerminalEntry-v0")
    assert isinstance(env.unwrapped, TerminalEntryEnv)
    # default: the reference set, compliant contact
    assert env.unwrapped.core.base.data == load_scenario(None).data
    env.close()


def test_make_vec_and_sb3_make_vec_env():
    from terminal_entry.envs.vector import TerminalEntryVectorEnv
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        venv = gym.make_vec("TerminalEntry-v0", num_envs=3, vectorization_mode="vector_entry_point",
                            observation="sensors")
    assert isinstance(venv, TerminalEntryVectorEnv)
    obs, _ = venv.reset(seed=1)
    assert obs.shape == (3, 9) and obs.dtype == np.float32
    venv.close()
    from stable_baselines3.common.env_util import make_vec_env
    sb = make_vec_env("TerminalEntry-v0", n_envs=2, seed=0)
    obs = sb.reset()
    assert obs.shape == (2, 16)
    obs, rew, done, infos = sb.step(np.zeros((2, 1), np.float32))
    assert obs.shape == (2, 16) and rew.shape == (2,) and "reward_energy" in infos[0]
    sb.close()


# --------------------------------------------------------------------------
# the checkers: no warnings, every observation mode and hanger

@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("hanger", HANGER_SETS)
def test_env_checkers_pass_without_warnings(mode, hanger):
    params = hanger_params(hanger)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make("TerminalEntry-v0", params=params, observation=mode)
        check_env(env.unwrapped)
        env.close()
        sb3_check_env(TerminalEntryEnv(params=params, observation=mode), warn=True)
    said = [str(w.message) for w in caught]
    if not display_available():
        # Gymnasium's checker renders a render_mode="human" copy: without a
        # display the environment says once that nothing is shown
        # (tests/test_render.py); that is the one warning allowed here
        said = [m for m in said if "render_mode='human' shows nothing" not in m]
    assert said == []


@pytest.mark.parametrize("hanger", HANGER_SETS)
def test_observation_fixed_length_padded_and_encoded(hanger):
    env = TerminalEntryEnv(params=hanger_params(hanger), distribution=None)
    obs, _ = env.reset(seed=0)
    nb = env.scenario.nbodies
    assert obs.shape == (16,) and obs.dtype == np.float32
    assert np.all(obs[nb:3] == 0.0) and np.all(obs[3 + nb:6] == 0.0)
    assert list(obs[13:16]) == [1.0 if i == nb - 1 else 0.0 for i in range(3)]
    env_s = TerminalEntryEnv(params=hanger_params(hanger), distribution=None, observation="sensors")
    obs_s, _ = env_s.reset(seed=0)
    assert obs_s.shape == (9,) and list(obs_s[6:9]) == list(obs[13:16])
    # the same physical channels in both modes
    assert obs_s[0] == obs[6] and obs_s[4] == obs[8] and obs_s[5] == obs[9]


def test_spaces_and_dtypes():
    env = TerminalEntryEnv()
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    assert env.observation_space.dtype == np.float32
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    for o, *_ in [env.step(a) for a in random_actions(20)]:
        assert o.dtype == np.float32 and env.observation_space.contains(o)


# --------------------------------------------------------------------------
# determinism and pickling

@pytest.mark.parametrize("kwargs", [{}, {"observation": "sensors", "sensor_noise": 0.05, "sensor_delay": 0.02}])
def test_same_seed_same_actions_bitwise_identical(kwargs):
    acts = random_actions(50, seed=7)
    a = run_episode(TerminalEntryEnv(**kwargs), acts, seed=123)
    b = run_episode(TerminalEntryEnv(**kwargs), acts, seed=123)
    assert len(a[0]) == len(b[0])
    for x, y in zip(a[0], b[0]):
        assert x.tobytes() == y.tobytes()
    assert a[1] == b[1]
    assert a[2][-1]["summary"] == b[2][-1]["summary"]
    c = run_episode(TerminalEntryEnv(**kwargs), acts, seed=124)
    assert c[2][0]["overrides"] != a[2][0]["overrides"]


def test_pickle_mid_episode_continues_identically():
    env = TerminalEntryEnv(observation="sensors", sensor_noise=0.01)
    env.reset(seed=5)
    acts = random_actions(300, seed=1)
    for a in acts[:40]:
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    for a in acts[40:]:
        o1, r1, t1, _, i1 = env.step(a)
        o2, r2, t2, _, i2 = clone.step(a)
        assert o1.tobytes() == o2.tobytes() and r1 == r2 and t1 == t2
        if t1:
            assert i1["summary"] == i2["summary"]
            break
    # a made (wrapped) environment pickles too
    made = gym.make("TerminalEntry-v0")
    made.reset(seed=0)
    pickle.loads(pickle.dumps(made)).step(np.zeros(1, np.float32))


# --------------------------------------------------------------------------
# the reward is the designer's objective

@pytest.mark.parametrize("weights", [None, {"energy": 2.0, "peak": 0.3}])
@pytest.mark.parametrize("hanger", ["reference", "gondola_double"])
def test_return_equals_objective(weights, hanger):
    env = TerminalEntryEnv(params=hanger_params(hanger), reward_weights=weights)
    # a swing that reaches the wall (the envelope also draws calm entries that never touch it)
    _, rewards, infos = run_episode(env, random_actions(80, seed=3), seed=11, options={"swing.amplitude": 0.15})
    s = infos[-1]["summary"]
    assert infos[-1]["status"] == "rail_end"
    w = {"energy": 1.0, "peak": 1.0, **(weights or {})}
    e_ref = infos[0]["E_ref"]
    objective = w["energy"] * s["energy_transferred"] / e_ref - w["peak"] * s["peak_contact_force"] / C.DEFAULT_F_REF
    ret = math.fsum(rewards)
    assert s["peak_contact_force"] > 0.0
    assert ret == pytest.approx(objective, rel=1e-6)
    assert s["objective"] == pytest.approx(objective, rel=1e-12)
    # every term is in info and they add up
    for i in infos[1:]:
        assert i["reward_energy"] == pytest.approx(w["energy"] * i["energy_removed"] / e_ref, rel=1e-12, abs=1e-15)
        assert i["reward_peak"] == pytest.approx(-w["peak"] * i["peak_rise"] / C.DEFAULT_F_REF, rel=1e-12, abs=1e-15)
        assert i["peak_rise"] >= 0.0
    assert sum(r for r in rewards) == pytest.approx(
        sum(i["reward_energy"] + i["reward_peak"] for i in infos[1:]), rel=1e-9)
    assert sum(i["peak_rise"] for i in infos[1:]) == pytest.approx(s["peak_contact_force"], rel=1e-9)
    # trumpet and rail reported apart, the peak counts both
    assert s["peak_contact_force"] == pytest.approx(max(s["peak_contact_force_trumpet"],
                                                        s["peak_contact_force_rail"]), rel=0.05)
    for k in ("energy_transferred", "residual_swing", "contact_time", "damper_work"):
        assert k in s


def test_reference_energy_is_the_design_swing():
    env = TerminalEntryEnv(distribution=None)
    design = {"swing.amplitude": 0.2, "swing.phase": 0.0}
    _, info = env.reset(seed=0, options={"swing.amplitude": 0.05, "swing.phase": 1.0})
    e_ref = info["E_ref"]
    # E_ref does not depend on the episode's swing: it is the design swing's energy
    from terminal_entry.envs.physics.pack import initial_state, pack
    from terminal_entry.envs.physics.chain import vehicle_energy
    s = load_scenario(None, design)
    assert e_ref == pytest.approx(vehicle_energy(pack(s), initial_state(s)), rel=1e-12)
    _, info = env.reset(seed=0, options=design)
    assert info["E_ref"] == e_ref


# --------------------------------------------------------------------------
# a constant action reproduces the simulator's passive run

# The environment ends its integration steps on its control steps, the
# simulator on its output rows: the two step sequences differ, so they agree
# to the integrator's accuracy (benchmarks/convergence.py), not to rounding.
INTEGRATION_RTOL = 1e-3


def _compare_to_simulate(env, action, scenario_d, rtol=INTEGRATION_RTOL, options=None):
    obs, info = env.reset(seed=0, options=options)
    s = env.scenario
    d = env.damper_coefficient(action)
    ref = simulate(s.replace({"trumpet.damper.coefficient": scenario_d if scenario_d else d}))
    cols = ref.columns
    t = cols["t"]
    names = ["phi_1", "phi_2", "phi_3", "dphi_1", "dphi_2", "dphi_3", "phi_T", "dphi_T",
             "W_damper", "W_joints", "W_contact", "W_rope"]
    idx = [Lo.S_PHI, Lo.S_PHI + 1, Lo.S_PHI + 2, Lo.S_DPHI, Lo.S_DPHI + 1, Lo.S_DPHI + 2,
           Lo.S_PHIT, Lo.S_DPHIT, Lo.S_WD, Lo.S_WJ, Lo.S_WC, Lo.S_WR]
    nb = s.nbodies
    rows = 0
    while True:
        _, _, term, _, info = env.step(action)
        st = env.state
        r = int(np.argmin(np.abs(t - st[0])))
        assert t[r] == pytest.approx(st[0], abs=1e-12), "the env's step ends on the simulator's grid"
        for n, i in zip(names, idx):
            if n[-1].isdigit() and int(n[-1]) > nb:
                continue
            scale = np.max(np.abs(cols[n])) + 1e-300
            assert abs(st[1 + i] - cols[n][r]) <= rtol * scale, (n, st[0])
        rows += 1
        if term:
            break
    assert env.state[0] == s.t_end and t[-1] == s.t_end
    summ = info["summary"]
    for k in ("peak_contact_force", "peak_contact_force_trumpet", "peak_contact_force_rail",
              "energy_transferred", "damper_work", "residual_swing", "contact_time"):
        assert summ[k] == pytest.approx(ref.summary[k], rel=rtol, abs=1e-9), k
    return rows


@pytest.mark.parametrize("hanger", HANGER_SETS)
def test_ideal_constant_action_reproduces_simulate(hanger):
    env = TerminalEntryEnv(params=hanger_params(hanger), distribution=None, actuator_tau=0.0)
    a = np.array([0.37], np.float32)
    # at the coefficient the float32 action maps to
    _compare_to_simulate(env, a, None)


@pytest.mark.parametrize("speed", [3.7, 5.55])
def test_last_partial_step_is_on_the_simulators_grid(speed):
    # t_end off the control grid and off the output grid: the last step is cut at t_end
    env = TerminalEntryEnv(distribution=None, actuator_tau=0.0)
    env.reset(options={"speed": speed})
    t_end = env.scenario.t_end
    assert abs(t_end / 0.01 - round(t_end / 0.01)) > 1e-3 and abs(t_end / 1e-3 - round(t_end / 1e-3)) > 1e-3
    _compare_to_simulate(env, np.array([-0.8], np.float32), None, options={"speed": speed})


def test_constant_action_matches_simulate_within_float32_rounding():
    env = TerminalEntryEnv(distribution=None, actuator_tau=0.0)
    env.reset(seed=0)
    d_nominal = 20000.0
    a = np.array([env.damper_action(d_nominal)], np.float32)   # rounds the action to float32
    assert abs(env.damper_coefficient(a) / d_nominal - 1.0) < 1e-6
    _compare_to_simulate(env, a, d_nominal)


def test_lagging_actuator_started_at_the_command_reproduces_simulate():
    env0 = TerminalEntryEnv(distribution=None)
    env0.reset(seed=0)
    a = np.array([-0.4], np.float32)
    d = env0.damper_coefficient(a)
    # the actuator starts at the scenario's passive coefficient: set it to the command
    env = TerminalEntryEnv(params={"trumpet": {"damper": {"coefficient": d}}}, distribution=None,
                           actuator_tau=0.015)
    _compare_to_simulate(env, a, None)


def test_actuator_lag_is_first_order():
    tau, dt = 0.015, 0.01
    env = TerminalEntryEnv(distribution=None, actuator_tau=tau)
    env.reset(seed=0)
    d0 = env.scenario.data["trumpet"]["damper"]["coefficient"]
    _, _, _, _, info = env.step(np.array([1.0], np.float32))
    dmax = env.scenario.data["trumpet"]["damper"]["max"]
    assert info["damper_command"] == dmax
    assert info["damper"] == pytest.approx(dmax + (d0 - dmax) * math.exp(-dt / tau), rel=1e-12)
    ideal = TerminalEntryEnv(distribution=None, actuator_tau=0.0)
    ideal.reset(seed=0)
    assert ideal.step(np.array([1.0], np.float32))[4]["damper"] == dmax


# --------------------------------------------------------------------------
# action map, bad input

def test_action_map_is_logarithmic_and_clipped():
    env = TerminalEntryEnv(distribution=None, actuator_tau=0.0)
    env.reset(seed=0)
    dmp = env.scenario.data["trumpet"]["damper"]
    dmin, dmax = dmp["min"], dmp["max"]
    assert env.damper_coefficient([-1.0]) == dmin
    assert env.damper_coefficient([1.0]) == dmax
    assert env.damper_coefficient([0.0]) == pytest.approx(math.sqrt(dmin * dmax), rel=1e-12)
    assert env.damper_coefficient([3.0]) == dmax and env.damper_coefficient([-7.0]) == dmin
    assert env.damper_action(env.damper_coefficient([0.3])) == pytest.approx(0.3, abs=1e-12)
    _, _, _, _, info = env.step(np.array([5.0], np.float32))
    assert info["damper_command"] == dmax and info["damper"] == dmax


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite_action_raises(bad):
    env = TerminalEntryEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([bad], np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(2, np.float32))


@pytest.mark.parametrize("kwargs, key", [
    ({"observation": "pixels"}, "observation"),
    ({"control_dt": -1.0}, "control_dt"),
    ({"actuator_tau": -0.1}, "actuator_tau"),
    ({"reward_weights": {"energy": 1.0, "speed": 2.0}}, "reward_weights.speed"),
    ({"reward_weights": {"peak": -1.0}}, "reward_weights.peak"),
    ({"reference_force": 0.0}, "reference_force"),
    ({"sensor_noise": 0.1}, "sensor_noise"),
    ({"observation": "sensors", "sensor_delay": 0.015}, "sensor_delay"),
    ({"params": "monorail"}, "params"),
    ({"params": {"speed": -3.0}}, "params.speed"),
    ({"params": {"trumpet": {"damper": {"maximum": 1.0}}}}, "params.trumpet.damper.maximum"),
    ({"distribution": {"speed": (1.0, 0.5)}}, "distribution.speed"),
    ({"distribution": "holdout"}, "distribution.suite"),
    ({"render_mode": "ascii"}, "render_mode"),
])
def test_invalid_constructor_arguments_name_the_key(kwargs, key):
    with pytest.raises(ValueError) as e:
        TerminalEntryEnv(**kwargs)
    assert str(e.value).startswith(key), str(e.value)


@pytest.mark.parametrize("options, key", [
    ({"speeed": 3.0}, "speeed"),
    ({"speed": -1.0}, "speed"),
    ({"vehicle.bodies.5.masses.0.mass": 1.0}, "vehicle.bodies.5.masses.0.mass"),
    ({"trumpet.damper.coefficient": 1e6}, "trumpet.damper.coefficient"),
    ({"swing.amplitude": "large"}, "swing.amplitude"),
    ({"numerics.contact_step": 1.0}, "numerics.contact_step"),
])
def test_invalid_reset_options_name_the_key(options, key):
    env = TerminalEntryEnv()
    with pytest.raises(ScenarioError) as e:
        env.reset(seed=0, options=options)
    assert e.value.key == key


def test_reset_options_set_keys_exactly():
    env = TerminalEntryEnv()
    opts = {"speed": 4.25, "swing.amplitude": 0.1, "swing.phase": 0.5,
            "vehicle.bodies.1.masses.0.mass": 612.0}
    _, info = env.reset(seed=0, options=opts)
    d = env.scenario.data
    assert d["speed"] == 4.25 and d["swing"]["amplitude"] == 0.1 and d["swing"]["phase"] == 0.5
    assert d["vehicle"]["bodies"][1]["masses"][0]["mass"] == 612.0
    for k, v in opts.items():
        assert info["overrides"][k] == v
    # the draw still varies what the options leave open, reproducibly
    env.reset(seed=1, options={"speed": 4.25})
    assert env.scenario.data["speed"] == 4.25
    env.reset(options={})


def test_episode_ends_at_t_end_and_step_after_end_raises():
    env = TerminalEntryEnv(distribution=None)
    obs, r, infos = run_episode(env, [np.zeros(1, np.float32)])
    s = env.scenario
    assert infos[-1]["t"] == s.t_end
    assert len(r) == math.ceil(s.t_end / 0.01 - 1e-9)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1, np.float32))


def test_mouth_too_narrow_terminates_with_status():
    env = TerminalEntryEnv(distribution=None)
    # a mouth narrower than the sheave's swing (2 cm against its 0.2 rad swing)
    n = len(env.core.base.data["trumpet"]["profile"]["stations"])
    narrow = list(np.linspace(0.012, 0.02, n))
    _, r, infos = run_episode(env, [np.zeros(1, np.float32)],
                              options={"swing.amplitude": 0.2, "swing.phase": 0.0,
                                       "trumpet.profile.half_width": narrow})
    assert infos[-1]["status"] == "mouth_outside"
    assert infos[-1]["summary"]["status"] == "mouth_outside"
    assert infos[-1]["t"] < env.scenario.t_end


def test_suite_distribution_draws_suite_entries():
    from terminal_entry.envs.scenarios import suite
    entries = suite("validation")
    env = TerminalEntryEnv(distribution="validation")
    for seed in range(3):
        _, info = env.reset(seed=seed)
        assert info["overrides"] in entries


def test_sensor_delay_shifts_measurements():
    acts = random_actions(40, seed=2)
    plain = run_episode(TerminalEntryEnv(observation="sensors"), acts, seed=9)[0]
    delayed = run_episode(TerminalEntryEnv(observation="sensors", sensor_delay=0.02), acts, seed=9)[0]
    assert len(plain) == len(delayed)
    for k in range(len(plain)):
        src = plain[max(k - 2, 0)]
        assert np.array_equal(delayed[k][:6], src[:6])
        assert np.array_equal(delayed[k][6:], plain[k][6:])


# --------------------------------------------------------------------------
# docstring, rendering

def test_docstring_has_gymnasium_sections():
    doc = TerminalEntryEnv.__doc__
    for section in ("Description", "Action Space", "Observation Space", "Rewards", "Starting State",
                    "Episode End", "Info", "Arguments", "Version History"):
        assert re.search(rf"^\s*## {section}\s*$", doc, re.M), section


def test_render_rgb_array():
    pytest.importorskip("matplotlib")
    env = gym.make("TerminalEntry-v0", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(1, np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    env.close()


def test_record_video(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo
    folder = tmp_path / "videos"
    env = RecordVideo(gym.make("TerminalEntry-v0", render_mode="rgb_array"), str(folder),
                      episode_trigger=lambda e: True, disable_logger=True)
    run_episode(env, [np.zeros(1, np.float32)], seed=0)
    env.close()
    assert list(folder.glob("*.mp4"))


def _doc_table(doc: str, header: str) -> list[list[str]]:
    """Rows of the markdown table whose header line starts with ``header``."""
    lines = [ln.strip() for ln in doc.splitlines()]
    i = next(k for k, ln in enumerate(lines) if ln.startswith(header))
    rows = []
    for ln in lines[i + 2:]:
        if not ln.startswith("|"):
            break
        rows.append([c.strip() for c in ln.strip("|").split("|")])
    return rows


def test_docstring_tables_match_the_spaces_info_and_signature():
    """The Gymnasium-style tables of the docstring say what the code does:
    per-channel bounds, the info keys of reset and step, every argument with
    its default."""
    import inspect
    doc = TerminalEntryEnv.__doc__
    sections = doc.split("``observation=")
    for mode in ("full", "sensors"):
        env = TerminalEntryEnv(observation=mode)
        part = next(s for s in sections if s.startswith(f'"{mode}"'))
        rows = _doc_table(part, "| Num")
        space = env.observation_space
        assert [int(r[0]) for r in rows] == list(range(space.shape[0]))
        assert np.array_equal([float(r[3]) for r in rows], space.low)
        assert np.array_equal([float(r[4]) for r in rows], space.high)
    env = TerminalEntryEnv()
    _, info = env.reset(seed=3)
    tables = doc.split("## Info")[1].split("## Arguments")[0].split("``step`` returns")
    assert {r[0] for r in _doc_table(tables[0], "| key")} == set(info)
    step_keys = {r[0] for r in _doc_table(tables[1], "| key")}
    _, _, term, _, info = env.step(np.zeros(1, np.float32))
    assert set(info) == step_keys - {"status", "summary"}
    while not term:
        _, _, term, _, info = env.step(np.zeros(1, np.float32))
    assert set(info) == step_keys
    args = {r[0].strip("`"): r[2].strip("`") for r in _doc_table(doc.split("## Arguments")[1], "| argument")}
    sig = inspect.signature(TerminalEntryEnv.__init__).parameters
    assert set(args) == set(sig) - {"self"}
    for name, text in args.items():
        default = sig[name].default
        assert (text == "None" and default is None) or float(text) == default if not isinstance(default, str) \
            else text == f'"{default}"', name
