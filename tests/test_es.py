"""Evolution strategies (issue 12; training/es.py): the replayed rows give
the evaluator's returns exactly, the exported PPO archive acts as the actor
the search optimized, the rank gradient points uphill, a tiny run writes a
policy the agent spec loads and is deterministic under a seed, bad config
keys are refused. Short entries (6.5 to 7 m/s) keep it fast."""
from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from terminal_entry.training import es as E  # noqa: E402
from terminal_entry.training.cli import main  # noqa: E402
from terminal_entry.training.evaluate import Evaluator, make_env  # noqa: E402
from terminal_entry.training.train import damper_action  # noqa: E402

ENTRIES = [{"speed": 7.0, "swing.amplitude": 0.2, "swing.phase": 1.0, "vehicle.bodies.1.masses.0.mass": 900},
           {"speed": 6.5, "swing.amplitude": 0.12, "swing.phase": 4.0, "vehicle.bodies.1.masses.0.mass": 500},
           {"speed": 6.8, "swing.amplitude": 0.05, "swing.phase": 2.5, "vehicle.bodies.1.masses.0.mass": 1200}]


def _config(tmp_path, **over):
    suite = tmp_path / "entries.yaml"
    suite.write_text(yaml.safe_dump(ENTRIES))
    cfg = {"generations": 2, "population": 2, "episodes": 2, "eval_every": 1, "net_arch": [4],
           "train_suite": str(suite), "validation_suite": str(suite), **over}
    path = tmp_path / "es.yml"
    path.write_text(yaml.safe_dump({"TerminalEntry-v0": cfg}))
    return path


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("es")
    out = tmp / "run"
    assert main(["es", "--config", str(_config(tmp)), "--out", str(out), "--seed", "3", "--quiet"]) == 0
    return out


def test_replayed_rows_give_the_evaluators_returns():
    """suite_rows + rollout_rows (the search's rollouts) against the project's
    evaluator on the same entries and constant command: the same returns
    and peaks, not merely close."""
    a = damper_action("best-passive")["action"]
    rows = E.suite_rows(ENTRIES)
    obs_dim = make_env().observation_space.shape[0]
    ret, peak, steps = E.rollout_rows(rows, lambda o: np.full(len(o), a), obs_dim)
    ref = Evaluator(1, progress=False).run("best-passive", ENTRIES)
    np.testing.assert_array_equal(ret, [r["return"] for r in ref])
    np.testing.assert_array_equal(peak, [r["peak_contact_force"] for r in ref])
    assert steps == sum(r["episode_length"] for r in ref)


def test_the_exported_archive_acts_as_the_actor(tmp_path):
    """Actor.to_sb3: the PPO archive's deterministic action is the actor's
    (float32 in torch against float64 here), saturation included."""
    from terminal_entry.agents import make_agent
    from terminal_entry.training.imitate import save_policy, statistics_of
    rng = np.random.default_rng(0)
    env = make_env()
    obs_dim = env.observation_space.shape[0]
    actor = E.Actor(obs_dim, [8, 4])
    theta = rng.normal(0, 1.0, actor.size)
    obs = rng.normal(0, 2, (64, obs_dim)).astype(np.float32)
    stats = statistics_of(rng.normal(0, 3, (500, obs_dim)))
    save_policy(tmp_path, actor.to_sb3(theta, "envelope", 0), stats)
    agent = make_agent(f"sb3:{tmp_path / 'model.zip'}", env)
    got = np.array([agent.predict(o)[0][0] for o in obs])
    want = actor.actions(theta, stats.normalize(obs))
    assert (np.abs(want) == 1.0).any() and (np.abs(want) < 1.0).any()
    np.testing.assert_allclose(got, want, atol=2e-5)


