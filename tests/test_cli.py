"""The ``terminal-entry`` command line (issue 2: CLI, bad input, output files).

Runs ``training.cli.main`` in-process (fast) and the installed console script
once. Everything runs in the compliant mode except one rigid smoke test.
"""
from __future__ import annotations

import csv
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import terminal_entry.envs.physics.run as run_module
import terminal_entry.training.plots as plots_module
from terminal_entry.envs.physics.run import simulate
from terminal_entry.training.cli import main
from terminal_entry.training.study import STUDY_ENTRIES

MODEL_COLUMNS = ["t", "x", "phi_1", "dphi_1", "phi_2", "dphi_2", "phi_3", "dphi_3", "phi_T", "dphi_T",
                 "F_N", "F_x", "F_y", "d", "E_vehicle", "E_trumpet", "E_contact", "W_damper",
                 "W_joints", "W_contact", "W_rope"]
SUMMARY_FIELDS = ["peak_contact_force_trumpet", "peak_contact_force_rail", "impulse", "contact_time",
                  "n_contacts", "max_trumpet_angle", "energy_transferred", "damper_work"]
NARROW_MOUTH = ["--set", "swing.amplitude=1.2", "--set", "vehicle.sheave.distance=1.0"]


from conftest import cli, read_csv  # noqa: E402  (shared test helpers)


def column(header, rows, name):
    i = header.index(name)
    return np.array([float(r[i]) for r in rows])


@pytest.fixture
def no_run(monkeypatch):
    """Fail the test if a simulation starts: bad input is refused before."""
    def refuse(*a, **k):
        raise AssertionError("the simulation ran on bad input")
    monkeypatch.setattr(run_module, "simulate", refuse)


# --------------------------------------------------------------------------
# bad input: exit status 2, one line naming the key, nothing run or written

BAD_SETS = {
    "zero mass": (["vehicle.bodies.1.masses.0.mass=0"], "vehicle.bodies.1.masses.0.mass"),
    "negative mass": (["vehicle.bodies.0.masses.1.mass=-5"], "vehicle.bodies.0.masses.1.mass"),
    "non-increasing stations": (["trumpet.profile.stations=[0, 1.5, 1.0, 4.5]"], "trumpet.profile.stations.2"),
    "lists of different lengths": (["trumpet.profile.half_width=[0.015, 0.035, 0.07]"], "trumpet.profile.half_width"),
    "swing lists of wrong length": (["swing.angles=[0.1]", "swing.rates=[0.0]"], "swing.angles"),
    "unknown hanger": (["vehicle.hanger=triple"], "vehicle.hanger"),
    "hanger without its bodies": (["vehicle.hanger=rigid"], "vehicle.bodies"),
    "unknown profile": (["trumpet.profile.shape=bezier"], "trumpet.profile.shape"),
    "swing amplitude outside": (["swing.amplitude=1.6"], "swing.amplitude"),
    "swing angle outside": (["swing.angles=[0.1, -1.6]", "swing.rates=[0, 0]"], "swing.angles.1"),
    "channel narrower than the sheave": (["vehicle.sheave.radius=0.02"], "trumpet.profile.half_width"),
    "damper above its range": (["trumpet.damper.coefficient=1e6"], "trumpet.damper.coefficient"),
    "damper below its range": (["trumpet.damper.coefficient=10"], "trumpet.damper.coefficient"),
    "unknown dotted key": (["trumpet.colour=red"], "trumpet.colour"),
    "unknown nested key": (["vehicle.bodies.0.masses.0.weight=1"], "vehicle.bodies.0.masses.0.weight"),
    "index that does not exist": (["vehicle.bodies.2.length=1"], "vehicle.bodies.2.length"),
    "nested index that does not exist": (["vehicle.bodies.1.masses.5.mass=1"], "vehicle.bodies.1.masses.5.mass"),
    "list index that does not exist": (["trumpet.profile.stations.7=5"], "trumpet.profile.stations.7"),
    "part of a single value": (["speed.0=1"], "speed.0"),
    "speed zero": (["speed=0"], "speed"),
    "speed negative": (["speed=-3"], "speed"),
    "speed not a number": (["speed=fast"], "speed"),
    "set without value": (["speed"], "--set"),
}


