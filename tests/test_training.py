"""Training (issue 5): the train CLI and its run folder, save/load round trip,
exact resume (in-process) and resume after SIGKILL, the rl_zoo3 entry point,
two Optuna workers on one study, bad input. Fast: a few hundred steps each."""
from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from terminal_entry.training import train as T  # noqa: E402
from terminal_entry.training.cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXE = shutil.which("terminal-entry", path=str(Path(sys.executable).parent)) or shutil.which("terminal-entry")
SMALL = ["--n-envs", "4", "--eval-freq", "256", "--eval-episodes", "4", "--checkpoint-freq", "256",
         "--no-progress-bar"]


def _env():
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def _no_temp_files(folder: Path):
    return [p for p in folder.rglob("*") if p.name.endswith(".tmp")]


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("train") / "ppo_run"
    assert main(["train", "--algo", "ppo", "--timesteps", "600", "--seed", "1", "--out", str(out), *SMALL]) == 0
    return out


def test_cli_run_folder(ppo_run):
    for f in ("config.yml", "args.json", "model.zip", "vecnormalize.json", "best/model.zip",
              "best/vecnormalize.json", "evaluations.csv", "evaluations.npz", "monitor.csv", "status.json",
              "checkpoints/latest"):
        assert (ppo_run / f).is_file(), f
    assert list((ppo_run / "tb").rglob("events.out.tfevents*"))
    cfg = yaml.safe_load((ppo_run / "config.yml").read_text())["TerminalEntry-v0"]
    assert cfg["n_envs"] == 4 and cfg["n_timesteps"] == 600 and cfg["normalize"] is True
    args = json.loads((ppo_run / "args.json").read_text())
    assert args["algo"] == "ppo" and args["seed"] == 1 and args["eval_suite"] == "validation"
    assert args["config_file"] == "configs/ppo.yml"      # the default config, recorded as on every checkout
    from terminal_entry.training.commands import recorded_path
    assert recorded_path("/elsewhere/my.yml") == "/elsewhere/my.yml"
    status = json.loads((ppo_run / "status.json").read_text())
    assert status["finished"] and status["num_timesteps"] >= 600
    ev = np.load(ppo_run / "evaluations.npz")
    assert ev["results"].shape[1] == 4 and len(ev["timesteps"]) >= 2
    assert not _no_temp_files(ppo_run)


def test_train_on_a_named_distribution(tmp_path, capsys):
    """--distribution envelope: training resets from the envelope, selection on
    envelope/validation (recorded, so resume and --retrain keep it); held-out
    suites are refused to training's evaluations."""
    out = tmp_path / "env_run"
    assert main(["train", "--algo", "ppo", "--timesteps", "300", "--seed", "1", "--out", str(out),
                 "--distribution", "envelope", *SMALL]) == 0
    args = json.loads((out / "args.json").read_text())
    assert args["env_kwargs"] == {"distribution": "envelope"} and args["eval_suite"] == "envelope/validation"
    assert T.eval_suite_of({}) == T.eval_suite_of({"distribution": "default"}) == "validation"
    assert T.eval_suite_of({"distribution": "legacy"}) == "legacy/validation"
    from stable_baselines3 import PPO
    model = PPO.load(out / "model.zip", device="cpu")
    for held in ("test", "envelope/test", "envelope"):
        with pytest.raises(ValueError):
            T.evaluate_policy_on_suite(model, None, held, 2)
    capsys.readouterr()
    assert "--distribution" in _one_line_exit2(["train", "--algo", "ppo", "--distribution", "wide",
                                                "--out", str(tmp_path / "x")], capsys)
    assert "--distribution" in _one_line_exit2(["train", "--resume", str(out), "--distribution", "legacy"], capsys)


