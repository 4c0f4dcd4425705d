"""Learned plan values (issue 12; training/plan_values.py, agents/plan_values.py):
a label is every plan's own rollout from the true row, the policy's
selection rule, its model folder and spec, a tiny run end to end whose
validation score is the evaluator's, the fit's determinism, bad input
refused. Fast entries (6.5 to 7 m/s, about 70 control steps) keep it short."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from terminal_entry.agents import make_agent
from terminal_entry.agents.plan_values import PlanValues, load_plan_values, save_plan_values, split_ensemble
from terminal_entry.envs import core as C
from terminal_entry.training import es
from terminal_entry.training import plan_values as P
from terminal_entry.training.cli import main
from terminal_entry.training.evaluate import make_env
from terminal_entry.envs.physics.params import ScenarioError

def _carried(mass, speed=6.5):
    """An entry of the suites' model class (the carrier's inertia scales with its mass)."""
    return {"speed": speed, "swing.amplitude": 0.2, "swing.phase": 1.0, "vehicle.bodies.1.masses.0.mass": mass,
            "vehicle.bodies.1.masses.0.inertia": 0.85 * mass}


ENTRIES = [{"speed": 7.0, "swing.amplitude": 0.2, "swing.phase": 1.0, "vehicle.bodies.1.masses.0.mass": 900},
           {"speed": 6.5, "swing.amplitude": 0.12, "swing.phase": 4.0, "vehicle.bodies.1.masses.0.mass": 500}]


@pytest.fixture(scope="module")
def labeller():
    return P.Labeller()


def _row_in_window(lab, entry, extra=3):
    """The entry's row after best-passive's steps up to ``extra`` steps into the window, and that step."""
    row = es.suite_rows([entry])[0]
    k, seen = 0, 0
    while True:
        obs = row[C.O_OBS:C.O_OBS + 16].astype(np.float32)
        if lab.in_window(obs, 10):
            if seen == extra:
                return row, k
            seen += 1
        assert C.row_step(row, lab.passive_action) == C.CODE_RUNNING
        k += 1


def _play(row, actions):
    """(return of the rest of the episode, episode peak contact force) playing ``actions`` from ``row``."""
    row = row.copy()
    ret, j = 0.0, 0
    while True:
        code = C.row_step(row, float(actions[min(j, len(actions) - 1)]))
        ret += row[C.O_TERMS + C.T_REWARD]
        j += 1
        if code != C.CODE_RUNNING:
            return ret, row[C.O_CTL + C.K_PEAK]


def test_a_label_is_each_plans_own_rollout_from_the_true_row(labeller):
    """gain_b and rise_b equal separate rollouts of plan b and of holding
    best-passive from the same row: the true carrier, not a model of it; the
    reference peak is best-passive's own."""
    row, k = _row_in_window(labeller, ENTRIES[0])
    A, gain, rise, peak = labeller.label(row, k, labeller.steps_of(row))
    jp = labeller.jp
    assert gain[jp] == 0.0 and rise[jp] == 0.0 and len(A) == len(labeller.first_action)
    r_p, pk_p = _play(row, A[jp])
    assert peak == pytest.approx(pk_p, abs=1e-6) and peak > 0.0
    picks = [0, len(A) - 1, int(np.argmax(gain)), int(np.argmin(gain)), 20]
    for b in picks:
        r_b, pk_b = _play(row, A[b])
        assert gain[b] == pytest.approx(r_b - r_p, abs=1e-9)
        assert rise[b] == pytest.approx(pk_b - pk_p, abs=1e-6)
    assert gain.max() > 0.0 > gain.min()           # the choice matters on this entry


def test_the_expert_takes_the_best_gain_that_keeps_the_peak():
    gain = np.array([0.0, 0.05, 0.03, -0.01])
    rise = np.array([0.0, 200.0, -10.0, -50.0])
    assert P.expert_choice(gain, rise, 0) == 2
    assert P.expert_choice(np.array([0.0, -0.1]), np.array([0.0, -5.0]), 0) == 0


def _meta(**over):
    """A model folder's plan_values.json for the hand-built networks below (targets scaled by 10)."""
    return {"activation": "relu", "scale": 10.0, "lead": 10, "passive_plan": 0, "passive_action": 0.5,
            "min_gain": 0.0, "peak_margin": 0.0, "f_ref": C.DEFAULT_F_REF, **over}


def _folder(tmp_path, gains, rises, first, jp=0, **meta):
    """A model folder whose network outputs the given gains and rises whatever the observation."""
    nb = len(gains)
    w = np.zeros((16, 2 * nb))
    b = 10.0 * np.concatenate([gains, np.asarray(rises) / C.DEFAULT_F_REF])
    return save_plan_values(tmp_path / "pv", [(w, b)], np.zeros(16), np.ones(16), first,
                            _meta(passive_plan=jp, **meta))


def test_the_policy_plays_the_first_command_of_the_best_plan_that_keeps_the_peak(tmp_path):
    folder = _folder(tmp_path, [0.0, 0.05, 0.03, 0.01], [0.0, 500.0, -20.0, 0.0], [0.5, 1.0, -1.0, 0.2])
    env = make_env()
    pol = make_agent(f"plans:{folder}", env)
    mpc = make_agent("mpc", env)
    obs, _ = env.reset(seed=0, options=ENTRIES[0])
    inside = []
    while True:                                # the window is mpc's, step for step
        q = pol.view(obs.reshape(1, -1))
        inside.append(bool(pol.in_window(q)[0]))
        assert inside[-1] == mpc.replans_at(q, 0)
        if not inside[-1]:
            assert pol.predict(obs)[0][0] == np.float32(0.5)          # best-passive's command
        obs, _, term, _, _ = env.step(np.array([0.5], np.float32))
        if term:
            break
    assert any(inside) and not all(inside)
    obs, _ = env.reset(seed=0, options=ENTRIES[0])
    while not pol.in_window(pol.view(obs.reshape(1, -1)))[0]:
        obs, *_ = env.step(np.array([0.5], np.float32))
    assert pol.predict(obs)[0][0] == np.float32(-1.0)          # plan 2: plan 1 raises the peak
    assert make_agent(f"plans:{folder},peak_margin=600", env).predict(obs)[0][0] == np.float32(1.0)
    assert make_agent(f"plans:{folder},min_gain=0.04", env).predict(obs)[0][0] == np.float32(0.5)


def test_the_load_evidence_is_zero_before_contact_and_picks_the_carried_load_after():
    """MPC.load_evidence: what a load-input policy reads. Before the
    sheave's first contact nothing is known (all 0); from it on, for a
    carrier of the model class, the grid load carried reads 1, the others
    far less, and the estimate is trusted."""
    env = make_env()
    est = make_agent("mpc:mass=auto", env)
    from terminal_entry.agents.mpc import step_count
    assert est.mass_grid == (400.0, 600.0, 800.0, 1000.0, 1200.0)
    for mass, nearest in ((400, 0), (800, 2), (1200, 4)):
        obs, _ = env.reset(seed=0, options=_carried(mass))
        st, contact, k = est.initial_state(1), False, 0
        while True:
            q = est.view(obs)
            step_count(est, st, 0, q.position[0])
            est.estimate(q, 0, st)
            ev = est.load_evidence(st, 0)
            contact = contact or q.contact_force[0] > 0.0        # this step's contact is evidence already
            if not contact:
                assert not ev.any()
            est.remember(q, 0, st, k, 0.5)
            obs, _, term, _, _ = env.step(np.array([0.5], np.float32))
            k += 1
            if term:
                break
        assert contact and ev.shape == (6,) and ev[nearest] == 1.0 and ev[5] == 1.0
        assert np.delete(ev[:5], nearest).max() < 0.01


def _load_folder(tmp_path, heavy_gain=0.05):
    """A load-input model (16 + 6 inputs) whose plan 1 is predicted to gain
    ``heavy_gain`` * (evidence for the 1200 kg load - 0.9), plan 2 nothing."""
    from terminal_entry.agents.mpc import LOAD_FEATURES
    d = 16 + LOAD_FEATURES
    w = np.zeros((d, 6))
    w[16 + 4, 1] = 10.0 * heavy_gain
    b = np.zeros(6)
    b[1] = -10.0 * heavy_gain * 0.9
    return save_plan_values(tmp_path / "pv_load", [(w, b)], np.zeros(d), np.ones(d) - 1e-8, [0.5, 1.0, -1.0],
                            _meta(load_inputs=True))


