"""A regular (non-editable) install beside PyPI packages with the old clashing
names (issue 14). Slow: a fresh virtual environment and a wheel build (about a
minute); deselect with -m 'not slow'.

The wheels of PyPI's ``envs``, ``agents`` and ``configs`` put top-level
packages of those names into site-packages; a dummy distribution with the
same three top-level packages stands in for them (no registry needed).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SKIP = shutil.ignore_patterns(".venv", ".git", "build", "dist", "runs", "out", "*.egg-info",
                              "__pycache__", ".pytest_cache", ".hypothesis", "benchmarks", "tests")

CHECK = r"""
import sys, gymnasium, numpy as np
import envs, agents, configs                      # the clashing distribution, intact
assert envs.CLASH == agents.CLASH == configs.CLASH == "dummy", "the dummy packages were overwritten"
import terminal_entry
from terminal_entry.agents import MODELS_DIR, make_agent
from terminal_entry.training.train import model_runs
assert "site-packages" in terminal_entry.__file__, terminal_entry.__file__
env = gymnasium.make("TerminalEntry-v0")
obs, info = env.reset(seed=0)
obs, r, term, trunc, info = env.step(np.zeros(1, np.float32))
assert np.isfinite(r)
assert len(model_runs(MODELS_DIR)) == N_MODELS, MODELS_DIR  # models shipped as package data
agent = make_agent("best-passive", env)                         # tuned.json from the package
learned = make_agent("learned", env)                            # learned.json names a shipped model
from terminal_entry.agents import learned_model
assert "site-packages" in str(learned_model()), learned_model()   # ... from the package's models
from importlib.resources import files
assert (files("terminal_entry") / "py.typed").is_file()         # PEP 561: typed
print("ok", terminal_entry.__version__)
"""


def _dummy_wheel(folder: Path) -> Path:
    """A wheel with top-level packages envs, agents and configs, as PyPI's have."""
    whl = folder / "clash-1.0-py3-none-any.whl"
    files = {f"{name}/__init__.py": 'CLASH = "dummy"\n' for name in ("envs", "agents", "configs")}
    files["clash-1.0.dist-info/METADATA"] = "Metadata-Version: 2.1\nName: clash\nVersion: 1.0\n"
    files["clash-1.0.dist-info/WHEEL"] = ("Wheel-Version: 1.0\nGenerator: test\nRoot-Is-Purelib: true\n"
                                          "Tag: py3-none-any\n")
    files["clash-1.0.dist-info/RECORD"] = "".join(f"{n},,\n" for n in files) + "clash-1.0.dist-info/RECORD,,\n"
    with zipfile.ZipFile(whl, "w") as z:
        for name, text in files.items():
            z.writestr(name, text)
    return whl


def _run(cmd, cwd, timeout=600):
    # the fresh environment sees nothing of this one's PYTHONPATH
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    assert r.returncode == 0, f"{cmd} failed:\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}"
    return r.stdout


@pytest.mark.slow
def test_regular_install_beside_clashing_top_level_packages(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=SKIP)
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", venv], tmp_path)
    py, pip = venv / "bin" / "python", [venv / "bin" / "python", "-m", "pip", "-q"]
    wheel = _dummy_wheel(tmp_path)
    # the clashing packages before and after ours: neither install overwrites the other
    _run([*pip, "install", "--no-deps", wheel], tmp_path)
    _run([*pip, "install", "--no-deps", src], tmp_path)
    _run([*pip, "install", "--no-deps", "--force-reinstall", wheel], tmp_path)
    # the dependencies: this interpreter's, after the fresh environment's own packages
    site = Path(_run([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"], tmp_path).strip())
    (site / "zz_outer.pth").write_text(sysconfig.get_path("purelib") + "\n")
    n_models = len(list((ROOT / "models").glob("*/*/model.zip")))       # the checkout's, all shipped
    out = _run([py, "-c", CHECK.replace("N_MODELS", str(n_models))], tmp_path)
    assert out.startswith("ok ")
    version = _run([venv / "bin" / "terminal-entry", "--version"], tmp_path)
    assert version.split() == ["terminal-entry", out.split()[1]]
    # a regular install has no source tree: the parameter sets come from the package
    _run([venv / "bin" / "terminal-entry", "simulate", "gondola", "--out", tmp_path / "g.csv"], tmp_path)
    assert (tmp_path / "g.csv").read_text().startswith("t,x,phi_1")
