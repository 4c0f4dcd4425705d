"""Imitation of mpc by DAgger (issue 12; training/imitate.py, MPC.label):
labels are the expert's action at the same state, a tiny run writes a
policy the normal agent spec loads, the fit lowers its loss and is
deterministic under a seed, bad config keys are refused. Short entries
(6.5 to 7 m/s: about 70 steps, some 40 of them replanned) keep it fast."""
from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from terminal_entry.agents import make_agent  # noqa: E402
from terminal_entry.agents.mpc import S_STEP  # noqa: E402
from terminal_entry.training import imitate as I  # noqa: E402
from terminal_entry.training.cli import main  # noqa: E402
from terminal_entry.training.evaluate import make_env, make_vector_env  # noqa: E402

ENTRIES = [{"speed": 7.0, "swing.amplitude": 0.2, "swing.phase": 1.0, "vehicle.bodies.1.masses.0.mass": 900},
           {"speed": 6.5, "swing.amplitude": 0.12, "swing.phase": 4.0, "vehicle.bodies.1.masses.0.mass": 500}]
EXPERT = "mpc:carrier=400/1200"


def _config(tmp_path, **over):
    suite = tmp_path / "entries.yaml"
    suite.write_text(yaml.safe_dump(ENTRIES))
    cfg = {"iterations": 1, "episodes": 2, "train_suite": str(suite), "validation_suite": str(suite),
           "validation_episodes": 2, "epochs": 8, **over}
    path = tmp_path / "imitate.yml"
    path.write_text(yaml.safe_dump({"TerminalEntry-v0": cfg}))
    return path


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("imitate")
    out = tmp / "run"
    assert main(["imitate", "--config", str(_config(tmp)), "--out", str(out), "--seed", "3", "--quiet"]) == 0
    return out


def test_labels_are_the_experts_action_at_the_state():
    """Along an mpc episode: at its first replan (no plan in force) mpc plays
    the label; at every later state a fresh mpc started at that step and
    state plays the label too; outside the window the label is best-passive's."""
    venv = make_vector_env(1)
    mpc = make_agent(EXPERT, venv)
    fresh = make_agent(EXPERT, venv)
    bp = float(make_agent("best-passive", venv).predict(np.zeros(16, np.float32))[0][0])
    obs, _ = venv.reset(seed=0, options={"scenarios": [ENTRIES[0]]})
    state, k, first, checked, outside, replanned = None, 0, None, 0, 0, set()
    while True:
        q = mpc.view(obs)
        lab = mpc.label(obs, k)
        a, state = mpc.predict(obs, state=state, episode_start=np.array([k == 0]))
        if mpc.replans_at(q, 0):
            if first is None:
                first = k
                assert a[0, 0] == lab[0]
            if k % 7 == 0:            # a handful of later states, each a fresh replan
                st = fresh.initial_state(1)
                st[0, S_STEP] = k
                b, _ = fresh.predict(obs, state=st)
                assert b[0, 0] == lab[0]
                checked += 1
            replanned.add(float(lab[0]))
        else:
            assert lab[0] == np.float32(bp)
            outside += 1
        obs, _, term, _, _ = venv.step(a)
        k += 1
        if term[0]:
            break
    assert first is not None and checked >= 3 and outside > 5
    assert len(replanned) >= 2                # the labels do change inside the window


def test_tiny_run_writes_a_policy_the_agent_spec_loads(tiny_run):
    for f in ("config.yml", "args.json", "model.zip", "vecnormalize.json", "best/model.zip", "iter_0/model.zip",
              "iterations.csv", "iterations.json", "dataset.npz", "status.json", "validation/iter_0.csv",
              "validation/best-passive.csv", "validation/expert.csv"):
        assert (tiny_run / f).is_file(), f
    cfg = yaml.safe_load((tiny_run / "config.yml").read_text())["TerminalEntry-v0"]
    assert cfg["expert"] == EXPERT                     # the envelope's load range made explicit
    rows = json.loads((tiny_run / "iterations.json").read_text())
    assert len(rows) == 1 and rows[0]["beta"] == 1.0 and rows[0]["expert_share"] == 1.0
    assert np.isfinite(rows[0]["val_mean_return"])
    data = np.load(tiny_run / "dataset.npz")
    assert set(np.unique(data["entry"])) == {0, 1} and data["window"].any() and not data["window"].all()
    env = make_env()
    agent = make_agent(f"sb3:{tiny_run / 'model.zip'}", env)
    assert agent.statistics is not None
    obs, _ = env.reset(seed=0, options=ENTRIES[1])
    while True:
        a, _ = agent.predict(obs)
        assert a.shape == (1,) and -1.0 <= a[0] <= 1.0
        obs, _, term, _, _ = env.step(a)
        if term:
            break
    from terminal_entry.training.evaluate import evaluate
    res = evaluate(f"sb3:{tiny_run / 'best' / 'model.zip'}", str(tiny_run.parent / "entries.yaml"), compare=False)
    assert res["summary"]["episodes"] == 2