def test_train_a_discrete_policy_and_run_it_anywhere(tmp_path, capsys):
    """--action discrete:3: PPO on Discrete(3); the saved model loads through
    sb3:PATH (no unpickling) and acts through its levels' continuous values,
    so on the default environment it gives the discrete environment's
    episodes exactly."""
    out = tmp_path / "disc"
    assert main(["train", "--algo", "ppo", "--timesteps", "300", "--seed", "3", "--out", str(out),
                 "--action", "discrete:3", *SMALL]) == 0
    assert json.loads((out / "args.json").read_text())["env_kwargs"] == {"action": "discrete:3"}
    from stable_baselines3 import PPO

    from terminal_entry.agents import make_agent
    from terminal_entry.agents.model_files import read_statistics
    from terminal_entry.training import evaluate as E
    sb3 = PPO.load(out / "model.zip", device="cpu")
    assert sb3.action_space.n == 3
    entries = E.suite_entries("validation", 4)
    cont = E.Evaluator(1, progress=False).run(f"sb3:{out / 'model.zip'}", entries)
    stats = read_statistics(out / "vecnormalize.json")
    disc = T.evaluate_policy_on_suite(sb3, _StatsNorm(stats), "validation", 4, {"action": "discrete:3"})
    assert [r["return"] for r in cont] == [r["return"] for r in disc]
    agent = make_agent(f"sb3:{out / 'model.zip'}", E.make_env())
    a, _ = agent.predict(np.zeros((5, 16), np.float32))
    assert set(np.round(a.ravel(), 6).tolist()) <= {-1.0, 0.0, 1.0}
    capsys.readouterr()
    assert "--action" in _one_line_exit2(["train", "--algo", "sac", "--action", "discrete:3",
                                          "--out", str(tmp_path / "x")], capsys)
    assert "--action" in _one_line_exit2(["train", "--algo", "ppo", "--action", "discrete:1",
                                          "--out", str(tmp_path / "y")], capsys)
    assert "--init-action" in _one_line_exit2(["train", "--algo", "ppo", "--action", "discrete:2",
                                               "--init-action", "best-passive", "--out", str(tmp_path / "z")],
                                              capsys)


class _StatsNorm:
    """VecNormalize's normalize_obs over the project's statistics (for evaluate_policy_on_suite)."""

    def __init__(self, stats):
        self.stats, self.norm_obs = stats, stats.norm_obs

    def normalize_obs(self, obs):
        return self.stats.normalize(obs)


def test_save_load_identical_actions(ppo_run):
    from stable_baselines3 import PPO
    from terminal_entry.agents import make_agent
    from terminal_entry.envs.vector import SB3VecEnv
    env = SB3VecEnv(4)
    env.seed(5)
    obs = env.reset()
    for _ in range(30):
        obs, *_ = env.step(np.random.default_rng(0).uniform(-1, 1, (4, 1)))
    from terminal_entry.agents.model_files import read_statistics
    vn = read_statistics(ppo_run / "vecnormalize.json")
    model = PPO.load(ppo_run / "model.zip", device="cpu")    # SB3's own loader (our file): the reference
    a_ref, _ = model.predict(vn.normalize(obs), deterministic=True)
    agent = make_agent(f"sb3:{ppo_run / 'model.zip'}", env)
    a, _ = agent.predict(obs, deterministic=True)
    np.testing.assert_array_equal(np.clip(a_ref, -1, 1), a)
    # a second save / load round trip of the model changes nothing
    model.save(ppo_run / "copy" / "model.zip")
    shutil.copy(ppo_run / "vecnormalize.json", ppo_run / "copy" / "vecnormalize.json")
    a2, _ = make_agent(f"sb3:{ppo_run / 'copy' / 'model.zip'}", env).predict(obs)
    np.testing.assert_array_equal(a, a2)


