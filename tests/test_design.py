"""Design studies (issue 6): Pareto tools, the search, its storage, the CLI."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import cli  # noqa: E402  (shared test helpers)
from terminal_entry.training import design as D
from terminal_entry.training.pareto import hypervolume, non_dominated, reference_point

pytest.importorskip("optuna")

STIFF = "trumpet.spring.stiffness=2000:40000:log"
DAMP = "trumpet.damper.coefficient=1125:180000:log"


# --------------------------------------------------------------------------
# Pareto front and hypervolume

def test_non_dominated_and_hypervolume_known_values():
    p = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [2.5, 2.5], [np.nan, 0.0]])
    assert non_dominated(p).tolist() == [True, True, True, False, False]
    # staircase under (4, 4): 3*1 + 2*1 + 1*1
    assert hypervolume(p, [4.0, 4.0]) == pytest.approx(6.0)
    # 3-D: two boxes with ref (2, 2, 2): 1 + 1 - overlap 0.5*... computed by inclusion-exclusion
    q = np.array([[0.0, 1.0, 1.0], [1.0, 0.0, 0.5]])
    v1 = 2 * 1 * 1
    v2 = 1 * 2 * 1.5
    overlap = 1 * 1 * 1          # [1,2] x [1,2] x [1,2]
    assert hypervolume(q, [2.0, 2.0, 2.0]) == pytest.approx(v1 + v2 - overlap)
    assert hypervolume(np.empty((0, 2)), [1.0, 1.0]) == 0.0


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=12))
def test_hypervolume_matches_monte_carlo_and_ignores_dominated(points):
    p = np.array(points)
    ref = np.array([1.1, 1.1, 1.1])
    hv = hypervolume(p, ref)
    assert hv == pytest.approx(hypervolume(p[non_dominated(p)], ref), abs=1e-12)
    u = np.random.default_rng(0).random((20000, 3)) * 1.1
    dominated = (p[None, :, :] <= u[:, None, :]).all(axis=2).any(axis=1)
    assert hv == pytest.approx(dominated.mean() * 1.1 ** 3, abs=0.03)


# --------------------------------------------------------------------------
# the design space: what is refused

@pytest.mark.parametrize("vary, key", [
    ("trumpet.spring.stiffnes=1:2", "trumpet.spring.stiffnes"),        # unknown key
    ("trumpet.spring.stiffness=-1000:5000", "trumpet.spring.stiffness"),  # outside physical sense
    ("trumpet.spring.stiffness=5000:5000", "trumpet.spring.stiffness"),   # LOW >= HIGH
    ("trumpet.profile.shape=0:1", "trumpet.profile.shape"),              # not numeric
    ("speed=1:6", "speed"),                                               # set by the suite
])
def test_design_space_refuses_bad_keys_and_ranges(vary, key):
    with pytest.raises(D.ScenarioError) as e:
        D.DesignSpace.build([D.parse_vary(vary)])
    assert e.value.key == key


def test_cli_bad_input_exits_2_with_one_line(capsys, tmp_path):
    cases = [
        (["--vary", "trumpet.spring.stiffnes=1:2"], "trumpet.spring.stiffnes"),
        (["--vary", "trumpet.spring.stiffness=-5:10"], "trumpet.spring.stiffness"),
        (["--vary", "trumpet.spring.stiffness=9:3"], "LOW must be below HIGH"),
        (["--vary", STIFF, "--episodes", "0"], "empty"),
        (["--vary", STIFF, "--suite", "nope"], "--suite"),
        (["--vary", STIFF, "--objective", "comfort"], "--objective"),
        ([], "--vary"),
    ]
    for extra, text in cases:
        rc, _, err = cli(capsys, "design", *extra, "--out", tmp_path / "o")
        assert rc == 2, (extra, err)
        assert len(err.strip().splitlines()) == 1 and text in err, err
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------------------
# the multi-objective sampler against a dense grid

def test_nsga2_front_reaches_the_dense_grid_front(tmp_path):
    """Two keys, small enough to grid-search: NSGA-II's front has at least
    0.98 of the hypervolume of a 15 x 15 grid's, same reference point."""
    from terminal_entry.envs import scenarios as sc
    from terminal_entry.training.evaluate import Evaluator
    space = D.DesignSpace.build([D.parse_vary(STIFF), D.parse_vary(DAMP)])
    entries = sc.suite("train", space.base)[:4]
    objectives = ("peak_mean", "energy_out")
    ev = Evaluator(1, progress=False)
    grid = []
    for s in space.variables[0].grid(15):
        for c in space.variables[1].grid(15):
            m = D.evaluate_design(space, {space.keys[0]: s, space.keys[1]: c}, entries, "passive", ev).metrics
            grid.append([m[o] for o in objectives])
    grid = D.minimized(np.array(grid), objectives)
    job = D.search_job(space, entries, objectives, "passive", 100, f"sqlite:///{tmp_path / 's.db'}", "hv",
                       "train", seed=0, population=20)
    study = D.run_search(job)
    rows = D.trial_table(study, space, objectives)
    assert sum(r["state"] == "complete" for r in rows) == 100
    found = D.front_points(rows, objectives)
    ref = reference_point(grid, found)
    ratio = hypervolume(found, ref) / hypervolume(grid, ref)
    print(f"hypervolume NSGA-II / grid = {ratio:.4f}")
    assert ratio >= 0.98