def _fit(tiny_run, seed, epochs=8, **over):
    data = np.load(tiny_run / "dataset.npz")
    cfg = I.resolve_config({"epochs": epochs, "batch_size": 32, "action": "continuous", **over})
    stats = I.statistics_of(data["obs"])
    model = I.new_model(cfg, seed)
    losses = I.fit(model, data["obs"], data["label"], I.sample_weights(data["window"], cfg["passive_weight"]),
                   stats, cfg, seed)
    return model, losses


def test_fit_reduces_the_training_loss(tiny_run):
    _, losses = _fit(tiny_run, 0, epochs=40, init_action=None)     # from the network's own init
    assert losses[-1] < 0.5 * losses[0] and losses[-1] == min(losses[-5:])
    _, losses = _fit(tiny_run, 0, epochs=40, init_action="best-passive")    # from best-passive: closer already
    assert losses[-1] < 0.97 * losses[0] and losses[0] < 0.5 * _fit(tiny_run, 0, 1, init_action=None)[1][0]


def test_discrete_head_fits_levels(tiny_run):
    _, losses = _fit(tiny_run, 0, epochs=30, action="discrete:16")
    assert losses[-1] < 0.5 * losses[0]
    assert I.targets(np.array([-1.0, 1.0, 0.2, 0.7]), "discrete:6").tolist() == [0, 5, 3, 4]
    # discrete:21 (configs/imitate.yml) holds mpc's six constant levels exactly and the envelope's
    # best-passive (action 0.908) within 0.01; discrete:16 holds the six levels too
    from terminal_entry.agents import tuned_params
    from terminal_entry.envs.core import action_levels, damper_to_action
    for k in (16, 21):
        lv = action_levels(f"discrete:{k}")
        assert all(np.isclose(lv[I.targets(np.array([a]), f"discrete:{k}")[0]], a) for a in np.linspace(-1, 1, 6))
    bp = damper_to_action(tuned_params("best-passive")["coefficient"], 1125.0, 180000.0)
    lv = action_levels("discrete:21")
    assert abs(lv[I.targets(np.array([bp]), "discrete:21")[0]] - bp) < 0.01


def test_episode_balance_weighs_every_episode_the_same():
    window = np.array([1, 1, 1, 1, 0, 1, 0], dtype=bool)
    eps = np.array([0, 0, 0, 0, 0, 7, 7])
    w = I.sample_weights(window, 0.5, eps)
    assert np.isclose(w[:4].sum(), w[5]) and np.isclose(w[window].mean(), 1.0)
    assert np.isclose(w[4], 0.5 * w[0]) and np.isclose(w[6], 0.5 * w[5])
    assert I.sample_weights(window, 0.5).tolist() == [1, 1, 1, 1, 0.5, 1, 0.5]


def test_fit_is_deterministic_under_a_seed(tiny_run):
    (m1, l1), (m2, l2), (m3, l3) = _fit(tiny_run, 5), _fit(tiny_run, 5), _fit(tiny_run, 6)
    assert l1 == l2 and l1 != l3
    s1, s2 = m1.policy.state_dict(), m2.policy.state_dict()
    assert all(np.array_equal(s1[k].numpy(), s2[k].numpy()) for k in s1)