def test_the_rank_gradient_points_uphill():
    """On a smooth fitness the antithetic rank estimate has a clearly
    positive cosine with the true gradient, and ranks make it blind to the
    fitness's scale and offset."""
    rng = np.random.default_rng(1)
    d, P, sigma = 20, 64, 0.1
    theta, target = rng.normal(size=d), rng.normal(size=d)

    def f(x):
        return -((x - target) ** 2).sum(axis=-1)
    eps = rng.normal(size=(P, d))
    fit = f(np.concatenate([theta + sigma * eps, theta - sigma * eps]))
    g = E.gradient(fit, eps, sigma)
    true = -2 * (theta - target)
    assert g @ true / (np.linalg.norm(g) * np.linalg.norm(true)) > 0.5
    np.testing.assert_array_equal(g, E.gradient(1e6 * fit - 3.0, eps, sigma))


def test_tiny_run_writes_a_policy_the_agent_spec_loads(tiny_run):
    for f in ("config.yml", "args.json", "model.zip", "vecnormalize.json", "best/model.zip",
              "best/vecnormalize.json", "evaluations.csv", "theta.npz", "status.json"):
        assert (tiny_run / f).is_file(), f
    st = json.loads((tiny_run / "status.json").read_text())
    assert st["finished"] and st["generations_done"] == 2
    args = json.loads((tiny_run / "args.json").read_text())
    assert args["algo"] == "es" and args["seed"] == 3
    th = np.load(tiny_run / "theta.npz")
    assert th["theta"].shape[0] == 3 and list(th["generation"]) == [0, 1, 2]
    # generation 0 is best-passive exactly (head weights 0, bias its action)
    lines = (tiny_run / "evaluations.csv").read_text().splitlines()
    first = dict(zip(lines[0].split(","), lines[1].split(",")))
    assert float(first["mean_return"]) == pytest.approx(st["reference"]["mean_return"], abs=1e-12)
    # the exported best, run by the evaluator, scores what the search recorded for it
    rows = Evaluator(1, progress=False).run(f"sb3:{tiny_run / 'best' / 'model.zip'}", ENTRIES)
    assert np.mean([r["return"] for r in rows]) == pytest.approx(st["best_validation_mean_return"], abs=1e-4)


def test_a_run_is_deterministic_under_its_seed(tiny_run, tmp_path):
    out = tmp_path / "again"
    assert main(["es", "--config", str(tiny_run.parent / "es.yml"), "--out", str(out), "--seed", "3",
                 "--quiet"]) == 0
    np.testing.assert_array_equal(np.load(out / "theta.npz")["theta"], np.load(tiny_run / "theta.npz")["theta"])