@pytest.mark.parametrize("algo,total", [("ppo", 2048), ("sac", 600)])
def test_resume_is_exact(tmp_path, algo, total):
    """Resuming from an earlier checkpoint reproduces the uninterrupted run bit for bit."""
    import torch
    from stable_baselines3.common.save_util import load_from_zip_file
    cfg = T.resolve_config(algo, T.load_config(algo), 4, total)
    if algo == "ppo":
        cfg["n_steps"] = 128
    else:
        cfg["learning_starts"] = 100
    a, b = tmp_path / "a", tmp_path / "b"
    T.prepare_run(algo, cfg, a, 2, eval_freq=total // 2, eval_episodes=4, checkpoint_freq=total // 4)
    T.train_run(a, progress_bar=False, tensorboard=False)
    shutil.copytree(a, b)
    cks = sorted(T.list_checkpoints(b), key=T._ckpt_steps)
    assert len(cks) >= 2
    (b / "checkpoints" / "latest").write_text(cks[0].name)
    for c in cks[1:]:
        shutil.rmtree(c)
    (b / "model.zip").unlink()
    st = T.train_run(b, resume=True, progress_bar=False, tensorboard=False)
    assert st["resumed_from"] == cks[0].name
    pa = load_from_zip_file(a / "model.zip")[1]["policy"]
    pb = load_from_zip_file(b / "model.zip")[1]["policy"]
    assert all(torch.equal(pa[k], pb[k]) for k in pa)
    assert (a / "evaluations.csv").read_text() == (b / "evaluations.csv").read_text()
    rows = lambda p: [line.split(",")[:2] for line in (p / "monitor.csv").read_text().splitlines()[2:]]  # noqa: E731
    assert rows(a) == rows(b)


def test_resume_after_sigkill(tmp_path):
    assert EXE, "the terminal-entry console script is not installed (pip install -e .)"
    out = tmp_path / "killed"
    total = 40_000
    cmd = [EXE, "train", "--algo", "ppo", "--timesteps", str(total), "--out", str(out), "--n-envs", "4",
           "--eval-freq", "0", "--checkpoint-freq", "1024", "--no-progress-bar"]
    p = subprocess.Popen(cmd, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    t0 = time.time()
    try:
        while not (out / "checkpoints" / "latest").is_file():
            assert p.poll() is None, p.stderr.read().decode()
            assert time.time() - t0 < 90, "no checkpoint within 90 s"
            time.sleep(0.05)
        time.sleep(0.3)               # somewhere in the middle of the next rollouts / checkpoint writes
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait()
    assert p.returncode == -signal.SIGKILL
    killed_at = T.latest_checkpoint(out)
    assert killed_at is not None
    r = subprocess.run([EXE, "train", "--resume", str(out), "--timesteps", "6000", "--no-progress-bar"],
                       env=_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "resumed from ckpt_" in r.stdout
    status = json.loads((out / "status.json").read_text())
    assert status["finished"] and status["num_timesteps"] >= 6000 and status["total_timesteps"] == 6000
    # every file intact: loads, no temporary left behind
    from stable_baselines3 import PPO
    assert PPO.load(out / "model.zip", device="cpu").num_timesteps == status["num_timesteps"]
    from terminal_entry.agents.model_files import read_statistics
    read_statistics(out / "vecnormalize.json")
    for ck in T.list_checkpoints(out):
        pickle.loads((ck / "state.pkl").read_bytes())
        PPO.load(ck / "model.zip", device="cpu")
    assert not _no_temp_files(out)
    lines = (out / "monitor.csv").read_text().splitlines()
    assert lines[0].startswith("#") and lines[1] == "r,l,t" and all(len(x.split(",")) == 3 for x in lines[2:])


def _policy_weights(run):
    import torch
    from stable_baselines3.common.save_util import load_from_zip_file
    return {k: v for k, v in load_from_zip_file(run / "model.zip")[1]["policy"].items() if torch.is_tensor(v)}


@pytest.mark.parametrize("moment", ["before the first checkpoint", "at the first checkpoint",
                                    "between checkpoints"])
def test_kill_at_any_moment_resumes_to_identical_weights(tmp_path, moment):
    """SIGKILL before the first checkpoint (the run restarts cleanly), as the
    first one lands, and between two: --resume reaches the requested total
    with the uninterrupted run's weights; status.json tracked the progress."""
    import torch
    assert EXE, "the terminal-entry console script is not installed (pip install -e .)"
    args = ["--algo", "ppo", "--timesteps", "4096", "--n-envs", "4", "--seed", "3", "--eval-freq", "0",
            "--checkpoint-freq", "2048", "--no-progress-bar"]
    ref, out = tmp_path / "ref", tmp_path / "killed"
    r = subprocess.run([EXE, "train", *args, "--out", str(ref)], env=_env(), capture_output=True, text=True,
                       timeout=180)
    assert r.returncode == 0, r.stderr
    p = subprocess.Popen([EXE, "train", *args, "--out", str(out)], env=_env(), stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE)
    ready = {"before the first checkpoint": lambda: (out / "status.json").is_file(),
             "at the first checkpoint": lambda: (out / "checkpoints" / "latest").is_file(),
             "between checkpoints": lambda: (out / "checkpoints" / "latest").is_file()}[moment]
    t0 = time.time()
    try:
        while not ready():
            assert p.poll() is None, p.stderr.read().decode()
            assert time.time() - t0 < 120, f"never reached {moment}"
            time.sleep(0.01)
        if moment == "between checkpoints":
            time.sleep(0.5)
        ckpt_at_kill = T.latest_checkpoint(out)
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait()
    if p.returncode != -signal.SIGKILL:
        pytest.skip(f"the run finished before the kill ({moment}): a machine this fast cannot test it")
    if moment == "before the first checkpoint":
        assert ckpt_at_kill is None
        assert json.loads((out / "status.json").read_text())["num_timesteps"] == 0
    r = subprocess.run([EXE, "train", "--resume", str(out), "--no-progress-bar"], env=_env(),
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    status = json.loads((out / "status.json").read_text())
    assert status["finished"] and status["num_timesteps"] == json.loads((ref / "status.json").read_text())["num_timesteps"]
    a, b = _policy_weights(ref), _policy_weights(out)
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    assert not _no_temp_files(out)


def test_status_tracks_progress_while_running(tmp_path, monkeypatch):
    """status.json is rewritten during learning (every few seconds and at each
    checkpoint), not only at the start and the end."""
    seen = []
    real = T._status
    monkeypatch.setattr(T, "_status", lambda run_dir, **kw: (seen.append(kw["num_timesteps"]), real(run_dir, **kw)))
    cfg = T.resolve_config("ppo", T.load_config("ppo"), 4, 2048)
    cfg["n_steps"] = 128
    T.prepare_run("ppo", cfg, tmp_path / "r", 0, eval_freq=0, eval_episodes=None, checkpoint_freq=512)
    T.train_run(tmp_path / "r", progress_bar=False, tensorboard=False)
    assert seen[0] == 0 and seen[-1] == 2048
    assert any(0 < n < 2048 for n in seen), seen


class _Payload:
    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


@pytest.mark.parametrize("part", ["state.pkl", "model.zip"])
def test_a_crafted_checkpoint_runs_nothing_on_resume(tmp_path, ppo_run, capsys, part):
    """--resume reads checkpoints through checkpoint_io's restricted unpickler:
    a payload in state.pkl or in the archive's pickled entries is refused
    (one line, exit 2) and never runs (no marker file)."""
    import base64
    import zipfile
    run = tmp_path / "run"
    shutil.copytree(ppo_run, run)
    ck = T.latest_checkpoint(run)
    marker = tmp_path / "ran"
    blob = pickle.dumps(_Payload(marker))
    if part == "state.pkl":
        (ck / "state.pkl").write_bytes(blob)
    else:
        with zipfile.ZipFile(ck / "model.zip") as z:
            members = {n: z.read(n) for n in z.namelist()}
        data = json.loads(members["data"])
        data["_last_obs"][":serialized:"] = base64.b64encode(blob).decode()
        members["data"] = json.dumps(data).encode()
        with zipfile.ZipFile(ck / "model.zip", "w") as z:
            for n, b in members.items():
                z.writestr(n, b)
    err = _one_line_exit2(["train", "--resume", str(run), "--timesteps", "2000", "--no-progress-bar"], capsys)
    assert "--resume" in err and "not part of a checkpoint" in err, err
    assert not marker.exists()
    pickle.loads(blob)                 # the control: plain unpickling does run it
    assert marker.exists()


def test_rl_zoo3_entry_point(tmp_path):
    pytest.importorskip("rl_zoo3")
    r = subprocess.run([sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", "TerminalEntry-v0",
                        "--gym-packages", "terminal_entry", "-conf", str(ROOT / "configs" / "sac.yml"), "-n", "300",
                        "--log-folder", str(tmp_path), "--eval-freq", "-1", "-params", "learning_starts:100"],
                       cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr[-2000:]
    run = tmp_path / "sac" / "TerminalEntry-v0_1"
    assert (run / "TerminalEntry-v0.zip").is_file()
    assert (run / "TerminalEntry-v0" / "vecnormalize.pkl").is_file()
    # evaluate finds Zoo's statistics (parsed, not unpickled) and says which it used
    r = subprocess.run([EXE, "evaluate", f"sb3:{run / 'TerminalEntry-v0.zip'}", "--suite", "validation",
                        "--episodes", "2", "--no-reference", "--workers", "1", "--out", str(tmp_path / "ev")],
                       env=_env(), capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "ev" / "summary.json").read_text())
    assert summary["statistics"] == str(run / "TerminalEntry-v0" / "vecnormalize.pkl")


def test_two_tuning_workers_share_a_study(tmp_path):
    optuna = pytest.importorskip("optuna")
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    cmd = [EXE, "tune", "--algo", "ppo", "--trials", "8", "--storage", storage, "--study-name", "t",
           "--timesteps", "256", "--eval-freq", "128", "--eval-episodes", "4", "--n-envs", "4",
           "--root", str(tmp_path / "trials")]
    procs = [subprocess.Popen(cmd, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=150)
        assert p.returncode == 0, err[-2000:]
    study = optuna.load_study(study_name="t", storage=storage)
    finished = [t for t in study.trials if t.state in (optuna.trial.TrialState.COMPLETE,
                                                       optuna.trial.TrialState.PRUNED)]
    assert len(finished) == len(study.trials) == 8      # exactly the requested trials, none over
    assert study.user_attrs["worker_slots"] == 2        # two sampler seeds, seed + 0 and seed + 1
    workers = {t.user_attrs["worker"] for t in study.trials}
    assert len(workers) == 2, workers          # both processes ran trials of the one study


def _one_line_exit2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_bad_inputs(tmp_path, capsys):
    assert "unknown algorithm" in _one_line_exit2(["train", "--algo", "dqn", "--out", str(tmp_path / "x")], capsys)
    bad = tmp_path / "bad.yml"
    bad.write_text("TerminalEntry-v0:\n  n_timesteps: 100\n  policy: MlpPolicy\n  buffer_size: 1000\n")
    line = _one_line_exit2(["train", "--algo", "ppo", "--config", str(bad), "--out", str(tmp_path / "y")], capsys)
    assert "config.buffer_size" in line and "PPO does not take" in line
    (tmp_path / "notarun").mkdir()
    assert "is not a run folder" in _one_line_exit2(["train", "--resume", str(tmp_path / "notarun")], capsys)
    assert "is not a run folder" in _one_line_exit2(["train", "--resume", str(tmp_path / "missing")], capsys)
    assert "unknown algorithm" in _one_line_exit2(["tune", "--algo", "dqn"], capsys)
    assert "--init-action" in _one_line_exit2(["train", "--algo", "ppo", "--init-action", "skyhook",
                                                "--out", str(tmp_path / "z")], capsys)
    assert "outside the damper range" in _one_line_exit2(["train", "--algo", "ppo", "--init-action", "passive:1e9",
                                                          "--out", str(tmp_path / "z")], capsys)
    assert "--reward-baseline" in _one_line_exit2(["train", "--algo", "ppo", "--reward-baseline", "oracle",
                                                   "--out", str(tmp_path / "z")], capsys)
    assert "--init-action" in _one_line_exit2(["tune", "--algo", "ppo", "--init-action", "x",
                                               "--storage", f"sqlite:///{tmp_path / 't.db'}"], capsys)
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists() and not (tmp_path / "z").exists()


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_init_action_starts_the_policy_at_the_damper(tmp_path, algo):
    """set_initial_action: a fresh policy's deterministic action is the given
    one whatever the observation; --init-action records it in the run and
    the run starts there (one short update later it is still close)."""
    from terminal_entry.agents import tuned_params
    from terminal_entry.envs.core import damper_to_action
    from terminal_entry.envs.vector import SB3VecEnv
    rng = np.random.default_rng(0)
    fresh = T.algo_class(algo)("MlpPolicy", SB3VecEnv(2), seed=0, device="cpu")
    T.set_initial_action(fresh, 0.746)
    obs = rng.normal(size=(64, fresh.observation_space.shape[0])).astype(np.float32)
    assert np.abs(fresh.predict(obs, deterministic=True)[0] - 0.746).max() < 2e-3
    out = tmp_path / algo
    assert main(["train", "--algo", algo, "--timesteps", "1", "--init-action", "best-passive", "--out", str(out),
                 "--n-envs", "2", "--eval-freq", "0", "--checkpoint-freq", "0", "--no-progress-bar"]) == 0
    init = json.loads((out / "args.json").read_text())["init_action"]
    d = tuned_params("best-passive")["coefficient"]
    assert init["coefficient"] == d and init["action"] == pytest.approx(damper_to_action(d, 1125.0, 180000.0))
    model = T.algo_class(algo).load(out / "model.zip", device="cpu")
    assert np.abs(model.predict(obs, deterministic=True)[0] - init["action"]).max() < 0.1


def test_benchmark_retrain_reproduces_the_committed_model(tmp_path, ppo_run, capsys):
    """benchmark --retrain trains every exported model again from its
    config and seed; on CPU the retrained model is the exported one."""
    import torch as th
    models = tmp_path / "models"
    T.export_model(ppo_run, models / "ppo" / "TerminalEntry-v0_1")
    out = tmp_path / "bench"
    assert main(["benchmark", "--quick", "--no-oracle", "--retrain", "--models", str(models), "--workers", "1",
                 "--out", str(out)]) == 0
    new = out / "models" / "ppo" / "TerminalEntry-v0_1"
    assert sorted(p.name for p in new.iterdir()) == sorted(p.name for p in (models / "ppo" / "TerminalEntry-v0_1").iterdir())
    a = T.algo_class("ppo").load(models / "ppo" / "TerminalEntry-v0_1" / "model.zip", device="cpu").policy.state_dict()
    b = T.algo_class("ppo").load(new / "model.zip", device="cpu").policy.state_dict()
    assert all(th.equal(a[k], b[k]) for k in a)
    assert str(new) in (out / "benchmark.md").read_text()
    empty = tmp_path / "empty"
    empty.mkdir()
    capsys.readouterr()
    assert "no trained model folders" in _one_line_exit2(["benchmark", "--quick", "--retrain", "--models", str(empty),
                                                          "--out", str(tmp_path / "b2")], capsys)


def test_reward_baseline_is_a_per_scenario_constant_and_stateless():
    """PassiveBaselineReward: an episode's shifted return is its return minus
    the constant damper's return on the same scenario (0 for the damper
    itself); a wrapper rebuilt over a pickled mid-episode environment
    continues identically (what resume relies on)."""
    from stable_baselines3.common.vec_env import VecMonitor

    from terminal_entry.envs.vector import SB3VecEnv
    from terminal_entry.training.baseline_reward import PassiveBaselineReward, constant_action_rewards
    a_bp = T.damper_action("best-passive")["action"]
    base = SB3VecEnv(3)
    base.seed(0)
    env = PassiveBaselineReward(VecMonitor(base), a_bp)
    env.reset()
    rng = np.random.default_rng(1)
    shifted, scen = np.zeros(3), list(base.venv.scenarios)
    policy = ["random", "passive", "random"]       # row 1 runs the damper itself
    checked, snapshot = 0, None
    for t in range(700):
        act = np.where(np.array(policy)[:, None] == "passive", a_bp,
                       rng.uniform(-1, 1, size=(3, 1))).astype(np.float32)
        if t == 50:
            snapshot = (pickle.dumps(base), act)
        _, rew, done, infos = env.step(act)
        if t == 50:
            after = rew.copy()
        shifted += rew
        for r in np.flatnonzero(done):
            bp = constant_action_rewards(base.venv.core, scen[r], a_bp).sum()
            assert shifted[r] == pytest.approx(infos[r]["episode"]["r"] - bp, abs=1e-4)
            if policy[r] == "passive":
                assert abs(shifted[r]) < 1e-5
            shifted[r] = 0.0
            scen[r] = base.venv.scenarios[r]
            checked += 1
    assert checked >= 6
    env2 = PassiveBaselineReward(VecMonitor(pickle.loads(snapshot[0])), a_bp)
    _, rew2, _, _ = env2.step(snapshot[1])
    assert np.array_equal(rew2, after)


@pytest.mark.parametrize("gamma", [1.0, 0.999])
def test_reward_baseline_is_potential_based_shaping(gamma):
    """The baseline term is potential-based shaping (Ng et al. 1999), so the
    optimum is unchanged: with Phi(s_t) the discounted return-to-go of the
    constant-damper shadow run of the episode's scenario from step t
    (Phi(s_T) = 0 at the end), every shaped reward is
    ``r_t + gamma Phi(s_t+1) - Phi(s_t)``, and the discounted shaped return is
    the unshaped one minus Phi(s_0), whatever the actions. gamma 0.999 is
    configs/ppo_init.yml's."""
    from stable_baselines3.common.vec_env import VecMonitor

    from terminal_entry.envs.vector import SB3VecEnv
    from terminal_entry.training.baseline_reward import PassiveBaselineReward, constant_action_rewards
    a_bp = T.damper_action("best-passive")["action"]
    n = 3
    base = SB3VecEnv(n)
    base.seed(4)
    env = PassiveBaselineReward(VecMonitor(base), a_bp)
    env.reset()
    rng = np.random.default_rng(2)
    scen = list(base.venv.scenarios)
    true, shaped = [[] for _ in range(n)], [[] for _ in range(n)]
    episodes, spread = 0, []
    for _ in range(800):
        _, rew, done, infos = env.step(rng.uniform(-1, 1, size=(n, 1)).astype(np.float32))
        for r in range(n):
            true[r].append(infos[r]["reward_energy"] + infos[r]["reward_peak"])    # the env's own reward
            shaped[r].append(float(rew[r]))
            if not done[r]:
                continue
            b = constant_action_rewards(base.venv.core, scen[r], a_bp)
            T_ = len(b)
            assert len(true[r]) == T_
            disc = gamma ** np.arange(T_)
            phi = np.array([np.sum(disc[: T_ - t] * b[t:]) for t in range(T_)] + [0.0])
            f = np.array(shaped[r]) - np.array(true[r])
            assert np.allclose(f, gamma * phi[1:] - phi[:-1], rtol=0, atol=2e-6)
            g_true, g_shaped = np.sum(disc * true[r]), np.sum(disc * shaped[r])
            assert g_shaped == pytest.approx(g_true - phi[0], abs=1e-4)
            spread.append(np.ptp(phi))
            true[r], shaped[r] = [], []
            scen[r] = base.venv.scenarios[r]
            episodes += 1
    assert episodes >= 6
    assert max(spread) > 0.05        # not vacuous: the potential does move within episodes


def test_export_best_checkpoint(tmp_path, ppo_run):
    """export_model(..., "best") copies the run's best validation model and says so in args.json."""
    dest = T.export_model(ppo_run, tmp_path / "m", "best")
    assert (dest / "model.zip").read_bytes() == (ppo_run / "best" / "model.zip").read_bytes()
    assert json.loads((dest / "args.json").read_text())["exported"] == "best"
    assert (dest / "config.yml").is_file() and (dest / "evaluations.csv").is_file()
