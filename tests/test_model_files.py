"""Model files never run code: crafted archives and statistics, the shipped models in the new format."""
from __future__ import annotations

import base64
import json
import pickle
import zipfile
from pathlib import Path

import numpy as np
import pytest

from terminal_entry.agents import make_agent
from terminal_entry.agents.model_files import Statistics, read_policy, read_statistics
from terminal_entry.training.cli import main
from terminal_entry.training.evaluate import make_env

ROOT = Path(__file__).resolve().parents[1]
MODELS = sorted(p.parent for p in (ROOT / "models").glob("*/*/model.zip"))


class _Payload:
    """Unpickling this creates ``marker``: what a crafted file would do instead."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def _rewrite_zip(src: Path, dest: Path, edit) -> Path:
    """A copy of the archive ``src`` whose members (name -> bytes) ``edit`` changed in place."""
    with zipfile.ZipFile(src) as z:
        members = {n: z.read(n) for n in z.namelist()}
    edit(members)
    with zipfile.ZipFile(dest, "w") as z:
        for n, b in members.items():
            z.writestr(n, b)
    return dest


def _edit_data(edit):
    """A member edit of the archive's JSON ``data``."""
    def apply(members):
        data = json.loads(members["data"])
        edit(data)
        members["data"] = json.dumps(data).encode()
    return apply


def _crafted_zip(src: Path, dest: Path, marker: Path) -> Path:
    """``src`` with every pickled entry of its ``data`` replaced by the payload
    (the readable fields beside them kept, as a forger would)."""
    blob = base64.b64encode(pickle.dumps(_Payload(marker))).decode()

    def poison(data):
        for v in data.values():
            if isinstance(v, dict) and ":serialized:" in v:
                v[":serialized:"] = blob
    return _rewrite_zip(src, dest, _edit_data(poison))


def _crafted_statistics(dest: Path, marker: Path) -> Path:
    dest.write_bytes(pickle.dumps(_Payload(marker)))
    return dest


@pytest.fixture
def crafted(tmp_path):
    marker = tmp_path / "ran"
    folder = tmp_path / "model"
    folder.mkdir()
    _crafted_zip(ROOT / "models/ppo/TerminalEntry-v0_0/model.zip", folder / "model.zip", marker)
    return folder / "model.zip", marker


def test_the_payload_runs_under_plain_unpickling(crafted, tmp_path):
    """The control: Stable-Baselines3's own loader and pickle.load do run these files."""
    from stable_baselines3 import PPO
    path, marker = crafted
    with pytest.raises(Exception):
        PPO.load(path, device="cpu")
    assert marker.is_file()
    marker.unlink()
    with open(_crafted_statistics(tmp_path / "s.pkl", marker), "rb") as f:
        pickle.load(f)
    assert marker.is_file()


def test_crafted_zip_and_statistics_run_nothing_through_the_loader(crafted):
    path, marker = crafted
    env = make_env({})
    agent = make_agent(f"sb3:{path}", env)        # the readable fields name a known policy: it loads, inertly
    agent.predict(env.reset(seed=0)[0])
    assert not marker.exists()
    _crafted_statistics(path.parent / "vecnormalize.pkl", marker)
    with pytest.raises(ValueError, match="normalization statistics .*not part of normalization statistics"):
        make_agent(f"sb3:{path}", env)
    assert not marker.exists()


def test_crafted_files_run_nothing_through_evaluate(crafted, tmp_path, capsys):
    path, marker = crafted
    args = ["evaluate", f"sb3:{path}", "--suite", "validation", "--episodes", "1", "--no-reference",
            "--workers", "1", "--out", str(tmp_path / "ev")]
    assert main(args) == 0
    assert "no normalization statistics" in capsys.readouterr().err
    assert json.loads((tmp_path / "ev" / "summary.json").read_text())["statistics"] is None
    _crafted_statistics(path.parent / "vecnormalize.pkl", marker)
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].count(f"sb3:{path}") == 1, err   # one line, the path once
    assert not marker.exists()


def test_crafted_weights_are_refused(tmp_path):
    """policy.pth goes through torch.load(weights_only=True): a pickled object in it is refused."""
    import torch
    marker = tmp_path / "ran"
    bad = tmp_path / "w.pth"
    torch.save({"x": _Payload(marker)}, bad)
    out = _rewrite_zip(ROOT / "models/ppo/TerminalEntry-v0_0/model.zip", tmp_path / "model.zip",
                       lambda members: members.__setitem__("policy.pth", bad.read_bytes()))
    with pytest.raises(ValueError, match="cannot rebuild its policy"):
        read_policy(out)
    assert not marker.exists()


def test_pickled_policy_kwargs_and_unknown_classes_are_refused(tmp_path):
    src = ROOT / "models/ppo/TerminalEntry-v0_0/model.zip"
    for edit, match in [(lambda d: d.__setitem__("policy_kwargs", {":type:": "<class 'dict'>",
                                                                    ":serialized:": "AAAA"}), "policy_kwargs"),
                        (lambda d: d["policy_class"].__setitem__("__module__", "evil"), "policy class"),
                        (lambda d: d["observation_space"].__setitem__("_shape", [10 ** 9]), "shape")]:
        with pytest.raises(ValueError, match=match):
            read_policy(_rewrite_zip(src, tmp_path / "m.zip", _edit_data(edit)))