@pytest.mark.parametrize("key,value,words", [
    ("generatons", 2, "config.generatons: unknown setting"),
    ("population", 1, "config.population: expected at least 2 pairs"),
    ("sigma", 0, "config.sigma: expected a value from"),
    ("net_arch", [4, "x"], "config.net_arch:"),
    ("init_action", "skyhook", "config.init_action: expected best-passive or passive:COEFFICIENT"),
    ("train_suite", "envelope/test", "config.train_suite: envelope/test is held out"),
    ("validation_suite", "test", "config.validation_suite: test is held out"),
    ("train_suite", "no_such_file.yaml", "config.train_suite:"),
])
def test_bad_config_keys_are_refused(tmp_path, capsys, key, value, words):
    out = tmp_path / "run"
    rc = main(["es", "--config", str(_config(tmp_path, **{key: value})), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and words in err, err
    assert not out.exists()


def test_an_existing_run_is_not_overwritten(tiny_run, capsys):
    rc = main(["es", "--config", str(tiny_run.parent / "es.yml"), "--out", str(tiny_run), "--quiet"])
    assert rc == 2 and "--out" in capsys.readouterr().err


def test_retrain_reproduces_an_exported_es_model(tiny_run, tmp_path):
    """benchmark --retrain's path (training.train.retrain_model) runs an es
    model folder's own loop again: the same weights at every evaluation."""
    from terminal_entry.training.train import export_model, retrain_model
    dest = export_model(tiny_run, tmp_path / "models" / "es" / "TerminalEntry-v0_3", "best")
    again = retrain_model(dest, tmp_path / "again")
    np.testing.assert_array_equal(np.load(again / "theta.npz")["theta"], np.load(tiny_run / "theta.npz")["theta"])
    assert (again / "best" / "model.zip").is_file()


def test_edge_entries_lie_on_the_envelopes_faces():
    """edge_entries: a fixed pool; with probability 1 every entry sits at a
    corner (speed 1 or 7 m/s, the empty or the full carrier, no swing or the
    0.25 rad top); with 0 they are plain draws; phases always on the
    training class of the phase grid (disjoint from validation, test and
    the grid's half-step phases)."""
    from terminal_entry.envs.scenarios import PHASE_STEP, distribution, suite
    corners = E.edge_entries("envelope", 40, 1.0)
    assert corners == E.edge_entries("envelope", 40, 1.0)
    key = "vehicle.bodies.1.masses.0.mass"
    lo, hi = distribution("envelope").carrier_range(400.0)
    assert {e["speed"] for e in corners} == {1.0, 7.0}
    assert {e["swing.amplitude"] for e in corners} == {0.0, 0.25}
    assert {e[key] for e in corners} == {lo, hi}
    plain = E.edge_entries("envelope", 20, 0.0)
    assert sum(e["speed"] in (1.0, 7.0) for e in plain) < 3
    grid = {tuple(sorted(e.items())) for e in suite("envelope")}
    for e in corners + plain:
        k = e["swing.phase"] / PHASE_STEP
        assert abs(k - round(k)) < 1e-6 and round(k) % 4 == 0
        assert tuple(sorted(e.items())) not in grid
    chosen = E.edge_entries("envelope", 40, 1.0, split="validation")      # corners for choosing
    assert [{k: v for k, v in e.items() if k != "swing.phase"} for e in chosen] == \
        [{k: v for k, v in e.items() if k != "swing.phase"} for e in corners]
    assert all(round(e["swing.phase"] / PHASE_STEP) % 4 == 2 for e in chosen)


def test_distribution_at_is_samples_map_of_its_uniforms():
    from terminal_entry.envs.scenarios import distribution
    d = distribution("envelope")
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    for _ in range(5):
        assert d.at(b.random(d.ndims).tolist()) == d.sample(a)
    with pytest.raises(ValueError):
        d.at([0.5] * (d.ndims - 1))


def test_a_run_goes_on_from_a_model(tiny_run, tmp_path):
    """--init-from: generation 0 is the model it starts from (its actor and
    its statistics, kept), and args.json records where it started."""
    out = tmp_path / "stage2"
    src = tiny_run / "best" / "model.zip"
    assert main(["es", "--config", str(tiny_run.parent / "es.yml"), "--out", str(out), "--seed", "4",
                 "--generations", "1", "--init-from", str(src), "--quiet"]) == 0
    assert (out / "vecnormalize.json").read_text() == (tiny_run / "best" / "vecnormalize.json").read_text()
    first = (out / "evaluations.csv").read_text().splitlines()
    first = dict(zip(first[0].split(","), first[1].split(",")))
    st = json.loads((tiny_run / "status.json").read_text())
    assert float(first["mean_return"]) == pytest.approx(st["best_validation_mean_return"], abs=1e-4)
    assert json.loads((out / "args.json").read_text())["init_from"] == str(src.resolve())


@pytest.mark.parametrize("over,words", [
    ({"edge_probability": 1.5}, "config.edge_probability: expected a value from"),
    ({"edge_episodes": -1}, "config.edge_episodes:"),
    ({"init_from": "no_such_model.zip"}, "config.init_from: 'no_such_model.zip': no such model file"),
    ({"net_arch": [5]}, "config.init_from:"),
])
def test_bad_stage_keys_are_refused(tiny_run, tmp_path, capsys, over, words):
    """A bad edge or init_from key, or a model whose network is not the
    config's, is refused in one line naming the key, before anything runs."""
    cfg = {**yaml.safe_load((tiny_run.parent / "es.yml").read_text())["TerminalEntry-v0"],
           "init_from": str(tiny_run / "best" / "model.zip"), **over}
    path = tmp_path / "es.yml"
    path.write_text(yaml.safe_dump({"TerminalEntry-v0": cfg}))
    out = tmp_path / "run"
    rc = main(["es", "--config", str(path), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and words in err, err
    assert not out.exists()


def _rows(run):
    return [dict(zip(*(line.split(",") for line in (lines[0], row))))
            for lines in [(run / "evaluations.csv").read_text().splitlines()] for row in lines[1:]]


@pytest.mark.parametrize("killed", [False, True])
def test_resume_goes_on_as_a_run_planned_that_long(tiny_run, tmp_path, killed):
    """--resume: a 1-generation run gone on to 2 (or a 2-generation run cut
    after its first evaluation, resumed with no options) takes the same
    generations as the 2-generation run: the same centres, rows, best and
    last policy, bit for bit."""
    import shutil
    out = tmp_path / "stage"
    assert main(["es", "--config", str(tiny_run.parent / "es.yml"), "--out", str(out), "--seed", "3",
                 "--generations", "1", "--quiet"]) == 0
    more = ["--generations", "2"]
    if killed:    # what a kill after generation 1's evaluation leaves: the planned total, no last policy
        doc = yaml.safe_load((out / "config.yml").read_text())
        doc["TerminalEntry-v0"]["generations"] = 2
        (out / "config.yml").write_text(yaml.safe_dump(doc))
        for f in ("model.zip", "vecnormalize.json"):
            (out / f).unlink()
        more = []
    assert main(["es", "--resume", str(out), *more, "--quiet"]) == 0
    a, b = np.load(out / "theta.npz"), np.load(tiny_run / "theta.npz")
    np.testing.assert_array_equal(a["theta"], b["theta"])
    np.testing.assert_array_equal(a["generation"], b["generation"])
    assert _rows(out) == _rows(tiny_run)
    st, st0 = (json.loads((r / "status.json").read_text()) for r in (out, tiny_run))
    assert st["resumed"] and st["finished"] and st["generations_done"] == 2
    for k in ("best_generation", "best_validation_mean_return", "entry_steps", "reference"):
        assert st[k] == st0[k], k
    from terminal_entry.training.train import init_model_files
    for f in ("model.zip", "best/model.zip"):
        (pa, sa), (pb, sb) = (init_model_files(r / f, True) for r in (out, tiny_run))
        for x, y in zip(pa.policy.parameters(), pb.policy.parameters()):
            np.testing.assert_array_equal(x.detach().numpy(), y.detach().numpy())
    assert json.loads((out / "args.json").read_text())["total_timesteps"] == \
        json.loads((tiny_run / "args.json").read_text())["total_timesteps"]
    shutil.rmtree(out)


@pytest.mark.parametrize("extra,words", [
    (["--generations", "2"], "--generations: the run has done 2 generations; give a larger total"),
    (["--generations", "3", "--seed", "4"], "--seed: cannot change with --resume"),
    (["--generations", "3", "--config", "configs/es.yml"], "--config: cannot change with --resume"),
    (["--generations", "3", "--init-from", "x.zip"], "--init-from: cannot change with --resume"),
])
def test_resume_refuses_what_would_change_the_run(tiny_run, capsys, extra, words):
    before = {p: p.stat().st_mtime_ns for p in tiny_run.rglob("*")}
    rc = main(["es", "--resume", str(tiny_run), *extra, "--quiet"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and words in err, err
    assert {p: p.stat().st_mtime_ns for p in tiny_run.rglob("*")} == before


def test_resume_refuses_a_folder_without_a_checkpoint(tmp_path, capsys):
    assert main(["es", "--resume", str(tmp_path), "--generations", "3"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--resume:" in err and "not an ES run folder" in err, err