def _play_memory(pol, env, entry):
    """(actions, observations, in-window flags, trusted-estimate flags, final
    memory) of a policy with memory playing ``entry`` to its end."""
    obs, _ = env.reset(seed=0, options=entry)
    st, out = None, {"a": [], "obs": [], "window": [], "trusted": []}
    while True:
        a, st = pol.predict(obs, state=st)
        for k, v in (("a", float(a[0])), ("obs", obs), ("window", bool(pol.in_window(pol.view(obs.reshape(1, -1)))[0])),
                     ("trusted", pol.estimator.trusted(st, 0))):
            out[k].append(v)
        obs, _, term, _, _ = env.step(a)
        if term:
            return tuple(np.array(out[k]) for k in ("a", "obs", "window", "trusted")) + (st,)


def test_a_load_input_policy_acts_on_the_estimate_with_one_memory_row_per_entry(tmp_path):
    """With load_inputs the policy keeps mpc's estimate per environment row:
    the heavy carrier's evidence switches it to plan 1 after the first
    contact, the light one's does not; a batch of two entries plays as each
    alone; episode_start starts a row afresh."""
    folder = _load_folder(tmp_path)
    heavy = _carried(1200)
    env = make_env()
    pol = make_agent(f"plans:{folder}", env)
    assert pol.state_size > 0
    a_heavy, obs_heavy, _, _, st = _play_memory(pol, env, heavy)
    a_light, obs_light, *_ = _play_memory(pol, env, _carried(400))
    assert (a_heavy == 1.0).any() and not (a_light == 1.0).any()
    assert set(np.unique(a_light)) == {0.5}
    n = min(len(obs_heavy), len(obs_light))
    st2, got = None, []
    for k in range(n):
        a, st2 = pol.predict(np.stack([obs_heavy[k], obs_light[k]]), state=st2)
        got.append(a[:, 0])
    got = np.array(got)
    assert np.array_equal(got[:, 0], a_heavy[:n]) and np.array_equal(got[:, 1], a_light[:n])
    restarted = pol.predict(obs_heavy[-1], state=st, episode_start=np.array([True]))
    fresh = pol.predict(obs_heavy[-1])
    assert np.array_equal(restarted[1], fresh[1]) and not np.array_equal(st, fresh[1])
    _shielded_acts(folder, env, obs_heavy)


def _mass_folder(tmp_path):
    """A mass-input model (16 + 1 inputs, the mass normalized to (m - 800) / 400):
    plan 1 gains 0.02 whatever the load, plan 2 0.05 + 0.1 (m - 800) / 400
    (more at 800 kg, a loss below 600 kg)."""
    w, b = np.zeros((17, 6)), np.zeros(6)
    b[1], b[2], w[16, 2] = 10.0 * 0.02, 10.0 * 0.05, 10.0 * 0.1
    mean, var = np.zeros(17), np.ones(17) - 1e-8
    mean[16], var[16] = 800.0, 400.0 ** 2 - 1e-8
    return save_plan_values(tmp_path / "pv_mass", [(w, b)], mean, var, [0.5, 1.0, -1.0], _meta(mass_input=True))


def test_a_mass_input_policy_rates_under_the_estimate_and_checks_every_load(tmp_path):
    """mass_input: before the load estimate is trusted the policy rates a
    plan at the middle load and keeps it only if no load of the range's
    ends is predicted to lose (plan 2 loses at 400 kg: plan 1); once the
    heavy carrier's estimate is trusted it rates and checks under 1200 and
    1000 kg (plan 2); the light carrier's estimate keeps plan 2 out."""
    folder = _mass_folder(tmp_path)
    env = make_env()
    pol = make_agent(f"plans:{folder}", env)
    assert pol.state_size > 0
    a, _, window, trusted, _ = _play_memory(pol, env, _carried(1200))
    a, trusted = a[window], trusted[window]
    assert (~trusted).any() and trusted.any()
    assert set(a[~trusted]) == {1.0} and set(a[trusted]) == {-1.0}
    a, _, window, trusted, _ = _play_memory(pol, env, _carried(400))
    assert trusted[window].any() and set(a[window]) == {1.0}
    st = pol.initial_state(1)
    obs, _ = env.reset(seed=0, options=_carried(1200))
    assert pol.loads_of(pol.view(obs.reshape(1, -1)), 0, st) == (800.0, 400.0, 1200.0)
    _shielded_acts(folder, env, [obs])


def _shielded_acts(folder, env, observations):
    """The load check wraps a policy with memory: its memory rides after the
    shield's columns (agents/shield.py) and the wrapped policy acts through it."""
    from terminal_entry.agents.shield import S_IN
    sh = make_agent(f"shield:plans:{folder}", env)
    assert sh.state_size == S_IN + sh.inner.state_size > S_IN
    st = None
    for obs in observations:
        a, st = sh.predict(obs, state=st)
        assert a.shape == (1,) and np.isfinite(a).all() and st.shape == (1, sh.state_size)


@pytest.mark.parametrize("spec, words", [
    ("plans:", "give the model folder"),
    ("plans:{f},gain=1", "expected min_gain, peak_margin, kappa, kappa_rise, search, coarse, threads, prune, etd, budget or "
                         "delay=VALUE"),
    ("plans:{f},search=2,etd=2", "etd=.2. is not valid"),
    ("plans:{f},prune=0", "give search=K too"),
    ("plans:{f},search=2,prune=2", "prune='2' is not valid"),
    ("plans:{f},threads=2", "give search=K too"),
    ("plans:{f},search=2,threads=0", "threads=.0. is not valid"),
    ("plans:{f},coarse=2", "give search=K too"),
    ("plans:{f},search=2,coarse=3", "coarse='3' is not valid"),
    ("plans:{f},search=-1", "search='-1' is not valid"),
    ("plans:{f},search=2.5", "search='2.5' is not valid"),
    ("plans:{f},min_gain=x", "min_gain='x' is not a finite number"),
    ("plans:{f},kappa=-1", "kappa='-1' is not valid"),
    ("plans:{f},kappa=1", "kappa=1 needs an ensemble with its members' output biases; .* a single network"),
    ("plans:{f},kappa_rise=-0.5", "kappa_rise='-0.5' is not valid"),
    ("plans:{f},kappa_rise=0.5", "kappa_rise=0.5 needs an ensemble with its members' output biases"),
    ("plans:{f}/nothing", "holds no plan_values.npz"),
])
def test_bad_plans_specs_are_refused(tmp_path, spec, words):
    folder = _folder(tmp_path, [0.0, 0.1], [0.0, 0.0], [0.5, 1.0])
    with pytest.raises((ValueError, FileNotFoundError), match=words):
        make_agent(spec.format(f=folder), make_env())


def test_a_folder_whose_layers_do_not_fit_is_refused(tmp_path):
    folder = _folder(tmp_path, [0.0, 0.1], [0.0, 0.0], [0.5, 1.0, -1.0])       # 3 plans, 2 x 2 outputs
    with pytest.raises(ValueError, match="do not map 16 observations to 2 x 3 plan values"):
        load_plan_values(folder)


def _config(tmp_path, entries=ENTRIES, **over):
    suite = tmp_path / "entries.yaml"
    suite.write_text(yaml.safe_dump(entries))
    cfg = {"iterations": 2, "episodes": 2, "train_suite": str(suite), "validation_suite": str(suite),
           "validation_episodes": 2, "epochs": 20, "label_every": 6, "net_arch": [32], "batch_size": 16, **over}
    path = tmp_path / "plan_values.yml"
    path.write_text(yaml.safe_dump({"TerminalEntry-v0": cfg}))
    return path


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("plan_values")
    out = tmp / "run"
    assert main(["plan-values", "--config", str(_config(tmp)), "--out", str(out), "--seed", "3", "--quiet"]) == 0
    return out