@pytest.mark.parametrize("case", list(BAD_SETS))
def test_bad_set_is_refused(case, capsys, tmp_path, no_run):
    sets, key = BAD_SETS[case]
    out = tmp_path / "run.csv"
    argv = ["simulate", "--out", out]
    for s in sets:
        argv += ["--set", s]
    rc, _, err = cli(capsys, *argv)
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert f"error: {key}: " in lines[0]
    assert "Traceback" not in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


BAD_FILES = {
    "malformed YAML": ("speed: [1, 2\n", "malformed YAML"),
    "unknown key": ("vehicle:\n  colour: red\n", "vehicle.colour"),
    "zero mass": ("vehicle:\n  bodies:\n    - length: 3.0\n      masses: [{mass: 0.0, distance: 0.1}]\n"
                  "    - masses: [{mass: 400.0, distance: 1.2}]\n", "vehicle.bodies.0.masses.0.mass"),
    "non-increasing stations": ("trumpet:\n  profile:\n    stations: [0.0, 3.0, 1.5, 4.5]\n",
                                "trumpet.profile.stations"),
    "lists of different lengths": ("trumpet:\n  profile:\n    stations: [0.0, 2.0, 4.5]\n",
                                   "trumpet.profile.half_width"),
    "unknown hanger": ("vehicle: {hanger: tripod}\n", "vehicle.hanger"),
    "swing outside": ("swing: {amplitude: -2.0, phase: 0.0}\n", "swing.amplitude"),
    "speed": ("speed: 0\n", "speed"),
    "not a mapping": ("- 1\n- 2\n", "a scenario must be a YAML mapping"),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_scenario_file_is_refused(case, capsys, tmp_path, no_run):
    text, needle = BAD_FILES[case]
    scen = tmp_path / "scenario.yaml"
    scen.write_text(text)
    out = tmp_path / "run.csv"
    rc, _, err = cli(capsys, "simulate", scen, "--out", out)
    assert rc == 2
    assert len(err.strip().splitlines()) == 1, err
    assert needle in err and "Traceback" not in err
    assert not out.exists()


def test_missing_scenario_and_bad_options(capsys, tmp_path, no_run):
    rc, _, err = cli(capsys, "simulate", tmp_path / "nope.yaml", "--out", tmp_path / "r.csv")
    assert rc == 2 and "nope.yaml" in err and len(err.strip().splitlines()) == 1
    rc, _, err = cli(capsys, "simulate", "--out", tmp_path)  # a directory
    assert rc == 2 and "--out" in err
    rc, _, err = cli(capsys, "simulate", "--out", tmp_path / "r.csv", "--plot", tmp_path / "c.gif")
    assert rc == 2 and "--plot" in err
    rc, _, err = cli(capsys, "study", "--out", tmp_path / "s", "--contact", "compliant", "--entries", "nope")
    assert rc == 2 and "--entries" in err
    rc, _, err = cli(capsys, "study", "--out", tmp_path / "s", "--contact", "compliant",
                     "--set", "speed=-1")
    assert rc == 2 and "speed" in err
    rc, _, err = cli(capsys, "frobnicate")
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_help(capsys):
    assert main(["--help"]) == 0
    assert main(["simulate", "--help"]) == 0
    assert "--set" in capsys.readouterr().out


def test_version_is_the_distribution_version(capsys):
    from importlib.metadata import version
    import terminal_entry
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"terminal-entry {version('terminal-entry')}"
    assert terminal_entry.__version__ == version("terminal-entry")


def test_console_script_bad_input(tmp_path):
    exe = Path(sys.executable).with_name("terminal-entry")
    exe = str(exe) if exe.exists() else shutil.which("terminal-entry")
    assert exe, "the terminal-entry console script is not installed (pip install -e .)"
    out = tmp_path / "run.csv"
    p = subprocess.run([exe, "simulate", "--set", "vehicle.bodies.1.masses.0.mass=-1", "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [
        "terminal-entry simulate: error: vehicle.bodies.1.masses.0.mass: must be in [1, 20000] kg, got -1"]
    assert p.stdout == "" and not out.exists()


# --------------------------------------------------------------------------
# simulate

def test_simulate_without_out_writes_name_csv_here(capsys, tmp_path, monkeypatch):
    """The README's first line: no --out writes NAME.csv in the current folder and says so."""
    monkeypatch.chdir(tmp_path)
    rc, stdout, err = cli(capsys, "simulate")
    assert rc == 0, err
    assert stdout.startswith("wrote reference.csv (")
    assert read_csv(tmp_path / "reference.csv")[0][:len(MODEL_COLUMNS)] == MODEL_COLUMNS
    rc, stdout, err = cli(capsys, "simulate", "chair")
    assert rc == 0 and stdout.startswith("wrote chair.csv (") and (tmp_path / "chair.csv").is_file()


def test_simulate_writes_model_csv(capsys, tmp_path):
    out = tmp_path / "run.csv"
    rc, stdout, err = cli(capsys, "simulate", "--out", out)
    assert rc == 0, err
    assert str(out) in stdout
    header, rows = read_csv(out)
    assert header[:len(MODEL_COLUMNS)] == MODEL_COLUMNS
    assert len(rows) > 100
    empty = {"phi_3", "dphi_3"}  # the reference hanger has two bodies
    for r in rows:
        assert len(r) == len(header)
        for name, v in zip(header, r):
            if name in empty:
                assert v == ""
            else:
                assert math.isfinite(float(v)), (name, v)
    assert [p.name for p in tmp_path.iterdir()] == ["run.csv"]  # no temp file left


def test_set_nested_and_indexed_keys(capsys, tmp_path):
    over = {"speed": 4.0, "vehicle.bodies.1.masses.0.mass": 700.0, "trumpet.profile.half_width.3": 0.13,
            "swing.phase": 0.5}
    out = tmp_path / "run.csv"
    rc, _, err = cli(capsys, "simulate", "reference", "--out", out,
                     *sum((["--set", f"{k}={v}"] for k, v in over.items()), []))
    assert rc == 0, err
    header, rows = read_csv(out)
    want = simulate(None, over).columns
    base = simulate(None).columns
    for name in ("x", "E_vehicle", "gap_left", "phi_T", "F_N"):
        np.testing.assert_allclose(column(header, rows, name), want[name], rtol=1e-12, atol=1e-12)
    assert column(header, rows, "E_vehicle")[0] != pytest.approx(base["E_vehicle"][0])
    x, t = column(header, rows, "x"), column(header, rows, "t")
    np.testing.assert_allclose(np.diff(x) / np.diff(t), 4.0)


def test_scenario_file_then_set(capsys, tmp_path):
    scen = tmp_path / "slow.yaml"
    scen.write_text("speed: 2.0\ntrumpet:\n  profile: {shape: spline}\n")
    out = tmp_path / "run.csv"
    rc, _, err = cli(capsys, "simulate", scen, "--out", out, "--set", "speed=5")
    assert rc == 0, err
    header, rows = read_csv(out)
    x, t = column(header, rows, "x"), column(header, rows, "t")
    np.testing.assert_allclose(np.diff(x) / np.diff(t), 5.0)  # --set wins over the file
    want = simulate(str(scen), {"speed": 5.0}).columns
    np.testing.assert_allclose(column(header, rows, "F_N"), want["F_N"], rtol=1e-12, atol=1e-9)


def test_plot_writes_png(capsys, tmp_path):
    out, png = tmp_path / "run.csv", tmp_path / "chart.png"
    rc, stdout, err = cli(capsys, "simulate", "--out", out, "--plot", png)
    assert rc == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert str(png) in stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chart.png", "run.csv"]


def test_mouth_too_narrow_leaves_no_file(capsys, tmp_path):
    out, png = tmp_path / "run.csv", tmp_path / "chart.png"
    rc, _, err = cli(capsys, "simulate", "--out", out, "--plot", png, *NARROW_MOUTH)
    assert rc == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "mouth is too narrow" in lines[0] and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
    # a narrow mouth rather than a wide swing
    rc, _, err = cli(capsys, "simulate", "--out", out,
                     "--set", "trumpet.profile.half_width=[0.015, 0.02, 0.025, 0.03]")
    assert rc == 1 and "mouth" in err and list(tmp_path.iterdir()) == []


def test_blow_up_is_one_line_and_no_file(capsys, tmp_path, monkeypatch):
    from terminal_entry.envs.physics.run import SimulationError

    def blow_up(*a, **k):
        raise SimulationError("the simulation blew up (non-finite state) after t = 1.2 s, phi_1 = 0.1")
    monkeypatch.setattr(run_module, "simulate", blow_up)
    rc, _, err = cli(capsys, "simulate", "--out", tmp_path / "run.csv")
    assert rc == 1
    assert err.strip().splitlines() == [
        "terminal-entry simulate: failed: the simulation blew up (non-finite state) after t = 1.2 s, phi_1 = 0.1"]
    assert list(tmp_path.iterdir()) == []


def test_failing_chart_leaves_no_csv(capsys, tmp_path, monkeypatch):
    def broken(*a, **k):
        raise RuntimeError("chart failed")
    monkeypatch.setattr(plots_module, "entry_figure", broken)
    with pytest.raises(RuntimeError, match="chart failed"):
        main(["simulate", "--out", str(tmp_path / "run.csv"), "--plot", str(tmp_path / "c.png")])
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------
# study

def test_study_compliant_writes_everything(capsys, tmp_path):
    d = tmp_path / "study"
    rc, stdout, err = cli(capsys, "study", "--out", d, "--contact", "compliant")
    assert rc == 0, err
    expected = {f"{n}.{ext}" for n in STUDY_ENTRIES for ext in ("csv", "png")} | {"summary.md", "summary.csv"}
    assert {p.name for p in d.iterdir()} == expected  # and no staging folder left
    assert str(d) in stdout
    for n in STUDY_ENTRIES:
        header, rows = read_csv(d / f"{n}.csv")
        assert header[:len(MODEL_COLUMNS)] == MODEL_COLUMNS and rows
        assert (d / f"{n}.png").read_bytes()[:4] == b"\x89PNG"
    with open(d / "summary.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert [r["entry"] for r in table] == list(STUDY_ENTRIES)
    for r in table:
        assert all(math.isfinite(float(r[k])) for k in SUMMARY_FIELDS)
        assert r["contact"] == "compliant"
    # the same numbers as the Python API
    ref = simulate(__import__("training.study", fromlist=["x"]).study_scenario("reference", "compliant"))
    assert float(table[0]["peak_contact_force_trumpet"]) == ref.summary["peak_contact_force_trumpet"]
    md = (d / "summary.md").read_text()
    assert "| entry | peak F_N trumpet [N] | peak F_N rail [N] | impulse [N s]" in md
    assert all(f"| {n} |" in md for n in STUDY_ENTRIES)


def test_study_failing_entry_writes_nothing(capsys, tmp_path):
    d = tmp_path / "study"
    rc, _, err = cli(capsys, "study", "--out", d, "--contact", "compliant",
                     "--entries", "reference", "speed_6", *NARROW_MOUTH)
    assert rc == 1 and "mouth" in err and len(err.strip().splitlines()) == 1
    assert not d.exists()  # the folder it created is gone too
    d.mkdir()
    (d / "keep.txt").write_text("x")
    rc, _, err = cli(capsys, "study", "--out", d, "--contact", "compliant", "--entries", "reference", *NARROW_MOUTH)
    assert rc == 1 and [p.name for p in d.iterdir()] == ["keep.txt"]


def test_study_rigid_smoke(capsys, tmp_path):
    d = tmp_path / "study"
    rc, _, err = cli(capsys, "study", "--out", d, "--entries", "reference")  # rigid is the default
    assert rc == 0, err
    assert {p.name for p in d.iterdir()} == {"reference.csv", "reference.png", "summary.md", "summary.csv"}
    with open(d / "summary.csv", newline="") as f:
        (row,) = list(csv.DictReader(f))
    assert row["contact"] == "rigid" and float(row["peak_contact_force_trumpet"]) > 0.0
