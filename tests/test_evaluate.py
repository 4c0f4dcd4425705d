"""The evaluator and the benchmark (issue 4): files and fields, worker-count
independence, bootstrap intervals, bad input, ``benchmark --quick``.

Controllers come from ``agents.make_agent``; specs with every parameter given
(``best-passive:3000``, ``balance:1.0``) do not need the tuned file, so these
tests do not depend on ``models/baselines/tuned.json``.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from terminal_entry.training import evaluate as E
from terminal_entry.training.stats import bootstrap_ci, paired_difference_ci

REF = "best-passive:3000"      # a reference that needs no tuned file
TUNED = Path(__file__).resolve().parents[1] / "models" / "baselines" / "tuned.json"


from conftest import cli, read_csv  # noqa: E402  (shared test helpers)


# --------------------------------------------------------------------------
# files and fields

def test_evaluate_writes_episode_csv_and_summary_json(tmp_path, capsys):
    out = tmp_path / "ev"
    rc, stdout, err = cli(capsys, "evaluate", "passive:5000", "--suite", "test", "--episodes", 20,
                          "--workers", 1, "--seed", 7, "--reference", REF, "--out", out)
    assert rc == 0, err
    header, rows = read_csv(out / "episodes.csv")
    entries = E.suite_entries("test", 20)
    for key in ["suite_index", "seed", *entries[0].keys(), "hanger", "carrier_mass", "return", "objective",
                "objective_energy", "objective_peak", "peak_contact_force", "peak_contact_force_trumpet",
                "peak_contact_force_rail", "energy_transferred", "residual_swing", "contact_time",
                "damper_work", "episode_length", "status"]:
        assert key in header, key
    assert len(rows) == 20
    col = {k: [r[header.index(k)] for r in rows] for k in header}
    assert [int(v) for v in col["suite_index"]] == list(range(20))
    assert [int(v) for v in col["seed"]] == [7 + i for i in range(20)]
    assert [float(v) for v in col["speed"]] == [e["speed"] for e in entries]
    ret = np.array(col["return"], float)
    # the return is the objective, and the objective is its two terms
    assert np.allclose(ret, np.array(col["objective"], float), rtol=0, atol=1e-9)
    assert np.allclose(ret, np.array(col["objective_energy"], float) + np.array(col["objective_peak"], float),
                       rtol=0, atol=1e-9)
    peak = np.array(col["peak_contact_force"], float)
    assert np.all(peak >= np.array(col["peak_contact_force_trumpet"], float) - 1e-9)
    assert np.all(np.array(col["episode_length"], int) > 10)

    s = json.loads((out / "summary.json").read_text())
    assert s["agent"] == "passive:5000" and s["suite"] == "test" and s["episodes"] == 20
    r = s["return"]
    assert r["ci_low"] <= r["mean"] <= r["ci_high"]
    assert r["mean"] == pytest.approx(ret.mean(), abs=1e-12)
    d = s["paired_difference"]
    assert d["reference"] == REF and d["ci_low"] <= d["mean"] <= d["ci_high"]
    ref_rows = E.read_episodes_csv(out / "reference" / f"{E.slug(REF)}_test.csv")
    assert d["mean"] == pytest.approx(ret.mean() - np.mean([x["return"] for x in ref_rows]), abs=1e-12)
    assert s["peak_contact_force"]["p95"] == pytest.approx(np.percentile(peak, 95))
    assert s["peak_contact_force"]["mean"] == pytest.approx(peak.mean())
    for k in ("energy_transferred", "residual_swing", "contact_time", "damper_work", "objective_energy"):
        assert math.isfinite(s[k]["mean"])
    assert s["reference_from_cache"] is False
    assert "passive:5000 on test (20 episodes)" in stdout

    # a second run reuses the cached reference and gives the same numbers
    rc, _, err = cli(capsys, "evaluate", "passive:5000", "--episodes", 20, "--workers", 1, "--seed", 7,
                     "--reference", REF, "--out", out)
    assert rc == 0, err
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["reference_from_cache"] is True
    assert s2["paired_difference"] == s["paired_difference"]


def test_default_out_dir_is_one_folder_per_agent_and_suite():
    assert E.default_out_dir("passive:5000", "test") == Path("runs/eval/passive-5000_test")
    assert E.default_out_dir("sb3:models/ppo/model.zip", "validation") == \
        Path("runs/eval/sb3-models-ppo-model_validation")
    assert E.default_out_dir("best-passive", "test") == Path("runs/eval/best-passive_test")


# --------------------------------------------------------------------------
# the numbers do not depend on the number of workers (or on the batches)

def test_one_and_two_workers_give_identical_numbers(tmp_path):
    pytest.importorskip("stable_baselines3")
    from eval_helpers import save_random_ppo, sb3_spec
    policy = sb3_spec(save_random_ppo(tmp_path / "ppo.zip"))
    entries = E.suite_entries("test", 40)               # three blocks of up to 16
    noisy = {"observation": "sensors", "sensor_noise": 0.05}
    with E.Evaluator(1, progress=False) as ev1:
        a = ev1.run("balance:1.0", entries, seed=3)
        a_noisy = ev1.run("passive:5000", entries, seed=3, env_kwargs=noisy)
        a_net = ev1.run(policy, entries, seed=3)
    with E.Evaluator(2, progress=False) as ev2:
        b = ev2.run("balance:1.0", entries, seed=3)
        b_noisy = ev2.run("passive:5000", entries, seed=3, env_kwargs=noisy)
        b_net = ev2.run(policy, entries, seed=3)
    assert a == b                                        # every field, exactly
    assert a_noisy == b_noisy                            # sensor noise: seeded per entry
    assert a_net == b_net                                # a policy network: same batches, one thread
    assert E.episodes_csv(a) == E.episodes_csv(b)
    assert [r["suite_index"] for r in a] == list(range(40))
    assert E.summarize(a) == E.summarize(b)


def test_batched_rows_equal_single_environment_episodes():
    entries = E.suite_entries("test", 20)
    with E.Evaluator(1, progress=False) as ev:
        rows = ev.run("force-limit:8000", entries, seed=0)
    env = E.make_env()
    ctrl = E.load_agent("force-limit:8000", env)
    for i in (0, 5, 19):
        single, _ = E.rollout_single(ctrl, env, i, entries[i], E.episode_seed(0, i))
        for k in ("return", "peak_contact_force", "energy_transferred", "episode_length", "residual_swing"):
            assert single[k] == pytest.approx(rows[i][k], rel=0, abs=1e-9), k


# --------------------------------------------------------------------------
# bootstrap intervals

def test_bootstrap_ci_contains_the_mean_and_is_reproducible():
    rng = np.random.default_rng(1)
    x = rng.normal(-1.0, 0.5, 60)
    y = x + rng.normal(0.1, 0.05, 60)
    m, lo, hi = bootstrap_ci(x)
    assert lo < m < hi and m == pytest.approx(x.mean())
    assert bootstrap_ci(x) == (m, lo, hi)                # seeded: the same interval every time
    d, dlo, dhi = paired_difference_ci(y, x)
    assert dlo < d < dhi and dlo > 0                      # the paired interval sees the shift
    assert paired_difference_ci(y, x) == (d, dlo, dhi)
    assert paired_difference_ci(x, x) == (0.0, 0.0, 0.0)
    rows = [{"return": v, **{k: v for k in E.SUMMARY_METRICS}, "status": "rail_end", "suite_index": i}
            for i, v in enumerate(x)]
    s = E.summarize(rows)
    assert s["return"]["ci_low"] <= s["return"]["mean"] <= s["return"]["ci_high"]
    assert E.summarize(rows) == s


# --------------------------------------------------------------------------
# bad input: exit status 2, one line, nothing written

def _corrupt_model(tmp_path):
    p = tmp_path / "corrupt" / "model.zip"
    p.parent.mkdir()
    p.write_bytes(b"this is not a zip archive\n" * 10)
    return p


def _mismatched_model(tmp_path):
    """A real SB3 model of another environment (Pendulum-v1: 3 observations)."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    model = PPO("MlpPolicy", "Pendulum-v1", n_steps=64, batch_size=32, seed=0, device="cpu")
    p = tmp_path / "pendulum" / "model.zip"
    p.parent.mkdir()
    model.save(p)
    return p