def test_tiny_run_writes_a_policy_whose_validation_score_is_the_evaluators(tiny_run):
    for f in ("config.yml", "args.json", "iter_0/plan_values.npz", "iter_1/plan_values.json", "best/plan_values.npz",
              "iterations.csv", "iterations.json", "dataset.npz", "status.json"):
        assert (tiny_run / f).is_file(), f
    rows = json.loads((tiny_run / "iterations.json").read_text())
    assert [r["iteration"] for r in rows] == [0, 1] and rows[1]["samples"] > rows[0]["samples"]
    data = np.load(tiny_run / "dataset.npz")
    assert set(np.unique(data["entry"])) == {0, 1} and set(np.unique(data["iteration"])) == {0, 1}
    assert data["gain"].shape == data["rise"].shape == (len(data["obs"]), 79)
    st = json.loads((tiny_run / "status.json").read_text())
    from terminal_entry.training.evaluate import evaluate
    # each entry's first sample of the expert's roll-in is still on best-passive's
    # trajectory: its reference peak is best-passive's episode peak on that entry
    passive = evaluate("best-passive", str(tiny_run.parent / "entries.yaml"), compare=False)["rows"]
    for e in (0, 1):
        first = np.flatnonzero((data["entry"] == e) & (data["iteration"] == 0))[0]
        assert data["peak_passive"][first] == pytest.approx(passive[e]["peak_contact_force"], rel=1e-9)
    assert np.isfinite(data["peak_passive"]).all() and data["peak_passive"].shape == (len(data["obs"]),)
    for it in (0, 1):
        res = evaluate(f"plans:{tiny_run / f'iter_{it}'}", str(tiny_run.parent / "entries.yaml"), compare=False)
        got = np.mean([r["return"] for r in res["rows"]])
        assert got == pytest.approx(rows[it]["val_mean_return"], abs=1e-12)
    assert rows[st["best_iteration"]]["val_mean_return"] == st["best"]["val_mean_return"]


@pytest.mark.parametrize("depth", [1, 2, 3])
def test_an_ensemble_merges_into_one_network_whose_output_is_the_members_mean(depth):
    rng = np.random.default_rng(depth)
    sizes = [16] + [8] * (depth - 1) + [6]
    members = [[(rng.normal(size=(i, o)), rng.normal(size=o)) for i, o in zip(sizes[:-1], sizes[1:])]
               for _ in range(3)]
    x = rng.normal(size=(5, 16))
    merged = P.merge_ensemble(members)
    assert len(merged) == depth
    assert np.allclose(_forward(merged, x), np.mean([_forward(m, x) for m in members], axis=0), atol=1e-12)
    assert P.merge_ensemble(members[:1]) is members[0]
    assert (split_ensemble(merged, 3) is None) == (depth == 1)


@pytest.mark.parametrize("depth", [2, 3])
def test_the_policy_evaluates_an_ensembles_members_apart_with_the_merged_output(depth, tmp_path):
    rng = np.random.default_rng(depth)
    sizes = [16] + [8] * (depth - 1) + [6]             # 6 outputs: gain and rise of 3 plans
    members = [[(rng.normal(size=(i, o)), rng.normal(size=o)) for i, o in zip(sizes[:-1], sizes[1:])]
               for _ in range(3)]
    save_plan_values(tmp_path, P.merge_ensemble(members), np.zeros(16), np.ones(16), np.zeros(3),
                     _meta(scale=1.0, f_ref=1.0, ensemble=3))
    pol = PlanValues(tmp_path)
    assert pol.members is not None and len(pol.members) == depth
    x = rng.normal(size=(5, 16))
    gain, rise = pol.values(x)
    pol.members = None                                 # the stored dense layers
    dense = pol.values(x)
    assert np.allclose(gain, dense[0], atol=1e-12) and np.allclose(rise, dense[1], atol=1e-12)
    want = np.mean([_forward(m, x / np.sqrt(1 + 1e-8)) for m in members], axis=0)
    assert np.allclose(gain[:, 1:], want[:, 1:3], atol=1e-12)
    # a hidden layer that is not block-diagonal is no merged ensemble: used as stored
    assert depth == 2 or split_ensemble([(w + 0.1, b) for w, b in P.merge_ensemble(members)], 3) is None


def _ensemble_folder(tmp_path, rng, biased: bool = True):
    """A merged ensemble of 3 random ReLU members (3 plans, the passive one 0)
    with its member biases, and the members."""
    sizes = [16, 8, 6]
    members = [[(rng.normal(size=(i, o)), rng.normal(size=o)) for i, o in zip(sizes[:-1], sizes[1:])]
               for _ in range(3)]
    save_plan_values(tmp_path, P.merge_ensemble(members), np.zeros(16), np.ones(16) - 1e-8, np.array([0.9, 1.0, -1.0]),
                     _meta(scale=1.0, f_ref=1.0, ensemble=3), P.member_bias(members) if biased else None)
    return tmp_path, members


def test_merged_folders_act_as_the_mean_of_all_their_members_across_normalizations(tmp_path):
    """A snapshot ensemble (benchmarks/merge_plan_values.py): the members of
    a 3-member and a 2-member folder, normalized differently, in one folder
    whose values are the mean over the 5 members and whose kappa sees all 5."""
    import subprocess
    import sys
    rng = np.random.default_rng(7)
    sizes, folders, members = [16, 8, 6], [], []
    for j, (k, mean, var) in enumerate(((3, np.zeros(16), np.ones(16)), (2, rng.normal(size=16), 1 + rng.random(16)))):
        ms = [[(rng.normal(size=(i, o)), rng.normal(size=o)) for i, o in zip(sizes[:-1], sizes[1:])] for _ in range(k)]
        folders.append(save_plan_values(tmp_path / f"f{j}", P.merge_ensemble(ms), mean, var, np.array([0.9, 1.0, -1.0]),
                                        _meta(scale=1.0, f_ref=1.0, ensemble=k, member_bias=P.EXACT_BIAS),
                                        P.member_bias(ms)))
        members.append((ms, mean, var))
    out = tmp_path / "merged"
    done = subprocess.run([sys.executable, str(Path(__file__).parents[1] / "benchmarks" / "merge_plan_values.py"),
                           str(out), *map(str, folders)], capture_output=True, text=True)
    assert done.returncode == 0 and "5 members of 2 folders" in done.stdout, done.stderr
    x = rng.normal(size=(7, 16))
    want = np.mean([_forward(m, (x - mean) / np.sqrt(var + 1e-8)) for ms, mean, var in members for m in ms], axis=0)
    pol = PlanValues(out)
    gain, rise = pol.values(x)
    assert np.allclose(gain[:, 1:], want[:, 1:3], atol=1e-10) and np.allclose(rise[:, 1:], want[:, 4:6], atol=1e-10)
    spread = PlanValues(out, kappa=1.0).values(x)[0]
    every = np.array([_forward(m, (x - mean) / np.sqrt(var + 1e-8)) for ms, mean, var in members for m in ms])
    assert np.allclose(spread[:, 1:], (every.mean(0) - every.std(0))[:, 1:3], atol=1e-10)
    save_plan_values(tmp_path / "other", *P.folder_members(folders[1])[0][0:1], np.zeros(16), np.ones(16),
                     np.array([0.9, 1.0, 0.0]), _meta(scale=1.0, f_ref=1.0))
    with pytest.raises(ValueError, match="another plan set or input"):
        P.merge_folders([folders[0], tmp_path / "other"], tmp_path / "bad")


def test_kappa_rates_each_plan_by_the_members_spread_and_kappa_0_is_their_mean(tmp_path):
    """The members' outputs are recovered exactly from the merged folder and
    its member biases; ``kappa`` lowers each gain and raises each rise by kappa
    of their standard deviations; at 0 it is the merged network, bit for bit."""
    rng = np.random.default_rng(7)
    folder, members = _ensemble_folder(tmp_path, rng)
    x = rng.normal(size=(9, 16))
    each = np.stack([_forward(m, x) for m in members])                 # (3, 9, 6)
    pol = PlanValues(folder)
    assert np.allclose(pol.member_values(x), each, atol=1e-12)
    assert all(np.array_equal(a, b) for a, b in zip(pol.values(x), PlanValues(folder, kappa=0.0).values(x)))
    gain, rise = PlanValues(folder, kappa=1.5).values(x)
    want_g = each[..., :3].mean(0) - 1.5 * each[..., :3].std(0)
    want_r = each[..., 3:].mean(0) + 1.5 * each[..., 3:].std(0)
    assert np.allclose(gain[:, 1:], want_g[:, 1:], atol=1e-12) and np.allclose(rise[:, 1:], want_r[:, 1:], atol=1e-12)
    assert (gain[:, 0] == 0).all() and (rise[:, 0] == 0).all()         # holding best-passive: 0 and 0
    plain = PlanValues(folder).values(x)
    assert (gain <= plain[0] + 1e-12).all() and (rise >= plain[1] - 1e-12).all()
    # a large kappa leaves only the plans the members agree on: here none, so best-passive everywhere
    assert (PlanValues(folder, kappa=1e6).choose(x) == 0).all()
    assert make_agent(f"plans:{folder},kappa=1.5", make_env()).params()["kappa"] == 1.5