def test_collection_does_not_depend_on_workers_or_blocks():
    a = I.collect(None, EXPERT, None, 1.0, 0, 0, [0, 1], ENTRIES, block=1)
    b = I.collect(None, EXPERT, None, 1.0, 0, 0, [0, 1], ENTRIES, block=2)
    for k in ("obs", "label", "window", "step", "entry", "returns"):
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.parametrize("key,value,words", [
    ("iteratons", 2, "config.iteratons: unknown setting"),
    ("beta", 1.5, "config.beta: expected a value from 0.0 to 1.0"),
    ("episodes", 0, "config.episodes: expected a value >= 1"),
    ("action", "discrete:1", "config.action:"),
    ("expert", "skyhook", "config.expert: expected an mpc spec"),
    ("expert", "mpc:mass=auto", "config.expert: mass=auto"),
    ("expert", "mpc:loads=auto", "config.expert: loads=auto"),
    ("train_suite", "envelope/test", "config.train_suite: envelope/test is held out"),
    ("validation_suite", "envelope", "config.validation_suite: envelope is held out"),
    ("net_arch", [64, "x"], "config.net_arch:"),
    ("init_action", "skyhook", "config.init_action: expected best-passive or passive:COEFFICIENT"),
    ("init_action", "best-passive", "config.init_action: starts a continuous head"),
    ("episode_balance", "yes", "config.episode_balance: expected true or false"),
])
def test_bad_config_keys_are_refused(tmp_path, capsys, key, value, words):
    out = tmp_path / "run"
    rc = main(["imitate", "--config", str(_config(tmp_path, **{key: value})), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and words in err, err
    assert not out.exists()


def test_an_existing_run_is_not_overwritten(tiny_run, capsys):
    rc = main(["imitate", "--config", str(tiny_run.parent / "imitate.yml"), "--out", str(tiny_run), "--quiet"])
    assert rc == 2 and "--out" in capsys.readouterr().err


def test_train_init_from_starts_at_the_imitation_policy(tiny_run, tmp_path, capsys):
    """terminal-entry train --init-from: the PPO run starts from the fitted
    weights (with a zero learning rate it ends there) and its statistics."""
    from terminal_entry.agents.model_files import read_policy
    cfg = {"n_envs": 1, "n_timesteps": 64, "policy": "MlpPolicy", "normalize": True, "n_steps": 64,
           "batch_size": 64, "n_epochs": 1, "learning_rate": 0.0,
           "policy_kwargs": "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]))"}
    conf = tmp_path / "ppo.yml"
    conf.write_text(yaml.safe_dump({"TerminalEntry-v0": cfg}))
    out = tmp_path / "ft"
    bc = tiny_run / "model.zip"
    assert main(["train", "--algo", "ppo", "--config", str(conf), "--init-from", str(bc), "--out", str(out),
                 "--distribution", "envelope", "--action", "discrete:16", "--eval-freq", "0", "--checkpoint-freq", "0",
                 "--no-progress-bar"]) == 0
    assert json.loads((out / "args.json").read_text())["init_from"] == str(bc.resolve())
    a, b = read_policy(bc).policy.state_dict(), read_policy(out / "model.zip").policy.state_dict()
    assert all(np.array_equal(a[k].numpy(), b[k].numpy()) for k in a)
    stats = json.loads((out / "vecnormalize.json").read_text())
    bc_stats = json.loads((tiny_run / "vecnormalize.json").read_text())
    assert stats["obs_count"] == bc_stats["obs_count"] + 65     # continued from the fit's: + the reset and 64 steps
    cfg["policy_kwargs"] = "dict(net_arch=dict(pi=[32], vf=[32]))"
    conf.write_text(yaml.safe_dump({"TerminalEntry-v0": cfg}))
    capsys.readouterr()
    rc = main(["train", "--algo", "ppo", "--config", str(conf), "--init-from", str(bc), "--action", "discrete:16",
               "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "--init-from" in err and "net_arch" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x").exists()
    rc = main(["train", "--algo", "ppo", "--init-from", str(bc), "--out", str(tmp_path / "y")])   # a Box run
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "--action discrete:16" in err and not (tmp_path / "y").exists()


def test_resume_goes_on_as_a_run_planned_that_long(tiny_run, tmp_path, capsys):
    import shutil
    from terminal_entry.agents.model_files import read_policy
    run = tmp_path / "resumed"
    shutil.copytree(tiny_run, run)
    assert main(["imitate", "--resume", str(run), "--iterations", "2", "--quiet"]) == 0
    whole = tmp_path / "whole"
    conf = yaml.safe_load((tiny_run.parent / "imitate.yml").read_text())
    conf["TerminalEntry-v0"]["iterations"] = 2
    (tmp_path / "two.yml").write_text(yaml.safe_dump(conf))
    assert main(["imitate", "--config", str(tmp_path / "two.yml"), "--out", str(whole), "--seed", "3",
                 "--quiet"]) == 0
    a = read_policy(run / "iter_1" / "model.zip").policy.state_dict()
    b = read_policy(whole / "iter_1" / "model.zip").policy.state_dict()
    assert all(np.array_equal(a[k].numpy(), b[k].numpy()) for k in a)
    ra, rb = (json.loads((p / "iterations.json").read_text()) for p in (run, whole))
    assert [r["val_mean_return"] for r in ra] == [r["val_mean_return"] for r in rb] and len(ra) == 2
    capsys.readouterr()
    assert main(["imitate", "--resume", str(run), "--iterations", "2"]) == 2
    assert "--iterations" in capsys.readouterr().err
    assert main(["imitate", "--resume", str(run), "--iterations", "3", "--episodes", "4"]) == 2
    assert "--episodes: cannot change with --resume" in capsys.readouterr().err