@pytest.mark.parametrize("case", ["unknown", "missing", "corrupt", "mismatch", "bad-coefficient",
                                  "bad-suite", "bad-episodes", "too-many-episodes", "bad-workers",
                                  "bad-seed", "bad-reference"])
def test_bad_input_exits_2_with_one_line(case, tmp_path, capsys):
    out = tmp_path / "out"
    agent, extra = "passive:5000", []
    if case == "unknown":
        agent = "no-such-controller"
    elif case == "missing":
        agent = f"sb3:{tmp_path / 'nowhere' / 'model.zip'}"
    elif case == "corrupt":
        agent = f"sb3:{_corrupt_model(tmp_path)}"
    elif case == "mismatch":
        agent = f"sb3:{_mismatched_model(tmp_path)}"
    elif case == "bad-coefficient":
        agent = "passive:-5"
    elif case == "bad-suite":
        extra = ["--suite", "nope"]
    elif case == "bad-episodes":
        extra = ["--episodes", "0"]
    elif case == "too-many-episodes":
        extra = ["--episodes", "100000"]
    elif case == "bad-workers":
        extra = ["--workers", "two"]
    elif case == "bad-seed":
        extra = ["--seed", "-1"]
    elif case == "bad-reference":
        extra = ["--reference", "no-such-reference"]
    # the options after the defaults: argparse keeps the last one
    rc, stdout, err = cli(capsys, "evaluate", agent, "--episodes", 4, "--workers", 1, "--reference", REF,
                          "--out", out, *extra)
    assert rc == 2, (case, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("terminal-entry evaluate: error:"), lines[0]
    assert "Traceback" not in err
    assert not out.exists()                              # refused before anything ran or was written


# --------------------------------------------------------------------------
# the benchmark, small

def test_benchmark_quick_writes_table_csv_and_plots(tmp_path, capsys):
    out = tmp_path / "bench"
    models = tmp_path / "models"
    (models / "broken").mkdir(parents=True)
    (models / "broken" / "model.zip").write_bytes(b"not a model")
    from terminal_entry.training.evaluate import slug
    stale = out / "episodes" / f"{slug(str(models / 'broken'))}.csv"     # an earlier run's, when it still loaded
    stale.parent.mkdir(parents=True)
    stale.write_text("suite_index,return\n0,0.0\n")
    rc, stdout, err = cli(capsys, "benchmark", "--quick", "--workers", 1, "--models", models, "--out", out,
                          "--skip", "skyhook")
    assert rc == 0, err
    md = (out / "benchmark.md").read_text()
    assert "| controller |" in md and "mean return [95 % CI]" in md and "headroom captured" in md
    header, rows = read_csv(out / "benchmark.csv")
    names = [r[0] for r in rows]
    status = {r[0]: r[header.index("status")] for r in rows}
    assert any(n == "passive:1125" for n in names)                  # the damper's minimum
    assert any(n == "passive:180000" for n in names)                # and maximum
    assert "oracle (quick)" in names and status["oracle (quick)"] == "ok"
    assert status["mpc (quick)"] == "ok" and status["scheduled-passive"] == "ok"
    assert status["shield:learned (quick)"] == "ok"           # the shipped policy keeps a memory: held in rollouts
    assert status["skyhook"] == "left out (--skip)" and "- skyhook: left out (--skip)" in md
    groups = (out / "groups.md").read_text()
    assert "| mpc (quick) |" in groups and "| scheduled-passive |" in groups
    assert (out / "groups.png").read_bytes()[:4] == b"\x89PNG"
    # a model that fails to load is reported, not skipped
    broken = [n for n in names if n.endswith("broken")]
    assert broken and status[broken[0]].startswith("failed to load")
    assert not stale.exists()                  # no earlier episodes left under a label that failed now
    # the shipped models are named as a spec names them (models/...), wherever the project lives
    from terminal_entry.agents import MODELS_DIR
    here = str(MODELS_DIR.resolve())
    assert here not in md and here not in (out / "benchmark.json").read_text()
    assert "| learned | " in md and "models/" in md.split("| learned | ")[1].split("|")[0]
    assert "broken" in md and "failed to load" in md
    if TUNED.is_file():
        assert status["best-passive"] == "ok"
        ref = rows[names.index("best-passive")]
        assert float(ref[header.index("diff_best_passive")]) == 0.0
        assert float(ref[header.index("headroom_share")]) == 0.0
        assert float(rows[names.index("oracle (quick)")][header.index("headroom_share")]) == pytest.approx(1.0)
    for png in ("return_ci.png", "peak_vs_energy.png", "breakdown.png", "passive_sweep.png",
                "time_histories.png"):
        data = (out / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, png
    js = json.loads((out / "benchmark.json").read_text())
    assert js["episodes"] == 8 and js["quick"] is True and js["skipped"] == ["skyhook"]
    assert list((out / "episodes").glob("*.csv"))


def test_shipped_models_are_found_from_any_folder(tmp_path, monkeypatch, capsys):
    """The benchmark's default and ``sb3:models/...`` resolve against the
    installed package's models/, not the current folder; a --models folder
    without models is refused."""
    from terminal_entry.training.benchmark import controller_list
    monkeypatch.chdir(tmp_path)
    learned = [c for c in controller_list(oracle=False) if c.group == "learned"]
    models = Path(__file__).resolve().parents[1] / "models"
    shipped = sorted(models.glob("*/*/model.zip"))
    plans = sorted(models.glob("plan_values*/*/*/plan_values.npz"))     # best/, and settings folders beside it
    assert len(learned) == len(shipped) + len(plans) and len(shipped) >= 18 and len(plans) >= 1
    assert {c.label.split("/")[1] for c in learned} == {p.parts[-3] for p in shipped} | {p.parts[-4] for p in plans} >= {
        "ppo", "ppo_cv", "sac", "td3", "ppo_env", "sac_env", "es_env", "es_edges"}
    assert all(c.label.startswith("models/") for c in learned)
    assert all(Path(c.spec[4:]).is_file() for c in learned if c.spec.startswith("sb3:"))
    assert [c.spec for c in learned if c.spec.startswith("plans:")] == [f"plans:{p.parent}" for p in plans]
    ppo0 = next(c for c in learned if c.label == "models/ppo/TerminalEntry-v0_0")
    assert E.shipped_model_spec("sb3:models/ppo/TerminalEntry-v0_0/model.zip") == f"sb3:{ppo0.spec[4:]}"
    assert E.shipped_model_spec("sb3:elsewhere/model.zip") == "sb3:elsewhere/model.zip"
    v01 = models / "plan_values" / "TerminalEntry-v0_1" / "best"        # a plans folder, with its settings kept
    assert E.shipped_model_spec("plans:models/plan_values/TerminalEntry-v0_1/best,search=8") == f"plans:{v01},search=8"
    assert E.shipped_model_spec("plans:models/plan_values/TerminalEntry-v0_1/best") == f"plans:{v01}"
    assert E.shipped_model_spec("plans:models/none,search=8") == "plans:models/none,search=8"
    rc, stdout, err = cli(capsys, "evaluate", "sb3:models/ppo/TerminalEntry-v0_0/model.zip", "--episodes", 2,
                          "--workers", 1, "--out", tmp_path / "ev")
    assert rc == 0, err
    rc, _, err = cli(capsys, "benchmark", "--models", tmp_path / "none", "--out", tmp_path / "b")
    assert rc == 2 and "--models" in err and len(err.strip().splitlines()) == 1
    rc, _, err = cli(capsys, "benchmark", "--quick", "--skip", "no-such-law", "--out", tmp_path / "b")
    assert rc == 2 and "--skip" in err and "'no-such-law'" in err and len(err.strip().splitlines()) == 1


def test_progress_lines_when_not_on_a_terminal(capsys):
    bar = E.progress_bar(10, "skyhook", None)      # pytest's stderr is not a terminal
    assert isinstance(bar, E.LineProgress)
    bar.every = 0.0
    bar.update(4)
    bar.update(6)
    bar.close()
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("skyhook: 4/10 episodes, ") and lines[-1].startswith("skyhook: 10/10 episodes, ")
    assert not isinstance(E.progress_bar(10, "x", False), E.LineProgress)


def test_benchmark_plot_styles_are_distinct_and_titles_have_units():
    """Every controller of the benchmark but the passive sweep's points has a
    (colour, marker) of its own in the plots; the time-history title names
    its quantities with units."""
    from terminal_entry.training import benchmark as B
    ctrls = B.controller_list(oracle=True)
    styles = B.controller_styles(ctrls)
    own = [(styles[c.label]["color"], styles[c.label]["marker"]) for c in ctrls
           if not (c.group == "passive" and c.spec.startswith("passive:"))]
    assert len(own) >= 17 and len(set(own)) == len(own)
    text = B.entry_text({"speed": 5.045, "vehicle.bodies.1.masses.0.mass": 499.9,
                         "vehicle.bodies.1.masses.0.inertia": 425.0, "swing.amplitude": 0.1718,
                         "swing.phase": 2.8919})
    assert text == "line speed 5.04 m/s, carrier mass 500 kg, swing amplitude 0.172 rad, swing phase 2.89 rad"