def test_kappa_rise_is_pessimistic_on_the_peak_rises_alone(tmp_path):
    """``kappa_rise`` raises each rise by its deviations and leaves the gains
    the members' mean; unset it is ``kappa``'s; a folder may carry it."""
    rng = np.random.default_rng(7)
    folder, members = _ensemble_folder(tmp_path, rng)
    x = rng.normal(size=(9, 16))
    each = np.stack([_forward(m, x) for m in members])
    plain = PlanValues(folder).values(x)
    gain, rise = PlanValues(folder, kappa_rise=1.5).values(x)
    assert np.allclose(gain, plain[0], atol=1e-12)
    want_r = each[..., 3:].mean(0) + 1.5 * each[..., 3:].std(0)
    assert np.allclose(rise[:, 1:], want_r[:, 1:], atol=1e-12) and (rise[:, 0] == 0).all()
    both = PlanValues(folder, kappa=1.5)
    assert both.settings["kappa_rise"] == 1.5 and np.array_equal(both.values(x)[1], rise)
    apart = PlanValues(folder, kappa=1.5, kappa_rise=0.0).values(x)
    assert np.allclose(apart[1], plain[1], atol=1e-12) and (apart[0] <= plain[0] + 1e-12).all()
    meta = json.loads((folder / "plan_values.json").read_text())
    (folder / "plan_values.json").write_text(json.dumps({**meta, "kappa_rise": 1.5}))
    assert np.array_equal(PlanValues(folder).values(x)[1], rise)


def test_kappa_needs_the_member_biases(tmp_path):
    rng = np.random.default_rng(8)
    folder, _ = _ensemble_folder(tmp_path, rng, biased=False)
    PlanValues(folder)                                                 # kappa 0: the merged network suffices
    with pytest.raises(ValueError, match="kappa=1 needs an ensemble .* no member_bias .*--calibrate-members"):
        PlanValues(folder, kappa=1.0)


def test_calibrating_an_older_ensemble_writes_centred_member_biases_and_keeps_its_policy(tmp_path, capsys):
    """--calibrate-members: each member's bias is its mean deviation over the
    window states of the policy's train roll-out (so the deviations average to
    0 there), the layers are unchanged, and kappa can then be set."""
    rng = np.random.default_rng(9)
    folder, members = _ensemble_folder(tmp_path / "pv", rng, biased=False)
    before = {k: v for k, v in np.load(folder / "plan_values.npz").items()}
    suite = tmp_path / "entries.yaml"
    suite.write_text(yaml.safe_dump(ENTRIES))
    cfg = tmp_path / "c.yml"
    cfg.write_text(yaml.safe_dump({"TerminalEntry-v0": {"train_suite": str(suite)}}))
    assert main(["plan-values", "--config", str(cfg), "--calibrate-members", str(folder)]) == 0
    assert "member biases estimated on" in capsys.readouterr().out
    after = np.load(folder / "plan_values.npz")
    assert all(np.array_equal(before[k], after[k]) for k in before)
    bias = after["member_bias"]
    assert bias.shape == (3, 6) and np.allclose(bias.sum(axis=0), 0.0, atol=1e-12)
    seen = []

    class Recording(PlanValues):
        def values(self, raw):
            seen.append(np.array(raw))
            return super().values(raw)
    pol = Recording(folder).bind(make_env())
    mem = [None]
    es.rollout_rows(es.suite_rows(ENTRIES), lambda o: pol.predict(o, state=mem[0])[0].reshape(-1), 16)
    y = PlanValues(folder).member_values(np.concatenate(seen))
    assert np.allclose((y - y.mean(axis=0)).mean(axis=1), 0.0, atol=1e-10)
    assert "calibrated" in json.loads((folder / "plan_values.json").read_text())["member_bias"]
    PlanValues(folder, kappa=1.0)
    assert main(["plan-values", "--config", str(cfg), "--calibrate-members", str(tmp_path / "none")]) == 2


def _forward(layers, x):
    for j, (w, b) in enumerate(layers):
        x = x @ w + b
        x = np.maximum(x, 0.0) if j < len(layers) - 1 else x
    return x


def test_the_fit_is_deterministic_under_a_seed(tiny_run):
    data = np.load(tiny_run / "dataset.npz")
    cfg = P.resolve_config({"epochs": 5, "net_arch": [16], "batch_size": 32})
    fits = [P.fit(data["obs"], data["gain"], data["rise"], cfg, seed, C.DEFAULT_F_REF) for seed in (1, 1, 2)]
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(fits[0][0], fits[1][0]))
    assert not np.array_equal(fits[0][0][0][0], fits[2][0][0][0])
    assert fits[0][3] == fits[1][3]
    pair = P.fit(data["obs"], data["gain"], data["rise"], {**cfg, "ensemble": 2}, 1, C.DEFAULT_F_REF)
    want = P.merge_ensemble([fits[0][0], fits[2][0]])          # seeds 1 and 2, averaged
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(pair[0], want))
    assert fits[0][4] is None and np.array_equal(pair[4], P.member_bias([fits[0][0], fits[2][0]]))
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as pool:      # members side by side
        apart = P.fit(data["obs"], data["gain"], data["rise"], {**cfg, "ensemble": 2}, 1, C.DEFAULT_F_REF, pool)
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(apart[0], pair[0]))
    assert apart[3] == pair[3] and np.array_equal(apart[4], pair[4])