def test_vecnormalize_pickle_parsed_equals_the_real_one(tmp_path):
    """SB3's / Zoo's vecnormalize.pkl: the safe parser reads the same numbers pickle.load gives."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    venv = VecNormalize(DummyVecEnv([lambda: make_env({})]))
    venv.reset()
    for _ in range(20):
        venv.step(np.zeros((1, 1), dtype=np.float32))
    venv.save(tmp_path / "vecnormalize.pkl")
    got = read_statistics(tmp_path / "vecnormalize.pkl")
    assert got.to_json() == Statistics.of(venv).to_json()
    (tmp_path / "v.json").write_text(got.to_json())
    assert read_statistics(tmp_path / "v.json").to_json() == got.to_json()
    obs = np.random.default_rng(0).normal(size=(5, got.mean.size)).astype(np.float32)
    np.testing.assert_array_equal(got.normalize(obs), venv.normalize_obs(obs))


def test_shipped_models_are_in_the_new_format_and_act_as_sb3_loads_them():
    """Every shipped model (12 of the legacy draw, 12 of the envelope), statistics as JSON
    (no pickle left); the safe loader's actions equal Stable-Baselines3's own load of the
    same (our own) archive."""
    from terminal_entry.training.train import algo_class
    assert len(MODELS) == 24
    assert not list((ROOT / "models").rglob("*.pkl"))
    env = make_env({})
    obs = [env.reset(seed=3)[0]]
    for _ in range(40):
        obs.append(env.step(env.action_space.sample())[0])
    obs = np.stack(obs)
    for d in MODELS:
        agent = make_agent(f"sb3:{d / 'model.zip'}", env)
        assert agent.params()["statistics"] == str(d / "vecnormalize.json")
        args = json.loads((d / "args.json").read_text())
        model = algo_class(args.get("archive", args["algo"])).load(d / "model.zip", device="cpu")
        want, _ = model.predict(read_statistics(d / "vecnormalize.json").normalize(obs), deterministic=True)
        np.testing.assert_array_equal(agent.predict(obs)[0], np.clip(want, -1, 1).astype(np.float32))


class _SB3Loaded:
    """``factory(env)``: the model through Stable-Baselines3's own ``load`` (our
    own shipped file: the trusted reference) with its JSON statistics."""
    label = "sb3-own-load"

    def __init__(self, folder):
        self.folder = Path(folder)

    def __call__(self, env):
        from terminal_entry.agents.policy import SB3Agent
        from terminal_entry.training.train import algo_class
        algo = json.loads((self.folder / "args.json").read_text())["algo"]
        model = algo_class(algo).load(self.folder / "model.zip", device="cpu")
        return SB3Agent(model, read_statistics(self.folder / "vecnormalize.json")).bind(env)


def test_shipped_policy_reproduces_its_benchmark_episodes():
    """The README's headline policy on the 250 test entries: through the safe
    loader, every episode equals the one of SB3's own load (the benchmark's
    numbers are the old loader's, which was SB3's load)."""
    from terminal_entry.training.evaluate import evaluate
    folder = ROOT / "models" / "ppo_cv" / "TerminalEntry-v0_2"
    new = evaluate(f"sb3:{folder / 'model.zip'}", suite="test", workers=1, compare=False, progress=False)
    old = evaluate(_SB3Loaded(folder), suite="test", workers=1, compare=False, progress=False)
    assert [r["return"] for r in new["rows"]] == [r["return"] for r in old["rows"]]
    assert new["summary"]["return"] == old["summary"]["return"]


@pytest.mark.parametrize("n, start, ok", [("3", "0", True), ("1", "0", False), ("100000", "0", False),
                                          ("3", "1", False), ("x", "0", False)])
def test_discrete_action_space_from_readable_fields(tmp_path, n, start, ok):
    """A Discrete(K) model (action="discrete:K") is rebuilt from the archive's
    readable ``n`` and ``start``; any other value is refused in one line."""
    import json as _json
    import zipfile as _zip

    from stable_baselines3 import PPO

    from terminal_entry.agents.model_files import read_policy
    from terminal_entry.envs.vector import SB3VecEnv
    src = tmp_path / "d.zip"
    PPO("MlpPolicy", SB3VecEnv(2, action="discrete:3"), n_steps=16, batch_size=16, device="cpu").save(src)
    dst = tmp_path / "e.zip"
    with _zip.ZipFile(src) as zin, _zip.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "data":
                d = _json.loads(data)
                d["action_space"]["n"], d["action_space"]["start"] = n, start
                data = _json.dumps(d).encode()
            zout.writestr(item, data)
    if ok:
        assert read_policy(dst).action_space.n == 3
    else:
        with pytest.raises(ValueError) as e:
            read_policy(dst)
        assert "Discrete" in str(e.value) and "\n" not in str(e.value)
