"""``terminal-entry evaluate AGENT --suite FILE`` on a user's own entries, its
bad inputs (exit 2, one line naming the entry and the key), and the
``learned`` spec from any working directory (issue 12)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from terminal_entry.envs import scenarios as S
from terminal_entry.training import evaluate as E

from conftest import cli  # noqa: E402  (shared test helpers)

REF = "best-passive:3000"      # a reference that needs no tuned file
ENTRIES = [
    {"speed": 6.5, "swing.amplitude": 0.25, "swing.phase": 1.0, "vehicle.bodies.1.masses.0.mass": 1200.0},
    {"speed": 1.5, "swing.amplitude": 0.0},
    {"speed": 4, "swing.amplitude": 0.1, "trumpet.damper.coefficient": 9000},
]
YAML = """# my terminal's corner cases
- {speed: 6.5, swing.amplitude: 0.25, swing.phase: 1.0, vehicle.bodies.1.masses.0.mass: 1200.0}
- speed: 1.5
  swing.amplitude: 0.0
- {speed: 4, swing.amplitude: 0.1, trumpet.damper.coefficient: 9000}
"""


def test_evaluate_on_a_suite_file(tmp_path, capsys):
    js = tmp_path / "mine.json"
    js.write_text(json.dumps(ENTRIES))
    ym = tmp_path / "mine.yaml"
    ym.write_text(YAML)
    assert E.suite_entries(str(js)) == E.suite_entries(str(ym)) == ENTRIES
    out = tmp_path / "ev"
    rc, stdout, err = cli(capsys, "evaluate", "passive:5000", "--suite", js, "--workers", 1,
                          "--reference", REF, "--out", out)
    assert rc == 0, err
    rows = E.read_episodes_csv(out / "episodes.csv")
    assert len(rows) == 3 and [int(r["suite_index"]) for r in rows] == [0, 1, 2]
    assert [float(r["speed"]) for r in rows] == [6.5, 1.5, 4.0]
    assert float(rows[0]["carrier_mass"]) == 1200.0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["episodes"] == 3 and summary["suite"] == str(js)
    # the same entries given as reset options by hand give the same returns
    env = E.make_env()
    from terminal_entry.agents import make_agent
    ctrl = make_agent("passive:5000", env)
    for i, e in enumerate(ENTRIES):
        row, _ = E.rollout_single(ctrl, env, i, e, i)
        assert row["return"] == pytest.approx(float(rows[i]["return"]), abs=1e-9)
    # the YAML file gives the same numbers; the reference cache is keyed by the entries, not the name
    out2 = tmp_path / "ev2"
    rc, _, err = cli(capsys, "evaluate", "passive:5000", "--suite", ym, "--workers", 1, "--reference", REF,
                     "--out", out2)
    assert rc == 0, err
    assert [r["return"] for r in E.read_episodes_csv(out2 / "episodes.csv")] == [r["return"] for r in rows]
    ym.write_text(YAML.replace("speed: 1.5", "speed: 2.5"))
    assert E.reference_key(str(ym), 3, 0, {}, entries=E.suite_entries(str(ym)))["suite_fingerprint"] != \
        E.reference_key(str(js), 3, 0, {}, entries=ENTRIES)["suite_fingerprint"]
    assert E.default_out_dir("passive:5000", str(js)) == Path("runs/eval/passive-5000_mine")
    assert E.default_out_dir("passive:5000", "envelope/test") == Path("runs/eval/passive-5000_envelope-test")


def test_named_suites_still_win_and_qualified_names_evaluate(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("test").write_text(json.dumps(ENTRIES))       # a file named like a suite: the suite wins
    assert not E.is_suite_file("test") and E.is_suite_file("./test")
    assert E.suite_entries("test", 3) == S.suite("test")[:3]
    assert E.suite_entries("./test") == ENTRIES
    rc, _, err = cli(capsys, "evaluate", "passive:5000", "--suite", "envelope", "--episodes", 2,
                     "--workers", 1, "--no-reference", "--out", tmp_path / "grid")
    assert rc == 0, err
    assert E.suite_entries("envelope/validation", 2) == S.suite("envelope/validation")[:2]


BAD = {
    # name: (file text, file suffix, the key the line names, what else it must say)
    "unknown-key": ('[{"speed": 4}, {"speed": 4, "swing.amplitdue": 0.1}]', ".json", "swing.amplitdue", "entry 1"),
    "out-of-range": ('[{"speed": 4}, {"speed": 4}, {"speed": 40}]', ".json", "speed:", "entry 2"),
    "not-a-number": ("- {speed: 4}\n- {swing.phase: fast}\n", ".yaml", "swing.phase", "entry 1"),
    "bad-index": ('[{"vehicle.bodies.7.masses.0.mass": 500}]', ".json", "vehicle.bodies.7", "entry 0"),
    "too-wide-swing": ('[{"speed": 4, "swing.amplitude": 0.5}]', ".json", "swing.amplitude", "entry 0"),
    "rigid-contact": ('[{"contact.model": "rigid"}]', ".json", "contact.model", "entry 0"),
    "bad-params": ('[{"params": "nonesuch"}]', ".json", "params", "entry 0"),
    "distribution-key": ('[{"distribution": "envelope"}]', ".json", "distribution", "entry 0"),
    "entry-not-a-mapping": ('[{"speed": 4}, 5]', ".json", "--suite", "entry 1"),
    "not-a-list": ('{"speed": 4}', ".json", "--suite", "list of entries"),
    "empty-list": ("[]", ".json", "--suite", "empty"),
    "malformed-json": ('[{"speed": 4,}]', ".json", "--suite", "malformed JSON"),
    "duplicate-json-key": ('[{"speed": 4, "speed": 5}]', ".json", "--suite", "duplicate key"),
    "malformed-yaml": ("- {speed: 4\n", ".yaml", "--suite", "malformed YAML"),
    "yaml-tag": ("- !!python/object/apply:os.system [echo hi]\n", ".yaml", "--suite", "malformed YAML"),
    "not-utf8": (b"[{\"speed\": 4}]\xff", ".json", "--suite", "UTF-8"),
    "too-large": ("[" + ",".join(['{"speed": 4}'] * 90000) + "]", ".json", "--suite", "larger than"),
    "too-deep": ("[" * 40 + "]" * 40, ".json", "--suite", "nested deeper"),
    "missing": (None, ".json", "--suite", "cannot read suite file"),
    "directory": ("dir", ".json", "--suite", "not a regular file"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_suite_file_exits_2_with_one_line(case, tmp_path, capsys):
    text, suffix, key, what = BAD[case]
    path = tmp_path / f"entries{suffix}"
    if text == "dir":
        path.mkdir()
    elif isinstance(text, bytes):
        path.write_bytes(text)
    elif text is not None:
        path.write_text(text)
    out = tmp_path / "out"
    rc, _, err = cli(capsys, "evaluate", "passive:5000", "--suite", path, "--workers", 1,
                     "--reference", REF, "--out", out)
    assert rc == 2, (case, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith(f"terminal-entry evaluate: error: {key}"), (case, line)
    assert what in line, (case, line)
    assert "Traceback" not in err
    assert not out.exists()


def test_a_fifo_is_refused_without_blocking(tmp_path, capsys):
    fifo = tmp_path / "entries.json"
    os.mkfifo(fifo)
    rc, _, err = cli(capsys, "evaluate", "passive:5000", "--suite", fifo, "--out", tmp_path / "o")
    assert rc == 2 and "not a regular file" in err


# --------------------------------------------------------------------------
# learned

def test_learned_names_the_selected_policy_once():
    from terminal_entry.agents import LEARNED_PATH, MODELS_DIR, learned_model
    data = json.loads(LEARNED_PATH.read_text())
    assert LEARNED_PATH.parent == MODELS_DIR
    assert not Path(data["model"]).is_absolute() and data["chosen_on"] == "validation"
    sel = json.loads((MODELS_DIR.parent / "benchmarks" / "results" / "policy_selection.json").read_text())
    assert sel["chosen"] == f"models/{data['model']}"        # the policy the selection chose
    folder = MODELS_DIR / data["model"]
    assert learned_model() == (folder / "model.zip" if (folder / "model.zip").is_file() else folder)


@pytest.mark.parametrize("text, what", [
    ('{"model": "/abs/path"}', "relative"),
    ('{"model": "../outside"}', "relative"),
    ('{"chosen_by": "x"}', "relative"),
    ('{"model": "ppo/nonesuch"}', "holds neither model.zip nor plan_values.npz"),
    ("not json", "not valid JSON"),
])
def test_learned_file_errors(tmp_path, text, what):
    from terminal_entry.agents import learned_model
    p = tmp_path / "learned.json"
    p.write_text(text)
    with pytest.raises((ValueError, FileNotFoundError)) as e:
        learned_model(p)
    assert what in str(e.value)


def test_learned_may_name_a_plan_value_policy(tmp_path, monkeypatch):
    """A learned.json whose folder holds plan_values.npz: ``learned`` is that
    plan-value policy (the selection may choose one), its spec ``plans:FOLDER``."""
    import shutil
    import terminal_entry.agents as A
    from terminal_entry.agents.plan_values import PlanValues
    from terminal_entry.training.evaluate import make_env
    shutil.copytree(A.MODELS_DIR / "plan_values" / "TerminalEntry-v0_0" / "best", tmp_path / "pv" / "best")
    p = tmp_path / "learned.json"
    p.write_text(json.dumps({"model": "pv/best", "chosen_on": "validation"}))
    assert A.learned_model(p) == tmp_path / "pv" / "best"
    assert A.learned_spec(p) == f"plans:{tmp_path / 'pv' / 'best'}"
    monkeypatch.setattr(A, "LEARNED_PATH", p)
    pol = A.make_agent("learned", make_env())
    assert isinstance(pol, PlanValues) and pol.folder == tmp_path / "pv" / "best"


@pytest.mark.slow
def test_learned_evaluates_from_another_folder(tmp_path):
    """``terminal-entry evaluate learned --suite FILE`` in a folder with no
    models/: the console script of this environment, a fresh interpreter."""
    (tmp_path / "mine.json").write_text(json.dumps(ENTRIES[:2]))
    exe = Path(sys.executable).with_name("terminal-entry")
    cmd = [str(exe)] if exe.is_file() else [sys.executable, "-m", "terminal_entry.training.cli"]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    res = subprocess.run(cmd + ["evaluate", "learned", "--suite", "mine.json", "--workers", "1",
                                "--no-reference", "--out", "ev"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    summary = json.loads((tmp_path / "ev" / "summary.json").read_text())
    from terminal_entry.agents import learned_model, learned_spec
    assert summary["model"] == learned_spec() and summary["episodes"] == 2
    assert summary["model"].endswith(str(learned_model()))
    if learned_model().name == "model.zip":                 # an SB3 archive: the statistics it was read with
        assert summary["statistics"].endswith("vecnormalize.json")
    assert not (tmp_path / "models").exists()
