"""The strong baselines (issue 11): scheduled-passive, mpc, the oracle's global
search, the benchmark's breakdown by group."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

import terminal_entry  # noqa: F401  (registers TerminalEntry-v0)
from terminal_entry.agents import make_agent
from terminal_entry.agents import oracle as O
from terminal_entry.agents import scheduled as SP
from terminal_entry.agents.mpc import MPC, _row_return, error_floor, parse_mpc, prefix_tree, tree_bins
from terminal_entry.agents.rollout import rollout
from terminal_entry.envs import core as C
from terminal_entry.envs.physics import layout as Lo
from terminal_entry.envs.scenarios import carrier_key, suite
from terminal_entry.envs.terminal_entry import TerminalEntryEnv

from conftest import benchmark_module, cli

ROOT = Path(__file__).resolve().parents[1]
EPISODES = ROOT / "benchmarks" / "results" / "episodes"
STRONG_EPISODES = ROOT / "benchmarks" / "results" / "strong" / "episodes"
GRID_EPISODES = ROOT / "benchmarks" / "results" / "envelope" / "episodes"
CHEAP_MPC = "mpc:replan=6,switches=5/20"


def _fast_entry():
    """The shortest train entry (highest speed): a short episode."""
    return max(suite("train"), key=lambda e: e["speed"])


# ---------------------------------------------------------------- bad specs
@pytest.mark.parametrize("spec", ["mpc:replan=0", "mpc:nonsense", "mpc:switches=5/2", "mpc:mass=-3",
                                  "scheduled-passive:/nonexistent/table.json",
                                  "oracle:global_switches=many"])
def test_bad_specs_exit_2_one_line(spec, capsys, tmp_path):
    rc, _, err = cli(capsys, "evaluate", spec, "--suite", "validation", "--episodes", 1,
                     "--out", tmp_path / "ev")
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("terminal-entry evaluate: error:"), err
    assert not (tmp_path / "ev").exists()


def test_mpc_refused_on_sensors():
    with pytest.raises(ValueError, match="full state"):
        make_agent("mpc", TerminalEntryEnv(observation="sensors"))


# ---------------------------------------------------------------- scheduled-passive
def test_scheduled_passive_refit_reproduces_stored_table():
    """The command's fit from its stored returns gives the committed table, and
    the stored returns are this simulator's (a few entries rerun)."""
    table = SP.load_table()
    data, coefs = SP.read_returns(SP.TABLE_PATH.parent / SP.RETURNS_FILE)
    assert SP.refit(data, coefs, table["default"]) == table
    entries = suite("train")[:3]
    np.testing.assert_allclose(SP.entry_features(entries), data["train"][0][:3], rtol=0, atol=1e-12)
    R, P = SP.constant_returns(entries, coefs)
    np.testing.assert_allclose(R, data["train"][1][:3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(P, data["train"][2][:3], rtol=1e-12, atol=0)


def test_scheduled_passive_never_raises_a_cells_worst_train_load():
    """Every cell's constant keeps the cell's highest train peak contact force
    at or below best-passive's (the fitting rule), and the selection's p95 on
    validation is no higher than best-passive's."""
    table = SP.load_table()
    data, coefs = SP.read_returns(SP.TABLE_PATH.parent / SP.RETURNS_FILE)
    F, R, P = data["train"]
    j = coefs.index(table["default"])
    ctrl = SP.ScheduledPassive(table)
    d = ctrl.coefficient(F[:, 0], F[:, 1], F[:, 2])
    for c in table["cells"]:
        sel = np.array([SP._cell(ctrl.edges[0], f[0]) == c["speed_bin"] and SP._cell(ctrl.edges[1], f[1]) ==
                        c["amplitude_bin"] and SP._cell(ctrl.edges[2], f[2]) == c["phase_bin"] for f in F])
        assert sel.sum() == c["train_entries"] and np.all(d[sel] == c["coefficient"])
        k = coefs.index(c["coefficient"])
        assert P[sel, k].max() <= P[sel, j].max()
        assert R[sel, k].sum() > R[sel, j].sum()
    s = table["selection"]
    assert s["peak_contact_force_p95"] <= s["best_passive_peak_contact_force_p95"]


def test_scheduled_passive_plays_its_table_constant():
    """In the environment it holds the table's constant from the first step, so
    its return is that constant's stored return; it never reads the load."""
    table = SP.load_table()
    data, coefs = SP.read_returns(SP.TABLE_PATH.parent / SP.RETURNS_FILE)
    entries = suite("validation")[:4]
    got = rollout(make_agent("scheduled-passive"), entries).returns
    want = SP.table_returns(table, data["validation"][0][:4], data["validation"][1][:4], coefs)
    # stored returns were computed on another machine: the compiled kernels may
    # differ there in the last bits (1e-16 relative per step); another constant
    # would differ by 1e-4 or more
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-14)
    heavy = [{**e, carrier_key_of(e): 2 * e[carrier_key_of(e)]} for e in entries[:1]]
    r = rollout(make_agent("scheduled-passive"), heavy, record=True)
    assert np.unique(r.commands[0]).size == 1        # one coefficient for the entry


def carrier_key_of(entry):
    return next(k for k in entry if k.endswith(".mass"))


# ---------------------------------------------------------------- mpc
def test_mpc_model_row_is_the_environment_with_the_true_mass():
    """With the scenario's own mass the model row built from the observation
    steps exactly like the environment: what the MPC copies is the state."""
    entry = _fast_entry()
    env = TerminalEntryEnv(distribution=None)
    ck = carrier_key(env.core.base)
    ik = ck[:-len("mass")] + "inertia"
    ctrl = MPC(f"mass={entry[ck]}").bind(env)
    ctrl.overrides = lambda m: {ck: entry[ck], ik: entry[ik]}      # the entry's rounded inertia too
    obs, _ = env.reset(options=entry)
    a = np.float32(0.3)
    for k in range(60):
        obs, *_ = env.step(np.array([a]))
    q = ctrl.view(obs)
    row, n = ctrl.model_row(q, 0, 60)
    obs1, *_ = env.step(np.array([a]))
    C.row_step(row, a)
    np.testing.assert_allclose(row[C.O_OBS:C.O_OBS + len(obs1)], obs1, rtol=2e-5, atol=2e-5)
    assert n == int(math.ceil(env.scenario.t_end / env.core.control_dt - 1e-9))


def test_mpc_prefix_tree_equals_separate_rollouts():
    """Plans started from their parent's snapshot return exactly what separate
    rollouts of the whole plans return."""
    from terminal_entry.agents import mpc as M
    env = TerminalEntryEnv(distribution=None)
    ctrl = make_agent("mpc:switches=2/5/10/20", env)
    obs, _ = env.reset(options=_fast_entry())
    for _ in range(35):
        obs, *_ = env.step(np.array([0.0], np.float32))
    row, n = ctrl.model_row(ctrl.view(obs), 0, 35)
    A, par, slot, start, soff, ss = ctrl.candidates(n - 35, np.zeros(3))
    assert (par >= 0).sum() > 0
    tree, flat = np.empty(len(A)), np.empty(len(A))
    pk1, pk2 = np.empty(len(A)), np.empty(len(A))
    s1 = M._plan_returns(row, A, par, slot, start, soff, ss, np.empty((len(ss), C.ROW_SIZE)), tree, pk1, -1, np.inf,
                         M.NO_BUDGET)
    B = len(A)
    none = -np.ones(B, np.int64)
    s2 = M._plan_returns(row, A, none, none, np.zeros(B, np.int64), np.zeros(B + 1, np.int64),
                         np.zeros(0, np.int64), np.empty((1, C.ROW_SIZE)), flat, pk2, -1, np.inf, M.NO_BUDGET)
    np.testing.assert_array_equal(tree, flat)
    np.testing.assert_array_equal(pk1, pk2)
    assert np.all(pk1 >= ctrl.view(obs).peak_contact_force[0])     # the peak so far carries over
    assert s1 < s2


def test_mpc_deterministic_within_range_and_nominal_mass():
    entry = _fast_entry()
    env = TerminalEntryEnv(distribution=None)
    runs = []
    for _ in range(2):
        ctrl = make_agent(CHEAP_MPC, env)
        r = rollout(ctrl, [entry], record=True)
        runs.append(r)
    np.testing.assert_array_equal(runs[0].actions[0], runs[1].actions[0])
    assert runs[0].returns[0] == runs[1].returns[0]
    pl = ctrl.plant
    cmd = runs[0].commands[0]
    assert np.all(cmd >= pl.d_min * (1 - 1e-12)) and np.all(cmd <= pl.d_max * (1 + 1e-12))
    assert ctrl.stats["replans"] > 0 and ctrl.stats["model_steps"] > 0
    m0 = env.core.base.data["vehicle"]["bodies"][-1]["masses"][-1]["mass"]
    assert ctrl.carrier_range == (m0, m0 + 800.0)      # the default (envelope) distribution's loads
    assert ctrl.model_mass == pytest.approx(m0 + 400.0) != entry[carrier_key(env.core.base)]
    bp = rollout(make_agent("best-passive", env), [entry]).returns[0]
    assert runs[0].returns[0] >= bp - 0.01          # its candidates hold best-passive's constant


def test_mpc_online_load_estimate_is_the_nearest_load():
    """mass=auto: after the contact the estimate is the load of the grid nearest
    the scenario's (short, fast entries; a cheap plan set)."""
    env = TerminalEntryEnv(distribution=None)
    fast = sorted(suite("train"), key=lambda e: -e["speed"])
    ck = carrier_key(env.core.base)
    for entry in (fast[1], fast[3]):
        ctrl = make_agent("mpc:mass=auto,replan=10,levels=2,switches=10", env)
        seen = []
        estimate = ctrl.estimate
        ctrl.estimate = lambda q, i, state: seen.append(estimate(q, i, state)) or seen[-1]
        rollout(ctrl, [entry])
        nearest = min(ctrl.mass_grid, key=lambda m: abs(m - entry[ck]))
        assert seen[0] == ctrl.model_mass and seen[-1] == nearest != ctrl.model_mass


def test_mpc_loads_auto_checks_the_estimate_and_its_neighbours_after_contact():
    """loads=auto: the load check runs at the range's ends until the contact,
    then at the online estimate (the grid load nearest the carrier's) and its
    neighbours one grid step away; with the nominal planning mass unless
    mass=auto too. A bad value, and labels from a history, are refused."""
    env = TerminalEntryEnv(distribution=None)
    fast = sorted(suite("train"), key=lambda e: -e["speed"])
    ck = carrier_key(env.core.base)
    for spec in ("mpc:loads=auto,replan=10,levels=2,switches=10",
                 "mpc:mass=auto,loads=auto,replan=10,levels=2,switches=10"):
        ctrl = make_agent(spec, env)
        seen = []                                                # (mass, loads) of every replan
        best_plan = ctrl.best_plan
        ctrl.best_plan = lambda q, i, step, tail, mass=None, loads=None: seen.append((mass, loads)) or best_plan(
            q, i, step, tail, mass, loads)
        rollout(ctrl, [fast[1]])
        lo, hi = ctrl.carrier_range
        m = min(ctrl.mass_grid, key=lambda x: abs(x - fast[1][ck]))
        assert seen[0] == ((ctrl.model_mass if ctrl.auto else None), None)   # before the contact: the ends
        assert seen[-1] == ((m if ctrl.auto else None),
                            tuple(x for x in (m - ctrl.band, m, m + ctrl.band) if lo <= x <= hi))
    assert parse_mpc("loads=auto")["loads"] == "auto" and parse_mpc("")["loads"] == "range"
    with pytest.raises(ValueError, match="loads='ends'"):
        parse_mpc("loads=ends")
    with pytest.raises(ValueError, match="loads=auto"):
        make_agent("mpc:loads=auto", env).label(np.zeros((1, env.observation_space.shape[0])), [0])


def test_error_floor_is_what_no_grid_load_explains():
    """The estimate's trust test: errors growing as the square of the distance
    to a load between grid points have no floor; a constant part added is
    found as its share of the largest error; flat errors, or none, are all floor."""
    grid = np.linspace(400.0, 1200.0, 5)
    for true in (400.0, 530.0, 800.0, 1130.0, 1200.0):
        e = 1e-6 * (grid - true) ** 2
        assert error_floor(e) == pytest.approx(0.0, abs=1e-12)
        assert error_floor(e + 0.1 * e.max()) == pytest.approx(0.1 / 1.1, rel=1e-9)
    assert error_floor(np.full(5, 0.3)) == 1.0 and error_floor(np.zeros(5)) == 1.0
    assert parse_mpc("floor=0.2")["floor"] == 0.2 and parse_mpc("")["floor"] == 0.05
    for bad in ("0", "1.5", "x"):
        with pytest.raises(ValueError, match="floor="):
            parse_mpc(f"floor={bad}")


def test_a_coarse_model_rates_the_plans_as_the_plants_steps_do_for_fewer_steps():
    """mpc:coarse=2: the model's integrator steps twice the plant's (its
    numerics.step_scale doubled, every rule still inside RK4's stability);
    every candidate's return from the reset state is the plant-step model's
    to 2e-4 and its peak contact force to 1e-3, with at least 1.5 times fewer
    integrator steps; coarse=1 is the plant's row bit for bit; a factor
    outside [1, 2] is refused, naming the key."""
    env = TerminalEntryEnv(distribution=None)
    fine, coarse = make_agent("mpc", env), make_agent("mpc:coarse=2", env)
    assert coarse.params()["coarse"] == 2.0
    assert np.array_equal(make_agent("mpc:coarse=1", env)._template(4.0, 800.0)[0], fine._template(4.0, 800.0)[0])
    for speed, mass in ((1.0, 400.0), (7.0, 1200.0)):
        (r1, n), (r2, _) = fine._template(speed, mass), coarse._template(speed, mass)
        assert C.row_views(r2)["p"][Lo.P_STEP_SCALE] == 2.0 * C.row_views(r1)["p"][Lo.P_STEP_SCALE]
        plans = fine.candidates(n, None)[0][::4]
        out = {}
        for c, row0 in ((1, r1), (2, r2)):
            rows = [_rolled(row0, plan[:n])[0] for plan in plans]
            out[c] = np.array([[_row_return(r), r[C.O_STATS + Lo.R_PEAK], r[C.O_STATS + Lo.R_STEPS]] for r in rows])
        assert np.abs(out[2][:, 0] - out[1][:, 0]).max() < 2e-4
        assert np.abs(out[2][:, 1] / out[1][:, 1] - 1.0).max() < 1e-3
        assert out[1][:, 2].sum() > 1.5 * out[2][:, 2].sum()
    for bad in ("0.5", "3", "x"):
        with pytest.raises(ValueError, match=f"coarse='{bad}' is not valid"):
            parse_mpc(f"coarse={bad}")


def test_the_damper_term_integrated_exactly_lifts_the_damper_rule():
    """mpc:etd=1: the model integrates the damper's term on the trumpet's rate
    exactly (exponential RK4) and drops the step rule h d x_d^2 / I_T <= 1.
    At fine steps it is the same integrator as the plant's (returns to 2e-5);
    at the model's steps (coarse=2) every plan's return from the reset state
    is within 1e-2 of a fine-step reference (6e-3 measured at 5 m/s, 900 kg)
    and the stiffest constant takes over 4 times fewer integrator steps than
    at coarse=2 alone; etd=0 is the plant's row bit for bit; other values
    are refused, naming the key."""
    env = TerminalEntryEnv(distribution=None)
    ref, etd = make_agent("mpc", env), make_agent("mpc:etd=1,coarse=2", env)
    assert etd.params()["etd"] == 1
    assert np.array_equal(make_agent("mpc:etd=0", env)._template(4.0, 800.0)[0], ref._template(4.0, 800.0)[0])
    row0, n = ref._template(5.0, 900.0)
    A, *tree = ref.candidates(n, None)
    plans = A[[0, 3, 5, ref.passive_plan, 10, 40, 70]]

    def rolled(scale, exact):
        row = row0.copy()
        v = C.row_views(row)
        v["p"][Lo.P_STEP_SCALE], v["p"][Lo.P_ETD] = scale, float(exact)
        C.row_reset(row)
        ret, _ = ref.returns_of(row, plans)
        stiff = _rolled(row, plans[2])[0]                    # d_max throughout
        return ret, stiff[C.O_STATS + Lo.R_STEPS]
    (fine, _), (fine_etd, _) = rolled(0.125, 0), rolled(0.125, 1)
    assert np.abs(fine_etd - fine).max() < 2e-5
    (model, steps), (_, steps_rk4) = rolled(2.0, 1), rolled(2.0, 0)
    assert etd._template(5.0, 900.0)[0][C.O_P + Lo.P_ETD] == 1.0
    assert np.abs(model - fine).max() < 1e-2
    assert steps_rk4 > 4 * steps
    with pytest.raises(ValueError, match="etd='2' is not valid"):
        parse_mpc("etd=2")


def _rolled(row0, plan):
    """(the row, model steps) of ``plan`` rolled out alone from ``row0`` to its
    end or the episode's."""
    row = row0.copy()
    for k, a in enumerate(plan):
        if C.row_step(row, a) != C.CODE_RUNNING:
            break
    return row, k + 1


def _separate(row0, plan):
    """(return, peak, model steps) of ``plan`` rolled out alone from ``row0``."""
    row, steps = _rolled(row0, plan)
    return _row_return(row), row[C.O_STATS + Lo.R_PEAK], steps


def test_plans_rolled_out_on_their_prefix_tree_return_what_separate_rollouts_do():
    """MPC.returns_of on a shuffled subset of the candidates (the plan
    search's and the load check's case), a duplicate among them: every
    return and peak equal separate rollouts bit for bit, in fewer model
    steps. And 20 steps before the episode's end with plans of 61 steps (the
    search's shortest): plans departing after the end, from a parent that
    itself departed after it, return their ancestor's (they were read from
    snapshots never taken)."""
    env = TerminalEntryEnv(distribution=None)
    ctrl = make_agent("mpc", env)
    row0, n = ctrl._template(5.0, 900.0)
    rng = np.random.default_rng(3)
    late = row0.copy()
    for _ in range(n - 20):
        C.row_step(late, 0.0)
    for row, H, pick in ((row0, n, np.r_[rng.permutation(79)[:20], 4]), (late, 61, np.arange(79))):
        A = ctrl.candidates(H, None)[0]
        sub = np.concatenate([A[pick], A[pick[:1]]])
        tree = prefix_tree(sub)
        assert (tree[0] >= 0).sum() > 10 and tree[0][-1] == 0    # shared prefixes found; the copy departs last
        steps = ctrl.stats["model_steps"]
        ret, peak = ctrl.returns_of(row, sub)
        steps -= ctrl.stats["model_steps"]
        for b, plan in enumerate(sub):
            r, pk, k = _separate(row, plan)
            assert ret[b] == r and peak[b] == pk
            steps += k
        assert steps > 0


def test_a_plans_rollout_stops_where_its_peak_passes_the_passive_plans():
    """returns_of(bound_plan=jp) rolls the passive plan out first and stops
    every other plan at the first step its running peak exceeds the
    passive plan's episode peak (return -inf, peak above the bound and at
    most its full rollout's); every other return and peak is the full
    rollout's bit for bit, the same with bound=value and on two threads, in
    fewer model steps; a bounding plan that departs from another is refused."""
    env = TerminalEntryEnv(distribution=None)
    ctrl, two = make_agent("mpc", env), make_agent("mpc:threads=2", env)
    row0, n = ctrl._template(1.5, 1100.0)
    A, *tree = ctrl.candidates(n, None)
    jp = ctrl.passive_plan
    full, fpk = ctrl.returns_of(row0, A, tree)
    s0 = ctrl.stats["model_steps"]
    ret, peak = ctrl.returns_of(row0, A, tree, bound_plan=jp)
    steps = ctrl.stats["model_steps"] - s0
    out = fpk > fpk[jp]
    assert out.sum() > 10 and (~out).sum() >= 3                 # both kinds present
    assert np.all(np.isneginf(ret[out])) and np.all(peak[out] > fpk[jp]) and np.all(peak[out] <= fpk[out])
    assert np.array_equal(ret[~out], full[~out]) and np.array_equal(peak[~out], fpk[~out])
    assert steps < 0.8 * s0
    r2, p2 = ctrl.returns_of(row0, A, tree, bound=fpk[jp])
    assert np.array_equal(np.isneginf(r2), out | np.isneginf(full)) and np.array_equal(r2[~out], full[~out])
    r3, p3 = two.returns_of(row0, A, tree, bound_plan=jp)
    assert np.array_equal(r3, ret) and np.array_equal(p3, peak)
    child = int(np.flatnonzero(tree[0] >= 0)[0])
    with pytest.raises(ValueError, match="departs from another plan"):
        ctrl.returns_of(row0, A, tree, bound_plan=child)


def test_the_plans_trees_over_two_threads_return_what_one_thread_does():
    """mpc:threads=2 rolls the plans' trees out in two bins in parallel:
    every return and peak of the full candidate set and of a subset equal
    the serial kernel's bit for bit, in as many model steps, and the
    caller's numba thread count is restored; tree_bins puts
    every plan in one bin, after its parent, and balances the bins' steps."""
    env = TerminalEntryEnv(distribution=None)
    one, two = make_agent("mpc", env), make_agent("mpc:threads=2", env)
    assert two.params()["threads"] == 2
    row0, n = one._template(3.0, 700.0)
    A, *tree = one.candidates(n, None)
    import numba
    before = numba.get_num_threads()
    for plans, t in ((A, tree), (A[::3], None)):
        r1, p1 = one.returns_of(row0, plans, t)
        r2, p2 = two.returns_of(row0, plans, t)
        assert np.array_equal(r1, r2) and np.array_equal(p1, p2)
    assert numba.get_num_threads() == before                     # the caller's thread count kept
    assert one.stats["model_steps"] == two.stats["model_steps"]
    parent, start = tree[0], tree[2]
    off, order, work = tree_bins(A, parent, start, 2)
    assert sorted(order) == list(range(len(A)))
    where = np.empty(len(A), dtype=int)
    for k in range(2):
        where[order[off[k]:off[k + 1]]] = k
        assert (np.diff(order[off[k]:off[k + 1]]) > 0).all()           # index order: parents first
    assert all(where[b] == where[parent[b]] for b in range(len(A)) if parent[b] >= 0)
    steps = [(A.shape[1] - start[order[off[k]:off[k + 1]]]).sum() for k in range(2)]
    assert max(steps) < 0.7 * sum(steps)
    assert np.array_equal(work, steps)                                 # each bin's steps in full
    with pytest.raises(ValueError, match="threads='0' is not valid"):
        parse_mpc("threads=0")


def test_a_carrier_outside_the_model_class_is_not_trusted():
    """A full carrier with the empty cabin's inertia (no model load reproduces
    its motion): with the floor test the check never narrows to the estimate
    and the plans are rated at the nominal mass, so it plays what mpc plays;
    trusting every estimate (floor=1) narrows it to the wrong loads."""
    env = TerminalEntryEnv(distribution=None)
    entry = {"speed": 6.8, "swing.amplitude": 0.25, "swing.phase": 1.57, "vehicle.bodies.1.masses.0.mass": 1200}
    cheap = "replan=4,levels=2,switches=2/5/10"
    seen = {}
    for floor in (0.05, 1):
        ctrl = make_agent(f"mpc:mass=auto,loads=auto,floor={floor},{cheap}", env)
        calls = seen[floor] = []
        best_plan = ctrl.best_plan
        ctrl.best_plan = lambda q, i, step, tail, mass=None, loads=None: calls.append((mass, loads)) or best_plan(
            q, i, step, tail, mass, loads)
        seen[floor, "return"] = rollout(ctrl, [entry]).returns[0]
    assert all(c == (ctrl.model_mass, None) for c in seen[0.05])
    assert any(loads is not None and max(loads) < 1200 for _, loads in seen[1])
    assert seen[0.05, "return"] == rollout(make_agent(f"mpc:{cheap}", env), [entry]).returns[0]


# ---------------------------------------------------------------- oracle
def test_bang_bang_schedules_switch_in_the_window():
    core = C.EnvCore(distribution=None)
    prob = O.ScheduleProblem(core, suite("test")[0])
    w0, w1 = int(prob.window[0]), int(prob.window[-1])
    A = O.bang_bang(prob, np.array([[0.2, 0.25, 0.5], [0.9, 0.5, 0.5], [0.7, 0.1, 0.1]]))
    m = len(prob.window)
    assert set(np.unique(A)) <= {-1.0, 1.0}
    assert np.all(A[0, :w0 + int(0.25 * m)] == -1) and np.all(A[0, w0 + int(0.25 * m):w0 + int(0.5 * m)] == 1)
    assert np.all(A[0, w0 + int(0.5 * m):] == -1)
    assert np.all(A[1] == 1.0) and np.all(A[2] == 1.0)      # two switches at one step cancel


def test_global_search_is_a_warm_start_and_the_oracle_keeps_the_best():
    core = C.EnvCore(distribution=None)
    st = O.OracleSettings(budget_steps=1000, global_steps=3000, warm_specs=())
    res = O.optimize_schedule(core, suite("test")[0], st)
    assert "bang-bang" in res.warm_starts
    assert res.ret >= max(res.warm_starts.values())
    off = O.optimize_schedule(core, suite("test")[0], O.OracleSettings(budget_steps=1000, global_switches=0,
                                                                        warm_specs=()))
    assert "bang-bang" not in off.warm_starts
    assert O.cache_key(core, suite("test")[0], st) != O.cache_key(core, suite("test")[0], O.OracleSettings())


# (episodes file, entry): by how much a trained model is known to beat the
# oracle's schedule there, per results folder ("envelope": the grid)
_KR = "models-plan_values_union2-TerminalEntry-v0_1-kappa_rise_0.5.csv"
ORACLE_BEATEN = {"envelope": {("learned.csv", 29): 0.00161, (_KR, 29): 0.00161}}


def _returns(path):
    with open(path, newline="") as f:
        return {int(r["suite_index"]): float(r["return"]) for r in csv.DictReader(f)}


@pytest.mark.parametrize("folder", [EPISODES, STRONG_EPISODES, GRID_EPISODES], ids=["benchmark", "strong", "grid"])
def test_oracle_at_least_every_controller_on_every_stored_entry(folder):
    """Over the committed episodes of the benchmark and of the strong baselines.
    The oracle starts its search from every baseline (passive sweep, laws,
    scheduled-passive, mpc), so it is at least each of them exactly. The
    trained models are no warm start: against them it is held to its local
    search's resolution, 1e-5 in return (on test, one legacy model is 5e-7
    above it on one entry), three orders below a per-entry difference that
    matters. One known exception, kept to its size: on the grid's entry 29
    the seventh final run's policy finds a schedule 0.0016 better than the
    oracle's local search (counted at the policy's return there, the
    grid's oracle mean rises by 1.6e-5 and the policy's headroom share is
    50.46 % instead of 50.47 %: docs/training.md, "The seventh final run")."""
    if not (folder / "oracle.csv").is_file():
        pytest.skip(f"no stored episodes in {folder}")
    oracle = _returns(folder / "oracle.csv")
    files = sorted(folder.glob("*.csv"))
    assert len(files) >= 4
    known = ORACLE_BEATEN.get(folder.parent.name, {})
    for p in files:
        r = _returns(p)
        tol = 1e-5 if p.name.startswith("models-") or p.name == "learned.csv" else 0.0
        worse = [i for i, v in r.items()
                 if v > oracle[i] + max(tol, known.get((p.name, i), 0.0)) + 1e-9 * max(1.0, abs(v))]
        assert not worse, f"{p.name} beats the oracle on entries {worse[:10]}"


def test_strong_baselines_meet_issue_11():
    """The committed test-suite figures (the envelope's test suite since issue
    12): scheduled-passive with no higher p95 peak; mpc at least half the
    oracle's headroom and never worse than best-passive by more than its
    interval's width. (scheduled-passive's paired interval was above 0 on the
    legacy test suite; on the envelope's it is not: README, "Strong baselines".)"""
    path = ROOT / "benchmarks" / "results" / "strong" / "strong_baselines.json"
    rep = json.loads(path.read_text())
    assert rep["suite"] == "test" and rep["episodes"] == 250
    c = rep["controllers"]
    sp, mpc, bp = c["scheduled-passive"], c["mpc"], c["best-passive"]
    assert sp["peak_force_p95"] <= bp["peak_force_p95"]
    assert mpc["headroom_share"][0] >= 0.5
    assert -mpc["worst_entry_diff"] <= mpc["diff_ci_width"]
    assert not any(rep["oracle_below"].values())


# ---------------------------------------------------------------- breakdown
def test_group_breakdown():
    from terminal_entry.training import groups as G
    from terminal_entry.training.benchmark import Entry
    rng = np.random.default_rng(0)
    n = 60
    rows = [{"suite_index": i, "speed": float(rng.uniform(2, 6)), "carrier_mass": float(rng.uniform(400, 800)),
             "swing.amplitude": float(rng.uniform(0.05, 0.2)), "return": float(rng.normal()),
             "peak_contact_force": float(rng.uniform(1e4, 5e4))} for i in range(n)]
    better = [{**r, "return": r["return"] + 0.1} for r in rows]
    ref = Entry("best-passive", "best-passive", "reference", rows=rows)
    other = Entry("x", "x", "adaptive", rows=better)
    out = G.breakdown([ref, other], ref)
    assert len(out) == 2 * 12
    assert sum(r["entries"] for r in out if r["controller"] == "x") == n
    for r in out:
        if r["entries"] > 1:
            assert r["diff"] == pytest.approx(0.0 if r["controller"] == "best-passive" else 0.1)
    assert "| x |" in G.markdown(out, "best-passive")


# ---------------------------------------------------------------- the figures' script
def test_strong_baselines_script_small(tmp_path):
    SB = benchmark_module("strong_baselines")
    share, lo, hi = SB.headroom_ci(np.array([1.0, 2.0, 0.5]), np.zeros(3), np.array([2.0, 2.0, 1.0]))
    assert share == pytest.approx(3.5 / 5.0) and lo <= share <= hi <= 1.0
    out = tmp_path / "sb"
    assert SB.main(["--suite", "validation", "--episodes", "2", "--mpc", "mpc:replan=10,levels=2,switches=10",
                    "--wrong-load", "", "--no-oracle", "--cost-entries", "1", "--out", str(out)]) == 0
    rep = json.loads((out / "strong_baselines.json").read_text())
    assert set(rep["controllers"]) == {"best-passive", "scheduled-passive", "mpc"}
    assert rep["controllers"]["best-passive"]["diff_best_passive"][0] == 0.0
    c = rep["mpc_cost"]
    assert c["control_steps"] > 0 and c["real_time_factor"] > 0 and c["model_steps_per_control_step"] > 1
    assert (out / "episodes" / "mpc.csv").is_file() and "| mpc |" in (out / "strong_baselines.md").read_text()


def test_load_knowledge_script_small(tmp_path):
    """The diagnosis of what the load is worth to mpc: the known-load spec is
    mpc told the mass and checked under it alone; the script runs the four
    variants on validation and refuses a held-out suite."""
    LK = benchmark_module("load_knowledge")
    assert LK.with_settings("mpc", "mass=auto") == "mpc:mass=auto"
    spec = LK.known_spec("mpc:mass=auto,replan=6", 650.0)
    ctrl = make_agent(spec, TerminalEntryEnv(distribution=None))
    assert not ctrl.auto and ctrl.model_mass == 650.0 and ctrl.carrier_range == (649.5, 650.5)
    assert ctrl.settings["replan"] == 6
    with pytest.raises(SystemExit) as e:
        LK.main(["--suite", "test", "--out", str(tmp_path / "no")])
    assert e.value.code == 2 and not (tmp_path / "no").exists()
    out = tmp_path / "lk"
    assert LK.main(["--episodes", "2", "--mpc", "mpc:replan=10,levels=2,switches=10", "--out", str(out)]) == 0
    rep = json.loads((out / "load_knowledge.json").read_text())
    assert rep["episodes"] == 2 and set(LK.LABELS) <= set(rep)
    assert rep["best-passive"]["vs_best_passive"] == [0.0, 0.0, 0.0]
    for label in LK.LABELS:
        assert np.isfinite(rep[label]["mean_return"]) and rep[label]["max_peak_kN"] > 0
    known = list(csv.DictReader(open(out / "episodes" / "mpc-load-known.csv")))
    assert len(known) == 2


def test_the_committed_check_on_the_estimate_reproduces_on_validation():
    """benchmarks/results/load_knowledge/check_on_estimate (the validation runs
    that chose mpc:mass=auto,loads=auto): the docs' paired figures recompute
    from the committed episodes, and the two shortest entries replay to the
    committed returns."""
    from terminal_entry.training import evaluate as E
    from terminal_entry.training.stats import paired_difference_ci
    res = ROOT / "benchmarks" / "results" / "load_knowledge"

    def returns(path):
        rows = {int(r["suite_index"]): r for r in csv.DictReader(path.open())}
        return rows, np.array([float(rows[i]["return"]) for i in sorted(rows)])

    rows, both = returns(res / "check_on_estimate" / "mpc-mass-auto-loads-auto" / "episodes.csv")
    _, loads = returns(res / "check_on_estimate" / "mpc-loads-auto" / "episodes.csv")
    _, mpc = returns(res / "episodes" / "mpc.csv")
    _, bp = returns(res / "episodes" / "best-passive.csv")
    assert len(rows) == 100
    for a, b, fig in ((both, bp, 0.0530), (both, mpc, 0.0086), (loads, mpc, 0.0050), (both, loads, 0.0036)):
        m, lo, hi = paired_difference_ci(a, b)
        assert m == pytest.approx(fig, abs=5e-5) and lo > 0
    entries = suite("validation")
    for i in sorted(rows, key=lambda i: float(rows[i]["duration"]))[:2]:
        r = E.run_block("mpc:mass=auto,loads=auto", {}, [i], [entries[i]], [E.episode_seed(0, i)])[0]
        assert r["return"] == pytest.approx(float(rows[i]["return"]), rel=1e-9, abs=1e-12)


def test_the_committed_check_outside_the_model_class_reproduces():
    """benchmarks/results/load_knowledge/outside_model_class (validation entries
    whose carrier's inertia does not scale with its mass): the entries are
    the script's, the paired figures recompute from the committed episodes;
    with the trust test the full carriers with the empty cabin's inertia
    play exactly mpc's returns, its worst loss is mpc's (trusting every
    estimate loses 0.17 on one entry), it is above trusting every estimate
    (paired); the shortest entry on which the two differ replays to the
    committed returns."""
    import yaml

    from terminal_entry.training import evaluate as E
    from terminal_entry.training.stats import paired_difference_ci
    OMC = benchmark_module("outside_model_class")
    res = ROOT / "benchmarks" / "results" / "load_knowledge" / "outside_model_class"
    entries = OMC.outside_entries()
    assert yaml.safe_load((res / "entries.yaml").read_text()) == entries
    rep = json.loads((res / "outside_model_class.json").read_text())
    rows = {s: list(csv.DictReader((res / "episodes" / f"{E.slug(s)}.csv").open())) for s in OMC.SPECS}
    ret = {s: np.array([float(r["return"]) for r in rows[s]]) for s in OMC.SPECS}
    for s in OMC.SPECS:
        assert len(ret[s]) == len(entries) == 40
        assert list(paired_difference_ci(ret[s], ret["best-passive"])) == pytest.approx(rep[s]["vs_best_passive"])
    trusted, tested = ret["mpc:mass=auto,loads=auto,floor=1"], ret["mpc:mass=auto,loads=auto"]
    bp, mpc = ret["best-passive"], ret["mpc"]
    assert np.array_equal(tested[:20], mpc[:20])       # the full carriers with the empty inertia: never trusted
    assert (tested - bp).min() >= (mpc - bp).min() > (trusted - bp).min() + 0.1
    assert paired_difference_ci(tested, trusted)[1] > 0
    differ = np.flatnonzero(tested != trusted)
    for i in sorted(differ, key=lambda i: float(rows["mpc"][i]["duration"]))[:1]:
        for s in ("mpc:mass=auto,loads=auto,floor=1", "mpc:mass=auto,loads=auto"):
            r = E.run_block(s, {}, [i], [entries[i]], [E.episode_seed(0, i)])[0]
            assert r["return"] == pytest.approx(ret[s][i], rel=1e-9, abs=1e-12)


def test_the_probe_floors_separate_the_model_class():
    """outside_model_class.floors (what chose floor=0.05): on a fast validation
    entry the floor stays below 0.05 after the first contact step; with the
    empty cabin's inertia under 1200 kg it rises above it."""
    OMC = benchmark_module("outside_model_class")
    env = TerminalEntryEnv(distribution=None)
    fast = max((e for e in suite("validation") if e["swing.amplitude"] > 0.15), key=lambda e: e["speed"])
    f = OMC.floors(fast, env)
    assert len(f) > 2 and max(f[1:]) < 0.05
    outside = {"speed": 6.8, "swing.amplitude": 0.25, "swing.phase": 1.57, "vehicle.bodies.1.masses.0.mass": 1200}
    assert max(OMC.floors(outside, env)) > 0.3


def test_controller_cost_reports_model_steps_and_the_slowest_entry(capsys):
    """benchmarks/controller_cost.py, small: per spec the wall time per
    control step, the real-time factor, the slowest entry's factor (no higher
    than the whole round's), the model's steps per control step (0 for a
    controller without a model) and the decision latency (its 99th
    percentile no higher than its largest, the decisions past their
    deadline counted)."""
    import re
    controller_cost = benchmark_module("controller_cost")
    assert controller_cost.main(["--spec", "best-passive", "--spec", "mpc:levels=2,switches=10",
                                 "--entries", "2", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    rows = {m[0].strip(): [float(x) for x in m[1:]] for m in re.findall(
        r"^\s*(\S+): +([\d.]+) to +[\d.]+ ms per control step, real-time factor +([\d.]+) to +[\d.]+ "
        r"\(slowest entry +([\d.]+) to +[\d.]+\), +(\d+) model steps", out, re.M)}
    assert set(rows) == {"best-passive", "mpc:levels=2,switches=10"}
    for ms, rtf, worst, _ in rows.values():
        assert ms > 0 and 0 < worst <= rtf
    assert rows["best-passive"][3] == 0 and rows["mpc:levels=2,switches=10"][3] > 0
    lat = [tuple(float(x) for x in m) for m in re.findall(
        r"decision latency: 99th percentile +([\d.]+) to +[\d.]+ ms, largest +([\d.]+) to +[\d.]+ ms "
        r"\(control period (\d+) ms\), past the deadline of (\d+) ms: (\d+) to (\d+) of (\d+) decisions", out)]
    assert len(lat) == 2 and all(p99 <= top and period == 10 == due for p99, top, period, due, *_ in lat)
    assert all(lo <= hi <= n and n > 0 for *_, lo, hi, n in lat)
    env = controller_cost.E.make_env()          # a decision begun D steps ahead is due D steps later
    assert controller_cost.deadline(make_agent("mpc:delay=2", env), 0.01) == 0.02
    assert controller_cost.deadline(make_agent("best-passive", env), 0.01) == 0.01
    assert lat[1][1] > lat[0][1]                # mpc's replans against best-passive's constant