@pytest.mark.parametrize("key, value, words", [
    ("iteratons", 2, "config.iteratons: unknown setting"),
    ("label_every", 0, "config.label_every: expected an integer >= 1"),
    ("activation", "gelu", "config.activation: expected one of tanh, relu"),
    ("train_suite", "envelope/test", "config.train_suite: envelope/test is held out"),
    ("validation_suite", "envelope", "config.validation_suite: envelope is held out"),
    ("net_arch", [64, "x"], "config.net_arch:"),
    ("peak_margin", "high", "config.peak_margin: expected a finite number"),
    ("floor", 0, "config.floor: expected a number > 0"),
    ("rise_unit", 0, "config.rise_unit: expected null or a force > 0 N, got 0"),
    ("rise_unit", "5 kN", "config.rise_unit: expected null or a force > 0 N"),
    ("init_data", "no/such/dataset.npz", "config.init_data: 'no/such/dataset.npz': no such dataset file"),
    ("load_inputs", "yes", "config.load_inputs: expected true or false, got 'yes'"),
    ("mass_input", 1, "config.mass_input: expected true or false, got 1"),
    ("init_policy", "no/such", "config.init_policy: agent 'plans': 'no/such' holds no plan_values.npz"),
    ("counterfactual_loads", "ends", "config.counterfactual_loads: expected null, range or a list of carrier masses"),
    ("counterfactual_loads", [400, 0], "config.counterfactual_loads: expected null, range or a list"),
    ("counterfactual_loads", [400], "config.counterfactual_loads: needs mass_input: true"),
])
def test_bad_config_keys_are_refused(tmp_path, capsys, key, value, words):
    out = tmp_path / "run"
    rc = main(["plan-values", "--config", str(_config(tmp_path, **{key: value})), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and words in err, err
    assert not out.exists()


def test_an_existing_run_is_not_overwritten(tiny_run, capsys):
    rc = main(["plan-values", "--config", str(tiny_run.parent / "plan_values.yml"), "--out", str(tiny_run), "--quiet"])
    assert rc == 2 and "--out" in capsys.readouterr().err


def test_a_second_stage_goes_on_from_an_earlier_runs_data(tiny_run, tmp_path):
    """init_data: the earlier samples are kept, refitted under this run's
    settings (the row of the earlier last iteration), and the iterations go on."""
    out = tmp_path / "stage2"
    cfg = _config(tmp_path, iterations=3, init_data=str(tiny_run / "dataset.npz"), floor=0.05)
    assert main(["plan-values", "--config", str(cfg), "--out", str(out), "--quiet"]) == 0
    rows = json.loads((out / "iterations.json").read_text())
    assert [r["iteration"] for r in rows] == [1, 2] and rows[0]["episodes"] == 0
    old, new = np.load(tiny_run / "dataset.npz"), np.load(out / "dataset.npz")
    n = len(old["obs"])
    assert len(new["obs"]) > n and np.array_equal(new["gain"][:n], old["gain"][:n])
    assert set(np.unique(new["iteration"])) == {0, 1, 2}
    cfg_text = yaml.safe_load((out / "config.yml").read_text())["TerminalEntry-v0"]
    assert cfg_text["init_data"].endswith("dataset.npz") and cfg_text["floor"] == 0.05


def _same_run_files(a: Path, b: Path, iterations) -> None:
    """The data set, the fitted weights and the iteration rows (less their timings) of two runs are equal."""
    with np.load(a / "dataset.npz") as da, np.load(b / "dataset.npz") as db:
        assert da.files == db.files and all(np.array_equal(da[k], db[k]) for k in da.files)
    for it in iterations:
        with np.load(a / f"iter_{it}" / "plan_values.npz") as wa, np.load(b / f"iter_{it}" / "plan_values.npz") as wb:
            assert all(np.array_equal(wa[k], wb[k]) for k in wa.files), it
    untimed = [[{k: v for k, v in r.items() if not k.endswith("_seconds")} for r in json.loads(
        (d / "iterations.json").read_text())] for d in (a, b)]
    assert untimed[0] == untimed[1]


def test_resume_goes_on_as_a_run_planned_that_long(tiny_run, tmp_path, capsys):
    """A one-iteration run resumed to two is the two-iteration run, and so
    is a run whose last fit a kill cut short (its labels and its rollouts'
    record saved before the fit: the fit is done again, not the labels)."""
    import shutil
    run = tmp_path / "run"
    assert main(["plan-values", "--config", str(_config(tmp_path, iterations=1)), "--out", str(run), "--seed", "3",
                 "--quiet"]) == 0
    assert main(["plan-values", "--resume", str(run), "--iterations", "2", "--quiet"]) == 0
    _same_run_files(run, tiny_run, (0, 1))
    st = json.loads((run / "status.json").read_text())
    assert st["resumed"] and st["best_iteration"] == json.loads((tiny_run / "status.json").read_text())["best_iteration"]
    assert yaml.safe_load((run / "config.yml").read_text())["TerminalEntry-v0"]["iterations"] == 2
    cut = tmp_path / "cut"                            # killed in iteration 1's fit: labels saved, no row, no weights
    shutil.copytree(run, cut)
    shutil.rmtree(cut / "iter_1")
    (cut / "status.json").unlink()
    rows = json.loads((cut / "iterations.json").read_text())
    (cut / "iterations.json").write_text(json.dumps(rows[:1]))
    capsys.readouterr()
    assert main(["plan-values", "--resume", str(cut)]) == 0
    assert "plan-values: iteration 1: " in capsys.readouterr().err        # refitted with its rollouts' record
    _same_run_files(cut, tiny_run, (0, 1))


@pytest.mark.parametrize("args, words", [
    (["--iterations", "2"], "--iterations: the run has done 2 iterations; give a larger total"),
    (["--iterations", "3", "--episodes", "4"], "--episodes: cannot change with --resume"),
    (["--iterations", "3", "--seed", "4"], "--seed: cannot change with --resume"),
    (["--iterations", "3", "--config", "x.yml"], "--config: cannot change with --resume"),
])
def test_a_resume_that_would_change_the_run_or_add_nothing_is_refused(tiny_run, capsys, args, words):
    before = (tiny_run / "iterations.json").read_text()
    assert main(["plan-values", "--resume", str(tiny_run), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err
    assert (tiny_run / "iterations.json").read_text() == before


def test_a_resume_of_a_folder_without_labels_is_refused(tmp_path, capsys):
    (tmp_path / "config.yml").write_text(yaml.safe_dump({"TerminalEntry-v0": {"iterations": 2}}))
    assert main(["plan-values", "--resume", str(tmp_path), "--iterations", "3"]) == 2
    err = capsys.readouterr().err
    assert "--resume: " in err and "is not a plan-values run folder with labels" in err, err


def test_the_policy_is_one_forward_pass(tiny_run):
    """Real time: a batch of observations costs one matrix product per layer (no model rollouts)."""
    pol = PlanValues(tiny_run / "best").bind(make_env())
    x = np.zeros((5, 16), np.float32)
    g, r = pol.values(x)
    assert g.shape == r.shape == (5, 79) and (g[:, pol.jp] == 0).all() and (r[:, pol.jp] == 0).all()


def test_the_refit_script_scores_other_settings_on_the_runs_data(tiny_run, capsys):
    import importlib.util
    from terminal_entry.agents import ROOT
    spec = importlib.util.spec_from_file_location("refits", ROOT / "benchmarks" / "plan_values_refits.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main([str(tiny_run), "--refit", "floor=0.05;epochs=3", "--act", "min_gain=0.5"]) == 0
    rows = json.loads((tiny_run / "refits" / "refits.json").read_text())
    assert [r["name"] for r in rows] == ["best/ as trained", "best/, min_gain=0.5", "refit floor=0.05;epochs=3"]
    assert rows[1]["diff"] == 0.0                 # nothing predicted to gain 0.5: best-passive throughout
    meta = json.loads((tiny_run / "refits" / "floor=0.05_epochs=3" / "plan_values.json").read_text())
    assert meta["refit"] == {"floor": 0.05, "epochs": 3}
    assert "refit floor=0.05;epochs=3" in capsys.readouterr().out


def test_a_rise_unit_weighs_the_rise_targets_and_the_policy_reads_its_rises_in_newtons(tiny_run):
    from terminal_entry.agents.plan_values import activation, input_std, mlp_outputs
    data = dict(np.load(tiny_run / "dataset.npz"))
    cfg = P.resolve_config({"rise_unit": 5000.0})
    assert P.rise_unit(cfg, C.DEFAULT_F_REF) == 5000.0 and P.rise_unit(P.resolve_config({}), C.DEFAULT_F_REF) == C.DEFAULT_F_REF
    y = P.fit_targets(data["gain"], data["rise"], cfg, 5000.0)[:, 79:]
    assert np.array_equal(y, 10.0 * np.clip(data["rise"] / 5000.0, -0.1, 0.1))    # +-500 N, 10 times finer than 50 kN's
    refits = _bench("plan_values_refits")
    assert refits.main([str(tiny_run), "--refit", "rise_unit=5000;epochs=3"]) == 0
    folder = tiny_run / "refits" / "rise_unit=5000_epochs=3"
    meta = json.loads((folder / "plan_values.json").read_text())
    assert meta["f_ref"] == 5000.0 and meta["refit"] == {"rise_unit": 5000, "epochs": 3}
    layers, arrays, _ = load_plan_values(folder)
    x = data["obs"][:7]
    out = mlp_outputs(layers, arrays["obs_mean"], input_std(arrays["obs_var"]), x, activation(meta["activation"]))
    rise = PlanValues(folder).values(x)[1]
    keep = np.arange(79) != meta["passive_plan"]
    assert np.allclose(rise[:, keep], out[:, 79:][:, keep] * 5000.0 / 10.0)        # newtons, as the rule's margin


def test_a_folder_with_other_acting_settings_acts_as_the_spec_that_overrides_them(tiny_run, tmp_path, capsys):
    from terminal_entry.agents.plan_values import WEIGHTS
    tool = _bench("plan_values_settings")
    src, out = tiny_run / "best", tmp_path / "set"
    assert tool.main([str(src), str(out), "min_gain=0.001", "peak_margin=-50"]) == 0
    assert (out / WEIGHTS).read_bytes() == (src / WEIGHTS).read_bytes()
    meta = json.loads((out / "plan_values.json").read_text())
    assert meta["min_gain"] == 0.001 and meta["peak_margin"] == -50.0
    assert meta["settings_from"] == {"folder": str(src), "settings": {"min_gain": 0.001, "peak_margin": -50.0}}
    x = np.load(tiny_run / "dataset.npz")["obs"][:20]
    assert np.array_equal(PlanValues(out).choose(x), PlanValues(src, min_gain=0.001, peak_margin=-50).choose(x))
    for bad, words in ((["search=4"], "only min_gain, peak_margin, kappa"), (["min_gain=x"], "not a finite number"),
                       (["kappa=1"], "needs an ensemble")):
        assert tool.main([str(src), str(tmp_path / "bad"), *bad]) == 2
        assert words in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


def _bench(name):
    import importlib.util
    from terminal_entry.agents import ROOT
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_refits_fit_an_ensembles_members_side_by_side_to_the_same_weights(tiny_run):
    refits = _bench("plan_values_refits")
    folder = tiny_run / "refits" / "ensemble=2_epochs=3_weight_decay=1e-4"
    got = []
    for workers in ("1", "2"):
        assert refits.main([str(tiny_run), "--refit", "ensemble=2;epochs=3;weight_decay=1e-4", "--workers", workers]) == 0
        got.append(dict(np.load(folder / "plan_values.npz")))
    assert json.loads((folder / "plan_values.json").read_text())["refit"]["weight_decay"] == 1e-4   # a number, not '1e-4'
    assert got[0].keys() == got[1].keys() and all(np.array_equal(got[0][k], got[1][k]) for k in got[0])


def test_a_union_of_runs_adds_each_later_runs_samples_after_their_shared_start(tiny_run, tmp_path):
    import shutil
    uni = _bench("union_plan_value_data")
    data = dict(np.load(tiny_run / "dataset.npz"))
    later = tmp_path / "later"                 # a run that went on from tiny_run's data by one iteration
    shutil.copytree(tiny_run, later)
    extra = {k: v[:7].copy() for k, v in data.items()}
    extra["iteration"][:] = 2
    extra["gain"] = extra["gain"] + 1.0         # repeated states may carry other labels: a sample is all of it
    np.savez(later / "dataset.npz", **{k: np.concatenate([data[k], extra[k]]) for k in data})
    out = tmp_path / "union"
    assert uni.main([str(out), str(tiny_run), str(later)]) == 0
    got = dict(np.load(out / "dataset.npz"))
    assert len(got["obs"]) == len(data["obs"]) + 7
    assert np.array_equal(got["gain"], np.concatenate([data["gain"], extra["gain"]]))
    assert set(np.unique(got["iteration"][-7:])) == {2 + int(data["iteration"].max()) + 1}
    rec = json.loads((out / "union.json").read_text())["runs"]
    assert [r["shared_prefix"] for r in rec] == [0, len(data["obs"])] and (out / "best" / "plan_values.npz").is_file()
    cfg = yaml.safe_load((later / "config.yml").read_text())
    cfg[P.ENV_ID]["label_every"] += 1
    (later / "config.yml").write_text(yaml.safe_dump(cfg))
    assert uni.main([str(tmp_path / "bad"), str(tiny_run), str(later)]) == 2


def test_capacity_check_holds_out_whole_entries_and_judges_what_the_policy_computes(tiny_run, tmp_path):
    cap = _bench("plan_values_capacity")
    out = tmp_path / "cap.json"
    assert cap.main([str(tiny_run), "--arch", "8", "--arch", "8,8;weight_decay=1e-3", "--epochs", "2",
                     "--held-out", "0.5", "--out", str(out)]) == 0
    res = json.loads(out.read_text())
    data = dict(np.load(tiny_run / "dataset.npz"))
    held = cap.entry_split(data, 0.5, 0, None)
    assert len(set(data["entry"][held]) & set(data["entry"][~held])) == 0 and held.any() and (~held).any()
    for row in res["rows"]:
        assert row["fitted"]["samples"] + row["held_out"]["samples"] == len(data["obs"])
        assert row["held_out"]["unsafe"] <= 1.0 and np.isfinite(row["held_out"]["regret"])
    assert [r["weight_decay"] for r in res["rows"]] == [0.0, 1e-3] and res["rows"][1]["arch"] == [8, 8]
    # its forward pass is the policy's: save the fit as a model folder, ask the agent
    cfg = P.resolve_config({**yaml.safe_load((tiny_run / "config.yml").read_text())[P.ENV_ID], "init_data": None})
    x = P.fit_inputs(data, cfg)
    layers, mean, var, _ = cap.fit_arch((8,), x, data["gain"], data["rise"], {**cfg, "epochs": 2}, 0, 5e4)
    meta = {**json.loads((tiny_run / "best" / "plan_values.json").read_text()), "ensemble": 1}
    meta.pop("member_bias", None)
    folder = save_plan_values(tmp_path / "m", layers, mean, var, np.zeros(79), meta)
    pol = PlanValues(folder).bind(make_env())
    gain, rise = pol.values(x[:5])
    y = cap.outputs(layers, mean, var, x[:5], cfg) / meta["scale"]
    keep = np.arange(79) != meta["passive_plan"]
    assert np.allclose(gain[:, keep], y[:, :79][:, keep]) and np.allclose(rise[:, keep], meta["f_ref"] * y[:, 79:][:, keep])
    assert cap.main([str(tiny_run), "--arch", "8;no_such_key=1"]) == 2


@pytest.mark.parametrize("family, name, stage, iteration", [("plan_values", "TerminalEntry-v0_0", "stage3", "4"),
                                                            ("plan_values", "TerminalEntry-v0_1", "stage3", "3"),
                                                            ("plan_values_cf", "TerminalEntry-v0_1", "counterfactual",
                                                             "4")])
def test_the_committed_policy_reproduces_its_validation_score_and_held_out_episodes(family, name, stage, iteration):
    """models/FAMILY/NAME/best: its stage's validation mean return (all
    100 entries), and the committed held-out episodes of its addition (a few
    test and grid entries, the evaluator's returns)."""
    import csv
    from terminal_entry.agents import MODELS_DIR, ROOT
    from terminal_entry.training.evaluate import evaluate, suite_entries
    model = MODELS_DIR / family / name
    with open(model / "stages" / stage / "iterations.csv") as f:
        row = [r for r in csv.DictReader(f) if r["iteration"] == iteration][0]
    val = es.suite_rows(suite_entries("validation"))
    ret, _, _ = P.score(model / "best", val)
    assert ret.mean() == pytest.approx(float(row["val_mean_return"]), abs=1e-12)
    slug = f"plans-models-{family}-{name}-best"
    for suite in ("test", "envelope"):
        with open(ROOT / "benchmarks" / "results" / "added" / suite / "episodes" / f"{slug}.csv") as f:
            committed = [float(r["return"]) for r in csv.DictReader(f)][:4]
        res = evaluate(f"plans:{model / 'best'}", suite, episodes=4, compare=False)
        assert [r["return"] for r in res["rows"]] == pytest.approx(committed, abs=1e-12)


def test_the_committed_plan_search_reproduces_its_held_out_episodes():
    """plans:models/plan_values/TerminalEntry-v0_1/best,search=16: the first
    test and grid entry of its committed addition, as the evaluator plays
    them; the first grid entry of its coarse=2 addition, the first test
    entry of its coarse=2,etd=1 addition and the first two of its
    delay=2,budget=1200 addition (the second one where the budget binds)."""
    import csv
    from terminal_entry.agents import ROOT
    from terminal_entry.training.evaluate import evaluate, slug
    s = "plans:models/plan_values/TerminalEntry-v0_1/best,search=16"
    for spec, suite, n in ((s, "test", 1), (s, "envelope", 1), (f"{s},coarse=2", "envelope", 1),
                           (f"{s},coarse=2,etd=1", "test", 1), (f"{s},coarse=2,etd=1,delay=2,budget=1200", "test", 2)):
        path = ROOT / "benchmarks" / "results" / "added" / suite / "episodes" / f"{slug(spec)}.csv"
        with open(path) as f:
            committed = [float(r["return"]) for r in csv.DictReader(f)][:n]
        res = evaluate(spec, suite, episodes=n, compare=False)
        assert [r["return"] for r in res["rows"]] == pytest.approx(committed, abs=1e-12)


@pytest.fixture(scope="module")
def tiny_load_run(tiny_run):
    """A load-input run rolled in by the tiny run's policy (init_policy)."""
    out, here = tiny_run.parent / "load_run", tiny_run.parent / "load"
    here.mkdir()
    cfg = _config(here, [_carried(1200), _carried(400)], load_inputs=True, init_policy=str(tiny_run / "best"),
                  iterations=1, label_every=2)
    assert main(["plan-values", "--config", str(cfg), "--out", str(out), "--seed", "3", "--quiet"]) == 0
    return out


def test_a_load_input_run_is_rolled_in_by_init_policy_and_scores_as_the_evaluator(tiny_run, tiny_load_run):
    """init_policy's rollouts make the first iteration (its returns are that
    policy's on the train entries); every sample carries the load evidence;
    the load-input policy's validation score is the evaluator's."""
    from terminal_entry.training.evaluate import evaluate
    entries = str(tiny_run.parent / "load" / "entries.yaml")
    row = json.loads((tiny_load_run / "iterations.json").read_text())[0]
    init = evaluate(f"plans:{tiny_run / 'best'}", entries, compare=False)
    assert row["rollout_mean_return"] == pytest.approx(np.mean([r["return"] for r in init["rows"]]), abs=1e-12)
    data = np.load(tiny_load_run / "dataset.npz")
    assert data["load"].shape == (len(data["obs"]), 6) and (data["load"][:, 5] == 1.0).any()
    assert (~data["load"].any(axis=1)).any()              # window states before the first contact
    meta = json.loads((tiny_load_run / "best" / "plan_values.json").read_text())
    assert meta["load_inputs"] is True
    _, arrays, _ = load_plan_values(tiny_load_run / "best")
    assert len(arrays["obs_mean"]) == 22
    res = evaluate(f"plans:{tiny_load_run / 'best'}", entries, compare=False)
    assert np.mean([r["return"] for r in res["rows"]]) == pytest.approx(row["val_mean_return"], abs=1e-12)


def test_a_data_set_written_before_the_reference_peak_was_recorded_reads_it_as_unknown(tiny_run, tmp_path):
    """Older data sets (no ``peak_passive``) still load, for init_data and
    the refit, union and capacity scripts alike, with the peak unknown."""
    data = dict(np.load(tiny_run / "dataset.npz"))
    old = tmp_path / "old.npz"
    np.savez(old, **{k: v for k, v in data.items() if k != "peak_passive"})
    got = P.load_dataset(old, 79)
    assert np.isnan(got["peak_passive"]).all() and set(got) == set(P.DATA_KEYS)
    for k in set(P.DATA_KEYS) - {"peak_passive"}:
        np.testing.assert_array_equal(got[k], data[k])
    assert P.load_dataset(tiny_run / "dataset.npz")["peak_passive"] == pytest.approx(data["peak_passive"])
    with pytest.raises(ScenarioError, match="config.init_data: .* holds \\(79,\\) plan values, the plan set has 80"):
        P.load_dataset(old, 80)


def test_a_mass_input_run_records_each_entrys_carrier_and_fills_an_older_data_sets(tiny_run, tmp_path, capsys):
    """Every sample carries its entry's carrier mass; a data set written
    before masses were recorded gets them from the pool its entries name
    (init_data); the mass-input policy's validation score is the
    evaluator's; an entry index outside the pool is refused."""
    from terminal_entry.training.evaluate import evaluate
    data = dict(np.load(tiny_run / "dataset.npz"))
    assert np.array_equal(data["mass"], np.array([900.0, 500.0])[data["entry"]])
    old = tmp_path / "old.npz"
    np.savez(old, **{k: v for k, v in data.items() if k != "mass"})
    out = tmp_path / "run"                     # iterations 2, the data's next: a refit of it
    assert main(["plan-values", "--config", str(_config(tmp_path, init_data=str(old), mass_input=True)),
                 "--out", str(out), "--seed", "3", "--quiet"]) == 0
    assert np.array_equal(np.load(out / "dataset.npz")["mass"], data["mass"])
    meta = json.loads((out / "best" / "plan_values.json").read_text())
    assert meta["mass_input"] is True and len(load_plan_values(out / "best")[1]["obs_mean"]) == 17
    row = json.loads((out / "iterations.json").read_text())[0]
    res = evaluate(f"plans:{out / 'best'}", str(tmp_path / "entries.yaml"), compare=False)
    assert np.mean([r["return"] for r in res["rows"]]) == pytest.approx(row["val_mean_return"], abs=1e-12)
    one = tmp_path / "one"
    one.mkdir()
    cfg = _config(one, ENTRIES[:1], init_data=str(old), mass_input=True, validation_episodes=0)
    assert main(["plan-values", "--config", str(cfg), "--out", str(one / "run")]) == 2
    assert "config.init_data: its samples name train entry 1, the pool has 1" in capsys.readouterr().err


def test_a_counterfactual_label_is_the_same_state_under_the_other_carrier(labeller):
    """counterfactual_loads: the row's parameters swapped for those of the
    entry with the other carrier. At the entry's own mass they are its own,
    bit for bit; at reset the swapped row's labels are those of the other
    entry's own row started in this entry's state (the reset recomputes the
    contact sample and energies); in the window the load changes the labels."""
    heavy, light = _carried(900.0), _carried(500.0)
    cfp = labeller.carrier_params([heavy], (900.0, 500.0))
    row0 = es.suite_rows([heavy])[0]
    assert np.array_equal(cfp[(0, 900.0)], row0[C.O_P:C.O_Y])
    n = labeller.steps_of(row0)
    swapped = row0.copy()
    swapped[C.O_P:C.O_Y] = cfp[(0, 500.0)]
    own = es.suite_rows([light])[0]
    assert not np.array_equal(own[C.O_Y:C.O_CTL], row0[C.O_Y:C.O_CTL])    # the swing's state depends on the load
    own[C.O_Y:C.O_CTL] = row0[C.O_Y:C.O_CTL]
    C.row_reset(own)
    _, g, u, _ = labeller.label(swapped, 0, n)
    _, g_own, u_own, _ = labeller.label(own, 0, n)
    np.testing.assert_allclose(g, g_own, rtol=0, atol=1e-12)
    np.testing.assert_allclose(u, u_own, rtol=0, atol=1e-6)
    row, k = _row_in_window(labeller, heavy)
    swapped = row.copy()
    swapped[C.O_P:C.O_Y] = cfp[(0, 500.0)]
    _, g_heavy, _, _ = labeller.label(row, k, n)
    _, g_light, _, _ = labeller.label(swapped, k, n)
    assert np.abs(g_heavy - g_light).max() > 1e-4
    assert labeller.loads("range") == tuple(labeller.mpc.check_masses) and labeller.loads(None) == ()


def test_a_counterfactual_run_labels_every_state_again_under_the_other_loads(tmp_path):
    """Every labelled state of the entry's own carrier has one more sample
    per other listed load: the same observation, entry and step, that mass,
    marked counterfactual; the expert's rollouts (the true samples) are those
    of a run without them."""
    entries = [_carried(900.0, 7.0), _carried(500.0)]
    out, plain = tmp_path / "cf", tmp_path / "plain"
    for folder, extra in ((out, {"counterfactual_loads": [500, 900]}), (plain, {})):
        folder.mkdir()
        cfg = _config(folder, entries, iterations=1, mass_input=True, validation_episodes=0, **extra)
        assert main(["plan-values", "--config", str(cfg), "--out", str(folder / "run"), "--seed", "3",
                     "--quiet"]) == 0
    d = dict(np.load(out / "run" / "dataset.npz"))
    ref = dict(np.load(plain / "run" / "dataset.npz"))
    own, cf = ~d["counterfactual"], d["counterfactual"]
    assert own.sum() == cf.sum() == len(ref["obs"]) > 0 and not ref["counterfactual"].any()
    for k in ("obs", "mass", "gain", "rise", "peak_passive", "entry", "step"):
        np.testing.assert_array_equal(d[k][own], ref[k])
    for k in ("obs", "entry", "step"):
        np.testing.assert_array_equal(d[k][cf], d[k][own])
    np.testing.assert_array_equal(d["mass"][cf], np.where(d["mass"][own] == 900.0, 500.0, 900.0))
    assert np.abs(d["gain"][cf] - d["gain"][own]).max() > 1e-4


def test_load_inputs_and_mass_input_together_are_refused(tmp_path, capsys):
    cfg = _config(tmp_path, load_inputs=True, mass_input=True)
    assert main(["plan-values", "--config", str(cfg), "--out", str(tmp_path / "run")]) == 2
    assert "config.mass_input: give load_inputs (the estimate's evidence) or mass_input" in capsys.readouterr().err


def test_init_policy_and_init_data_together_are_refused(tiny_run, tmp_path, capsys):
    cfg = _config(tmp_path, init_policy=str(tiny_run / "best"), init_data=str(tiny_run / "dataset.npz"))
    assert main(["plan-values", "--config", str(cfg), "--out", str(tmp_path / "run")]) == 2
    assert "config.init_policy: give init_data" in capsys.readouterr().err


def test_a_label_rollout_that_blows_up_is_reported(monkeypatch):
    """collect_block raises (naming the train entry) instead of keeping a row
    whose state turned non-finite, as the evaluator does."""
    from terminal_entry.envs.physics.run import SimulationError
    monkeypatch.setattr(C, "row_step", lambda row, a: C.CODE_NONFINITE)
    with pytest.raises(SimulationError, match="train entry 7 blew up"):
        P.collect_block(None, [7], ENTRIES[:1], 4, 10)


def _spawned_children(pid: int) -> list[int]:
    """The pids of ``pid``'s multiprocessing (spawn) workers, from /proc."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmd = (d / "cmdline").read_bytes()
        except (OSError, IndexError, ValueError):
            continue
        if ppid == pid and b"spawn_main" in cmd:
            out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/stat").is_file(), reason="reads the process table from /proc")
def test_a_killed_plan_values_run_ends_its_label_workers(tmp_path):
    """SIGTERM interrupts the command as Ctrl-C does (exit 130), and its
    label workers end with it instead of running on, orphaned."""
    import signal
    import subprocess
    import sys
    import time
    cfg = _config(tmp_path, iterations=3, episodes=2, block=1)
    proc = subprocess.Popen([sys.executable, "-m", "terminal_entry.training.cli", "plan-values", "--config",
                             str(cfg), "--out", str(tmp_path / "run"), "--workers", "2", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        kids, deadline = [], time.monotonic() + 120
        while len(kids) < 2 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.1)
            kids = _spawned_children(proc.pid)
        assert len(kids) == 2, "the run's two label workers did not start"
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(60) == 130
        assert "interrupted" in proc.stderr.read()
        deadline = time.monotonic() + 20
        while any(_alive(k) for k in kids) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(k) for k in kids)
    finally:
        if proc.poll() is None:
            proc.kill()


def _rated_folder(tmp_path, ratings: dict):
    """A network over mpc's own plan set rating plan b at ``ratings[b]`` (all others at -0.1), no peak rise."""
    lab = P.Labeller()
    nb = len(lab.first_action)
    gains = np.full(nb, -0.1)
    for b, g in ratings.items():
        gains[b] = g
    gains[lab.jp] = 0.0
    return _folder(tmp_path, gains, np.zeros(nb), lab.first_action, jp=lab.jp,
                   passive_action=lab.passive_action), lab


def _swung(mass, speed, amplitude):
    return {**_carried(mass, speed), "swing.amplitude": amplitude}


def test_stopping_rollouts_where_the_peak_passes_best_passives_changes_no_decision():
    """prune=1 (the default) stops every rollout of the search and of the load
    check at the first step its peak exceeds best-passive's under the same
    load: on a validation entry where it stops many, the plan search and
    mpc:mass=auto,loads=auto play what prune=0 plays, step for step, in
    fewer model steps (mpc's own search is not stopped: it rates its
    ``check`` best plans by their returns whatever their peaks). (On this entry the plan search's rule checks the
    17th-rated searched plan too: once the others' rollouts stop early, it
    no longer falls outside the K best.)"""
    from terminal_entry.agents.rollout import rollout
    from terminal_entry.training.evaluate import suite_entries
    entry = suite_entries("validation")[23]
    P = "plans:models/plan_values/TerminalEntry-v0_1/best,search=16,coarse=2"
    for spec, share in ((P, 0.8), ("mpc:mass=auto,loads=auto,coarse=2", 1.0)):      # mpc: only its check stops
        on, off = make_agent(spec, make_env()), make_agent(f"{spec},prune=0", make_env())
        assert on.params()["prune"] == 1 and off.params()["prune"] == 0
        a, b = (rollout(c, [entry], chunk=1, record=True) for c in (on, off))
        assert np.array_equal(a.actions[0], b.actions[0])
        assert a.summaries[0]["objective"] == b.summaries[0]["objective"]
        assert on.stats["model_steps"] < share * off.stats["model_steps"]


@pytest.mark.parametrize("entry, adopted", [(_swung(500, 1.0, 0.05), 0), (_swung(1200, 7.0, 0.2), 5),
                                            (_swung(800, 5.0, 0.2), None)])
def test_plan_search_choose_as_mpc_among_the_best_rated_plans(tmp_path, entry, adopted):
    """plans:FOLDER,search=2 with plans 0 (the softest constant) and 5 (the
    stiffest) rated to gain, all others not: at the first replan (before
    contact: the middle load rated, the range's ends checked) it adopts,
    played out on mpc's model row, the one of the two with the higher
    return at 800 kg among those that beat holding best-passive there (a
    higher return, no higher peak) and lose nothing with no higher peak at
    400 and 1200 kg; else best-passive's plan (None). A small slow swing
    takes the softest, a large fast one the stiffest, at 5 m/s neither holds."""
    folder, lab = _rated_folder(tmp_path, {0: 0.05, 5: 0.04})
    adopted = lab.jp if adopted is None else adopted
    env = make_env()
    ctrl = make_agent(f"plans:{folder},search=2", env)
    assert type(ctrl).__name__ == "PlanSearch" and ctrl.state_size > 0
    obs, _ = env.reset(seed=0, options=entry)
    st, k = None, 0
    while not ctrl.replans_at(ctrl.view(obs.reshape(1, -1)), 0):
        a, st = ctrl.predict(obs, state=st)
        obs, *_ = env.step(a)
        k += 1
    q = ctrl.view(obs.reshape(1, -1))
    a, st = ctrl.predict(obs, state=st)
    plans = ctrl.candidates(200, None)[0]

    def play(b, m):
        return _play(ctrl.model_row(q, 0, k, m)[0], plans[b])
    ok = {}
    for b in (0, 5):
        (r, pk), (r0, pk0) = play(b, 800.0), play(lab.jp, 800.0)
        ok[b] = r > r0 and pk <= pk0 and all(x[0] >= y[0] and x[1] <= y[1] for x, y in
                                             ((play(b, m), play(lab.jp, m)) for m in (400.0, 1200.0)))
    passing = [b for b in (0, 5) if ok[b]]
    want = max(passing, key=lambda b: play(b, 800.0)[0]) if passing else lab.jp
    assert want == adopted
    assert a[0] == np.float32(plans[want, 0])


def test_plan_search_searches_only_the_best_rated_plans_and_refuses_what_does_not_fit(tmp_path):
    """search=1 on the entry where the first-rated plan fails the check and
    the second passes (above): only the first is searched, so best-passive's
    plan is adopted. The policy's own acting settings and a network of
    another plan set are refused."""
    folder, lab = _rated_folder(tmp_path, {0: 0.05, 5: 0.04})
    env = make_env()
    ctrl = make_agent(f"plans:{folder},search=1", env)
    obs, _ = env.reset(seed=0, options=_swung(1200, 7.0, 0.2))
    st = None
    while not ctrl.replans_at(ctrl.view(obs.reshape(1, -1)), 0):
        a, st = ctrl.predict(obs, state=st)
        obs, *_ = env.step(a)
    a, st = ctrl.predict(obs, state=st)
    assert a[0] == np.float32(lab.passive_action) and ctrl.stats["replans"] == 1
    assert make_agent(f"plans:{folder},search=2,coarse=2", env).params()["coarse"] == 2.0
    with pytest.raises(ValueError, match="min_gain set the policy's own choice"):
        make_agent(f"plans:{folder},search=2,min_gain=0.01", env)
    other = _folder(tmp_path / "other", [0.0, 0.1], [0.0, 0.0], [0.5, 1.0])
    with pytest.raises(ValueError, match="trained on another plan set"):
        make_agent(f"plans:{other},search=3", env)
    with pytest.raises(ValueError, match="reads the load estimate's evidence"):
        make_agent(f"plans:{_load_folder(tmp_path)},search=3", env)