# --------------------------------------------------------------------------
# shared storage: two workers, kill and resume, the whole report

def _design_cmd(out, trials, *extra):
    return [sys.executable, "-m", "terminal_entry.training.cli", "design", "--vary", STIFF, "--vary", DAMP, "--episodes", "2",
            "--trials", str(trials), "--population", "8", "--out", str(out), "--no-progress", *extra]


def _study(out):
    import optuna
    return optuna.load_study(study_name="design", storage=f"sqlite:///{out / 'study.db'}")


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_two_workers_share_one_study_and_the_report_is_complete(tmp_path):
    out = tmp_path / "two"
    policy = "sb3:models/ppo/TerminalEntry-v0_1/model.zip"
    r = subprocess.run(_design_cmd(out, 16, "--workers", "2", "--map-points", "2", "--rigid-episodes", "1",
                                   "--compare", "force-limit", "--tune-episodes", "2", "--policy", policy),
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    trials = _rows(out / "trials.csv")
    assert len(trials) == 16                                  # exactly the requested trials
    workers = {t["worker"] for t in trials}
    assert len(workers) == 2, workers                         # both processes contributed
    # one front over the union of both workers' trials
    feas = [t for t in trials if t["feasible"] == "True"]
    pts = D.minimized(np.array([[float(t["peak_mean"]), float(t["energy_out"])] for t in feas]),
                      ("peak_mean", "energy_out"))
    assert [t["pareto"] == "True" for t in feas] == non_dominated(pts).tolist()
    for name in ("pareto.csv", "pareto.png", "pareto.json", "designs.json", "design_D1.yaml", "sensitivity.csv",
                 "sensitivity.png", "rigid_check.csv", "semi_active.csv", "entry_D1.png", "summary.md"):
        assert (out / name).is_file(), name
    designs = json.loads((out / "designs.json").read_text())
    from terminal_entry.envs.physics.params import load_scenario
    d1 = load_scenario(out / "design_D1.yaml")                # a valid scenario file
    assert d1.data["trumpet"]["spring"]["stiffness"] == pytest.approx(
        designs["D1"]["values"]["trumpet.spring.stiffness"])
    comp = _rows(out / "semi_active.csv")
    base = {c["controller"]: c for c in comp if c["design"] == "base"}
    assert {"passive", "best-passive", "force-limit", policy} <= set(base)
    assert base[policy]["note"] == "" and base[policy]["return"] != ""   # the reference mounting: in distribution
    d1_policy = [c for c in comp if c["design"] == "D1" and c["controller"] == policy]
    assert d1_policy and d1_policy[0]["note"].startswith("not run")
    # best-passive re-tuned per mounting is at least as good as the mounting's own damper
    assert float(base["best-passive"]["return"]) >= float(base["passive"]["return"]) - 1e-9
    assert len(_rows(out / "sensitivity.csv")) == 4
    rigid = _rows(out / "rigid_check.csv")
    assert rigid and all(float(x["peak_rigid"]) > 0 for x in rigid if x["rigid_status"] == "ok")


def test_two_searches_on_one_storage_end_with_exactly_the_trials_and_distinct_parameters(tmp_path):
    """Two separate design commands, same seed, one new storage: together
    exactly --trials trials, and no parameter set tried twice (each worker
    seeds its sampler with its own slot)."""
    out = tmp_path / "two"
    cmd = _design_cmd(out, 8, "--map-points", "0", "--rigid-episodes", "0", "--compare", "none", "--seed", "0")
    procs = [subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err[-2000:]
    study = _study(out)
    assert len(study.trials) == 8, [t.state for t in study.trials]
    params = [tuple(sorted(t.params.items())) for t in study.trials]
    assert len(set(params)) == len(params)
    assert study.user_attrs["worker_slots"] == 2


def test_a_killed_search_resumes_from_its_storage(tmp_path):
    from optuna.trial import TrialState
    out = tmp_path / "kill"
    cmd = _design_cmd(out, 30, "--map-points", "0", "--rigid-episodes", "0", "--compare", "none")
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    before = []
    while time.time() < deadline:
        time.sleep(0.5)
        if (out / "study.db").exists():
            try:
                before = [t for t in _study(out).trials if t.state == TrialState.COMPLETE]
            except Exception:        # the study is being created
                continue
            if len(before) >= 5:
                break
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    assert 5 <= len(before) < 30
    killed = {t.number: t.params for t in _study(out).trials if t.state == TrialState.COMPLETE}
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    study = _study(out)
    done = [t for t in study.trials if t.state in (TrialState.COMPLETE, TrialState.PRUNED)]
    assert len(done) == 30
    after = {t.number: t.params for t in study.trials if t.state == TrialState.COMPLETE}
    assert all(after[n] == prm for n, prm in killed.items())   # the trials before the kill are kept
    assert not [t for t in study.trials if t.state == TrialState.RUNNING]   # the killed one is failed
    # a resume with other settings is refused
    r = subprocess.run(_design_cmd(out, 30, "--objective", "peak_p95,energy_out"), capture_output=True, text=True)
    assert r.returncode == 2 and "other settings" in r.stderr


def test_controller_retuned_per_candidate_is_at_least_the_mountings_own_damper():
    """--controller best-passive re-tunes the constant coefficient for each
    candidate mounting: never worse than the mounting's own coefficient on
    the entries it is tuned on, and inside the damper range."""
    from terminal_entry.envs import scenarios as sc
    space = D.DesignSpace.build([D.parse_vary(STIFF)])
    entries = sc.suite("train", space.base)[:3]
    values = {space.keys[0]: 15000.0}
    own = D.evaluate_design(space, values, entries, "passive")
    tuned = D.evaluate_design(space, values, entries, "best-passive")
    assert 500.0 <= tuned.controller_params["coefficient"] <= 80000.0
    assert tuned.metrics["return"] >= own.metrics["return"]
    assert tuned.controller_spec.startswith("passive:")


def test_a_trial_killed_before_it_names_its_worker_is_failed_on_resume(tmp_path):
    """A process killed between asking for a trial and naming itself on it
    leaves a running trial with no worker: a resume on the local storage fails
    it (so it does not hold a slot of the budget), and leaves live workers' alone."""
    import optuna
    from optuna.trial import TrialState

    from terminal_entry.training.tune import fail_stale_trials, make_storage, worker_id
    url = f"sqlite:///{tmp_path / 's.db'}"
    study = optuna.create_study(study_name="s", storage=make_storage(url))
    orphan = study.ask()                              # killed before set_user_attr("worker", ...)
    live = study.ask()
    live.set_user_attr("worker", worker_id())          # this process: alive
    assert fail_stale_trials(study, "postgresql://host/db") == 0    # a database: left to the heartbeat
    assert fail_stale_trials(study, url) == 1
    states = {t.number: t.state for t in study.trials}
    assert states == {orphan.number: TrialState.FAIL, live.number: TrialState.RUNNING}
