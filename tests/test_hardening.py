"""Outputs that are not regular files, all-or-nothing writes, input-file
limits, an atomic vector reset and the option types reset takes (issue 13)."""
from __future__ import annotations

import os

import numpy as np
import pytest

from terminal_entry.envs.physics import params as P
from terminal_entry.envs.physics.params import ScenarioError, load_scenario
from terminal_entry.envs.physics.run import atomic_write_many
from terminal_entry.training.cli import main


def _one_line_exit(argv, capsys, code=2):
    assert main(argv) == code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


@pytest.mark.parametrize("kind", ["fifo", "symlink", "directory"])
def test_out_must_be_a_regular_file_or_a_new_path(tmp_path, capsys, kind):
    target = tmp_path / "target.csv"
    target.write_text("keep\n")
    out = tmp_path / "out.csv"
    if kind == "fifo":
        os.mkfifo(out)
    elif kind == "symlink":
        out.symlink_to(target)
    else:
        out.mkdir()
    err = _one_line_exit(["simulate", "--out", str(out)], capsys)
    assert "--out" in err and "not a regular file" in err
    assert target.read_text() == "keep\n"
    assert out.is_symlink() if kind == "symlink" else (out.is_dir() if kind == "directory" else not out.is_file())
    err = _one_line_exit(["simulate", "--out", str(tmp_path / "ok.csv"), "--plot", str(out)], capsys)
    assert "--plot" in err and not (tmp_path / "ok.csv").exists()


def test_a_failed_chart_leaves_no_csv(tmp_path, capsys, monkeypatch):
    from terminal_entry.training import plots

    def fail(*a, **k):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(plots, "figure_bytes", fail)
    out = tmp_path / "run.csv"
    _one_line_exit(["simulate", "--out", str(out), "--plot", str(tmp_path / "run.png")], capsys, code=1)
    assert not out.exists() and not list(tmp_path.iterdir())


def test_atomic_write_many_is_all_or_nothing(tmp_path, monkeypatch):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("old a")
    calls = {"n": 0}
    real = os.fsync

    def fsync(fd):
        calls["n"] += 1
        if calls["n"] == 2:            # the second file's flush fails (a full disk)
            raise OSError(28, "No space left on device")
        return real(fd)
    monkeypatch.setattr(os, "fsync", fsync)
    with pytest.raises(OSError):
        atomic_write_many({a: b"new a", b: b"new b"})
    assert a.read_text() == "old a" and not b.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]      # no temporary left
    monkeypatch.setattr(os, "fsync", real)
    atomic_write_many({a: b"new a", b: b"new b"})
    assert a.read_text() == "new a" and b.read_text() == "new b"


def test_input_file_limits(tmp_path):
    def refused(text_or_bytes, match):
        p = tmp_path / "s.yaml"
        p.write_bytes(text_or_bytes if isinstance(text_or_bytes, bytes) else text_or_bytes.encode())
        with pytest.raises(ScenarioError, match=match) as e:
            load_scenario(p)
        assert "\n" not in str(e.value)
    refused(b"speed: \xff\n", "not UTF-8")
    refused("#" * (P.MAX_FILE_BYTES + 1), "larger than")
    refused("a: " + "[" * 200 + "]" * 200, "nested deeper")
    refused("a: &a [1, 2]\n" + "".join(f"b{i}: *a\n" for i in range(P.MAX_ALIASES + 1)), "aliases")
    bomb = "l0: &l0 [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n" + "".join(
        f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 10)}]\n" for i in range(1, 7))
    refused(bomb, "more than")
    refused("? [a, b]\n: 1\n", "plain scalar")
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    with pytest.raises(ScenarioError, match="not a regular file"):
        load_scenario(fifo)


def test_run_size_is_bounded_naming_output_dt():
    with pytest.raises(ScenarioError, match=r"output\.dt: .*output rows") as e:
        load_scenario(None, {"speed": 0.1, "approach": 50.0, "output.dt": 1e-5})
    assert "at least" in str(e.value)


def test_reset_takes_numpy_numbers_and_refuses_huge_integers():
    import gymnasium as gym
    import terminal_entry  # noqa: F401
    env = gym.make("TerminalEntry-v0").unwrapped
    env.reset(seed=0, options={"speed": np.float32(4.0)})
    assert env.scenario.data["speed"] == 4.0 and type(env.scenario.data["speed"]) is float
    env.reset(seed=0, options={"speed": np.int64(4), "trumpet.profile.half_width":
                               np.array([0.012, 0.03, 0.06, 0.107])})
    with pytest.raises(ScenarioError, match="too large"):
        env.reset(seed=0, options={"speed": 10 ** 400})
    with pytest.raises(ValueError, match="action: expected real numbers"):
        env.step(np.array([0.5 + 1j]))
    with pytest.raises(ValueError, match="action: expected real numbers"):
        env.step("0.5")


def test_vector_reset_with_one_bad_row_touches_no_row():
    from terminal_entry.envs.vector import TerminalEntryVectorEnv
    v = TerminalEntryVectorEnv(3)
    v.reset(seed=1)
    before = ([s.data for s in v.scenarios], v._Y.copy(), v._ROWS.copy(),
              [r.bit_generator.state for r in v._rngs])
    with pytest.raises(ScenarioError, match=r"speed: .*row 2; no row was reset"):
        v.reset(seed=5, options={"scenarios": [{"speed": 4.0}, {"speed": 4.0}, {"speed": -1}]})
    after = ([s.data for s in v.scenarios], v._Y.copy(), v._ROWS.copy(),
             [r.bit_generator.state for r in v._rngs])
    assert before[0] == after[0] and before[3] == after[3]
    np.testing.assert_array_equal(before[1], after[1])
    np.testing.assert_array_equal(before[2], after[2])
