"""Multi-process studies against a real PostgreSQL server (issue 14): `tune`
with two worker processes and `design` run as two separate processes (as on
two machines) each share one study in one database.

The server comes from the environment variable TERMINAL_ENTRY_TEST_POSTGRES, a
SQLAlchemy URL (`.ci/run` starts a throw-away server and sets it). Without it
the tests are skipped locally, but fail under CI (CI=true), where a missing
server is a broken set-up, not a reason to skip.
"""
from __future__ import annotations

import csv
import os
import subprocess
import sys
import uuid

import numpy as np
import pytest

DSN = os.environ.get("TERMINAL_ENTRY_TEST_POSTGRES")
if not DSN:
    if os.environ.get("CI"):
        pytest.fail("CI: TERMINAL_ENTRY_TEST_POSTGRES is not set (.ci/run starts the server)", pytrace=False)
    pytest.skip("no PostgreSQL server: set TERMINAL_ENTRY_TEST_POSTGRES=postgresql+psycopg2://USER@HOST:PORT/DB "
                "(source .ci/postgres as root starts one)", allow_module_level=True)
optuna = pytest.importorskip("optuna")

from optuna.trial import TrialState  # noqa: E402

# one after the other on one test worker: the first creates optuna's tables,
# which two processes creating them at once can race on
pytestmark = pytest.mark.xdist_group("postgres")

from terminal_entry.training import design as D  # noqa: E402
from terminal_entry.training.pareto import non_dominated  # noqa: E402

CLI = [sys.executable, "-m", "terminal_entry.training.cli"]
FINISHED = (TrialState.COMPLETE, TrialState.PRUNED)


def _env():
    return {**os.environ, "OMP_NUM_THREADS": "1"}


def _finished(name):
    return [t for t in optuna.load_study(study_name=name, storage=DSN).trials if t.state in FINISHED]


def test_tune_two_workers_share_one_postgres_study(tmp_path):
    name = f"tune-{uuid.uuid4().hex[:8]}"
    r = subprocess.run([*CLI, "tune", "--algo", "ppo", "--trials", "4", "--storage", DSN, "--study-name", name,
                        "--workers", "2", "--timesteps", "256", "--eval-freq", "128", "--eval-episodes", "2",
                        "--n-envs", "2", "--root", tmp_path / "trials"],
                       env=_env(), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    done = _finished(name)
    assert 4 <= len(done) <= 5                                  # each worker stops at the total
    assert len({t.user_attrs["worker"] for t in done}) == 2     # both processes ran trials


def test_design_two_processes_share_one_postgres_study(tmp_path):
    name = f"design-{uuid.uuid4().hex[:8]}"
    trials = 16

    def cmd(k):
        return [*CLI, "design", "--vary", "trumpet.spring.stiffness=2000:40000:log",
                "--vary", "trumpet.damper.coefficient=1125:180000:log", "--episodes", "2",
                "--trials", str(trials), "--population", "8", "--storage", DSN, "--study-name", name,
                "--map-points", "0", "--rigid-episodes", "0", "--compare", "none", "--no-progress",
                "--out", tmp_path / f"out{k}"]
    procs = [subprocess.Popen([str(c) for c in cmd(k)], env=_env(), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for k in (0, 1)]
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err[-2000:]
    done = _finished(name)
    assert trials <= len(done) <= trials + 1
    assert len({t.user_attrs["worker"] for t in done}) == 2
    # the report of the process that finished last covers every trial; its
    # front is the non-dominated set of the feasible ones
    with open(tmp_path / "out1" / "trials.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    with open(tmp_path / "out0" / "trials.csv", newline="") as f:
        rows = max(rows, list(csv.DictReader(f)), key=len)
    assert len(rows) == len(done)
    feas = [t for t in rows if t["feasible"] == "True"]
    pts = D.minimized(np.array([[float(t["peak_mean"]), float(t["energy_out"])] for t in feas]),
                      ("peak_mean", "energy_out"))
    assert feas and [t["pareto"] == "True" for t in feas] == non_dominated(pts).tolist()
