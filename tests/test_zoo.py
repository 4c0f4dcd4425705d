"""RL Baselines3 Zoo as a real client (issue 14): `terminal-entry export --zoo`
writes the shipped models in Zoo's layout; Zoo's own enjoy, record_video and
train run on them and on the environment."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import numpy as np
import yaml

from conftest import cli  # noqa: E402  (shared test helpers)

from terminal_entry.agents.model_files import read_statistics
from terminal_entry.agents import MODELS_DIR
from terminal_entry.training.train import ENV_ID, model_runs, read_run

ROOT = Path(__file__).resolve().parents[1]
pytest.importorskip("rl_zoo3")


def zoo(*argv, cwd, timeout=300, module="rl_zoo3"):
    """Run a Zoo script in a fresh interpreter (as a user would); its output."""
    cmd = [sys.executable, "-m", *((f"rl_zoo3.{argv[0]}",) if module == "rl_zoo3"
                                   else ("terminal_entry.training.zoo", argv[0])), *map(str, argv[1:])]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}"
    return r.stdout + r.stderr


def test_export_zoo_layout_of_every_shipped_model(tmp_path, capsys):
    shipped = model_runs(MODELS_DIR)
    assert len(shipped) >= 12
    rc, out, err = cli(capsys, "export", "--zoo", tmp_path)
    assert rc == 0, err
    lines = out.splitlines()
    assert len(lines) == len(shipped)
    per_algo = {}
    for src, line in zip(shipped, lines):
        args, cfg = read_run(src)
        algo = args.get("archive", args["algo"])        # es models are PPO archives
        n = per_algo[algo] = per_algo.get(algo, 0) + 1
        run = tmp_path / algo / f"{ENV_ID}_{n}"
        assert line == f"{src} -> {run}"
        assert (run / f"{ENV_ID}.zip").read_bytes() == (src / "model.zip").read_bytes()
        # Zoo's pickle carries exactly the model's statistics (read back safely)
        ours, zoo = read_statistics(src / "vecnormalize.json"), read_statistics(run / ENV_ID / "vecnormalize.pkl")
        assert np.array_equal(ours.mean, zoo.mean) and np.array_equal(ours.var, zoo.var)
        assert (ours.clip_obs, ours.epsilon, ours.norm_obs) == (zoo.clip_obs, zoo.epsilon, zoo.norm_obs)
        # read back as Zoo does
        saved = yaml.load((run / ENV_ID / "config.yml").read_text(), Loader=yaml.UnsafeLoader)
        assert saved == ({**cfg, "normalize": True} if args["algo"] == "es" else cfg)
        zargs = yaml.load((run / ENV_ID / "args.yml").read_text(), Loader=yaml.UnsafeLoader)
        # the run's own environment arguments (the legacy models: their distribution)
        assert zargs["env_kwargs"] == (args["env_kwargs"] or None) and zargs["seed"] == args["seed"]
    assert per_algo == {a: sum(read_run(s)[0].get("archive", read_run(s)[0]["algo"]) == a for s in shipped)
                        for a in per_algo}
    assert {"ppo", "sac", "td3"} <= set(per_algo)
    # a second export continues Zoo's run numbering, overwriting nothing
    rc, out, _ = cli(capsys, "export", "--zoo", tmp_path, shipped[-1])
    last = read_run(shipped[-1])[0].get("archive", read_run(shipped[-1])[0]["algo"])
    assert rc == 0 and out.strip().endswith(str(tmp_path / last / f"{ENV_ID}_{per_algo[last] + 1}"))


def test_export_bad_input_exits_2_writing_nothing(tmp_path, capsys):
    rc, _, err = cli(capsys, "export")
    assert rc == 2 and "--zoo" in err
    rc, _, err = cli(capsys, "export", "--zoo", tmp_path / "z", MODELS_DIR / "ppo", MODELS_DIR / "baselines")
    assert rc == 2 and "MODEL" in err and "not a model folder" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "z").exists()
    from terminal_entry.training.zoo import main
    assert main([]) == 2 and "SCRIPT" in capsys.readouterr().err


@pytest.mark.slow
def test_zoo_enjoy_record_video_and_train(tmp_path, capsys):
    """enjoy and record_video on exported models; rl_zoo3.train (with
    --gym-packages terminal_entry) continues an exported model for a few
    hundred steps, then enjoy runs what it saved."""
    sac = MODELS_DIR / "sac" / f"{ENV_ID}_0"
    ppo = MODELS_DIR / "ppo_cv" / f"{ENV_ID}_0"
    rc, _, err = cli(capsys, "export", "--zoo", tmp_path / "logs", ppo, sac)
    assert rc == 0, err
    for algo in ("ppo", "sac"):
        out = zoo("enjoy", "--algo", algo, "--env", ENV_ID, "-f", tmp_path / "logs", "--exp-id", 1,
                  "--gym-packages", "terminal_entry", "--no-render", "-n", 300, cwd=tmp_path)
        assert "Loading running average" in out          # the normalization was found
        assert "Mean reward" in out and "Episode Length" in out
    zoo("record_video", "--algo", "ppo", "--env", ENV_ID, "-f", tmp_path / "logs", "--exp-id", 1,
        "-n", 60, "-o", tmp_path / "video", cwd=tmp_path, module="terminal_entry")
    assert list((tmp_path / "video").glob("*.mp4"))
    # Zoo trains on from the exported model and its statistics (-i), a few hundred steps
    out = zoo("train", "--algo", "ppo", "--env", ENV_ID, "--gym-packages", "terminal_entry",
              "-conf", ROOT / "configs" / "ppo_init.yml", "-i", tmp_path / "logs" / "ppo" / f"{ENV_ID}_1" /
              f"{ENV_ID}.zip", "-n", 256, "--hyperparams", "n_envs:2", "n_steps:64", "batch_size:64",
              "n_epochs:1", "-f", tmp_path / "logs", "--eval-freq", -1, "--seed", 0, "--device", "cpu", cwd=tmp_path)
    assert "Loading saved VecNormalize stats" in out and "Loading pretrained agent" in out
    run = tmp_path / "logs" / "ppo" / f"{ENV_ID}_2"
    assert (run / f"{ENV_ID}.zip").is_file() and (run / ENV_ID / "vecnormalize.pkl").is_file()
    out = zoo("enjoy", "--algo", "ppo", "--env", ENV_ID, "-f", tmp_path / "logs", "--exp-id", 2,
              "--gym-packages", "terminal_entry", "--no-render", "-n", 300, cwd=tmp_path)
    assert "Mean reward" in out


@pytest.mark.slow
def test_zoo_enjoy_runs_an_es_model_with_its_statistics(tmp_path, capsys):
    """An es model (a PPO archive on fixed statistics) goes to Zoo as a PPO
    run whose config asks for normalization, so enjoy loads the statistics."""
    es = MODELS_DIR / "es_env" / f"{ENV_ID}_0"
    rc, out, err = cli(capsys, "export", "--zoo", tmp_path / "logs", es)
    assert rc == 0, err
    assert out.strip().endswith(str(tmp_path / "logs" / "ppo" / f"{ENV_ID}_1"))
    saved = yaml.load((tmp_path / "logs" / "ppo" / f"{ENV_ID}_1" / ENV_ID / "config.yml").read_text(),
                      Loader=yaml.UnsafeLoader)
    assert saved["normalize"] is True
    out = zoo("enjoy", "--algo", "ppo", "--env", ENV_ID, "-f", tmp_path / "logs", "--exp-id", 1,
              "--gym-packages", "terminal_entry", "--no-render", "-n", 300, cwd=tmp_path)
    assert "Loading running average" in out and "Mean reward" in out
