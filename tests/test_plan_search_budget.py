"""The plan search's work budget (``budget=S``) and its replans computed over
``delay=D`` control steps: what makes its decision latency bounded."""
from __future__ import annotations

import numpy as np
import pytest

from terminal_entry.agents import make_agent
from terminal_entry.agents import mpc as M
from terminal_entry.agents.rollout import rollout
from terminal_entry.envs import core as C
from terminal_entry.training.evaluate import make_env, suite_entries

SEARCH = "plans:models/plan_values/TerminalEntry-v0_1/best,search=16,coarse=2,etd=1"


def _row_in_window(ctrl, entry, steps=30):
    env = make_env()
    obs, _ = env.reset(options=entry)
    st = None
    for _ in range(steps):
        a, st = ctrl.predict(obs, state=st)
        obs, *_ = env.step(a)
    q = ctrl.view(obs.reshape(1, -1))
    return ctrl.model_row(q, 0, steps)


@pytest.mark.parametrize("threads", [1, 2])
def test_a_budget_bounds_the_model_steps_and_rates_what_it_reaches_exactly(threads):
    """returns_of(budget=S) takes at most S model steps; every plan it rates
    has the return and peak of the unbounded rollout bit for bit, the rest
    are unrated (-inf, peak inf: they cannot pass any test); budget 0 rates
    none, twice what all take rates all (on two threads each tree's bin gets
    an equal share)."""
    ctrl = make_agent(f"mpc:mass=auto,loads=auto,threads={threads}", make_env())
    row, n = _row_in_window(ctrl, suite_entries("validation")[3])
    A, *tree = ctrl.candidates(n - 30, None)
    full, fpk = ctrl.returns_of(row, A, tree)
    total = ctrl.last_steps
    for budget in (0, total // 7, total // 2, 2 * total):
        ret, peak = ctrl.returns_of(row, A, tree, budget=budget)
        assert ctrl.last_steps <= budget
        rated = np.isfinite(peak)
        assert np.array_equal(ret[rated], full[rated]) and np.array_equal(peak[rated], fpk[rated])
        assert np.all(ret[~rated] == -np.inf)
        if budget == 0:
            assert not rated.any()
        elif budget == 2 * total:
            assert rated.all() and ctrl.last_steps == total
        else:
            assert 0 < rated.sum() < len(A)


def test_on_two_threads_the_budget_goes_where_the_work_is():
    """The budget left after best-passive's plan is shared between the
    threads' bins in proportion to their planned steps: one plan checked
    beside best-passive's (one bin empty) gets all of it, so two threads
    rate it under exactly the budgets one thread does (an equal share gave
    it half); and under a budget the trees go to the bins in the plans'
    order, every tree in one bin."""
    one, two = (make_agent(f"mpc:mass=auto,loads=auto,threads={t}", make_env()) for t in (1, 2))
    row, n = _row_in_window(one, suite_entries("validation")[3])
    A, parent, _, start, *_ = one.candidates(n - 30, None)
    jp = one.passive_plan
    sub = A[[jp, len(A) - 1]]
    one.returns_of(row, sub[:1])
    first = one.last_steps
    one.returns_of(row, sub, bound_plan=0)
    need = one.last_steps
    assert need > first
    for budget in (first, (first + need) // 2, need - 1, need):
        r1, p1 = one.returns_of(row, sub, bound_plan=0, budget=budget)
        r2, p2 = two.returns_of(row, sub, bound_plan=0, budget=budget)
        assert np.array_equal(r1, r2) and np.array_equal(p1, p2)
        assert np.isfinite(p1[1]) == (budget == need)          # rated (a finite peak) only with all it needs
    off, order, _ = M.tree_bins(A, parent, start, 2, in_order=True)
    assert sorted(order) == list(range(len(A)))
    bins = [order[off[k]:off[k + 1]] for k in range(2)]
    roots = [b[parent[b] < 0] for b in bins]
    assert all(len(r) for r in roots)
    assert sorted(r[0] for r in roots) == [0, 1]     # the first two trees of the order, one in each bin


def _replan_steps(ctrl):
    """Model steps taken in each best_plan call of ``ctrl`` (a list it fills)."""
    out = []
    inner = ctrl.best_plan

    def best_plan(*a, **k):
        s0 = ctrl.stats["model_steps"]
        got = inner(*a, **k)
        out.append(ctrl.stats["model_steps"] - s0)
        return got
    ctrl.best_plan = best_plan
    return out


MPC_AUTO = "mpc:mass=auto,loads=auto,coarse=2,etd=1"


@pytest.mark.parametrize("spec", [SEARCH, MPC_AUTO])
def test_each_replan_stays_within_its_budget_and_a_large_one_changes_nothing(spec):
    """On the slowest validation entry (1.99 m/s, 937 kg: the longest
    rollouts) no replan takes more model steps than its budget (plus the
    D steps of its prediction under each load), the budget binds, and a
    budget no replan reaches plays the unbudgeted controller's actions step
    for step: the plan search's (it rolls the plan in force out before the
    network's order: the order changes no rating) and mpc's own (its
    candidate list after best-passive's and the plan in force)."""
    entry = suite_entries("validation")[60]
    budget, delay = 700, 2
    ctrl = make_agent(f"{spec},budget={budget},delay={delay}", make_env())
    steps = _replan_steps(ctrl)
    rollout(ctrl, [entry], chunk=1)
    assert steps and max(steps) <= budget + delay * 4
    assert max(steps) > budget // 2                      # the budget is what binds here
    free, big = (make_agent(s, make_env()) for s in (spec, f"{spec},budget=100000000"))
    a, b = (rollout(c, [entry], chunk=1, record=True) for c in (free, big))
    assert np.array_equal(a.actions[0], b.actions[0])


def _obs_and_plans(ctrl, entry):
    """The observations of an episode played by ``ctrl`` and, per step, the
    step the plan in force was adopted at."""
    env = make_env()
    obs, _ = env.reset(options=entry)
    st, seq, k0 = None, [], []
    while True:
        seq.append(obs.copy())
        a, st = ctrl.predict(obs, state=st)
        k0.append(int(st[0, M.S_PLAN0]))
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            return seq, k0


def _actions(ctrl, seq):
    """(commands, the plan in force after the last step) of ``ctrl`` fed ``seq``."""
    st, out = None, []
    for obs in seq:
        a, st = ctrl.predict(obs, state=st)
        out.append(float(a[0]))
    return np.array(out), st[0, M.S_PLAN:M.S_PLAN + 100].copy()


def _swing_more(obs):
    """The hanger's observed angle and rate made larger (by 0.3 of their scales)."""
    for name in ("phi_1", "dphi_1"):
        obs[C.FULL_NAMES.index(name)] += 0.3


@pytest.mark.parametrize("delay", [1, 2, 4])
def test_a_delayed_replan_uses_nothing_observed_after_it_began(delay):
    """With delay=D the plan adopted at step k was computed at step k - D
    from the model's prediction: the observations of steps k - D + 1 .. k
    (here a larger swing of the hanger) change none of the commands up to
    and including step k."""
    spec = f"{SEARCH},delay={delay}"
    entry = suite_entries("validation")[10]         # where that change moves the plans (the test below)
    seq, k0 = _obs_and_plans(make_agent(spec, make_env()), entry)
    adopted = sorted({k for k in k0 if k >= 0})
    assert len(adopted) > 5
    base, _ = _actions(make_agent(spec, make_env()), seq)
    for k in adopted[2:5]:
        alt = [o.copy() for o in seq]
        for j in range(k - delay + 1, k + 1):
            _swing_more(alt[j])
        got, plan = _actions(make_agent(spec, make_env()), alt[:k + 1])
        assert np.array_equal(got, base[:k + 1])
        assert np.array_equal(plan, _actions(make_agent(spec, make_env()), seq[:k + 1])[1])


def test_without_a_delay_the_same_change_moves_a_command():
    """The control of the test above: with delay=0 the plan adopted at step k
    is computed from step k's observation, and the same change of it moves
    the plan adopted there (on this entry: at every one of them)."""
    entry = suite_entries("validation")[10]         # where that change moves the plans (the test below)
    seq, k0 = _obs_and_plans(make_agent(SEARCH, make_env()), entry)
    moved = 0
    for k in sorted({k for k in k0 if k >= 0})[2:5]:
        alt = [o.copy() for o in seq]
        _swing_more(alt[k])
        plans = [_actions(make_agent(SEARCH, make_env()), x[:k + 1])[1] for x in (seq, alt)]
        moved += int(not np.array_equal(*plans))
    assert moved == 3


def test_delay_and_budget_are_checked_where_they_enter():
    env = make_env()
    with pytest.raises(ValueError, match="delay=5 is longer than replan=4"):
        make_agent(f"{SEARCH},delay=5", env)
    with pytest.raises(ValueError, match="delay=5 is longer than replan=4"):
        make_agent("mpc:delay=5", env)
    assert make_agent("mpc:delay=4,replan=8", env).settings["delay"] == 4
    with pytest.raises(ValueError, match="budget='-1' is not valid"):
        make_agent(f"{SEARCH},budget=-1", env)
    with pytest.raises(ValueError, match="give search=K too"):
        make_agent("plans:models/plan_values/TerminalEntry-v0_1/best,budget=100", env)
    with pytest.raises(ValueError, match="budget='-1' is not valid"):
        make_agent(f"{MPC_AUTO},budget=-1", env)
    for spec in (SEARCH, MPC_AUTO):
        p = make_agent(f"{spec},budget=900,delay=2", env).params()
        assert p["budget"] == 900 and p["delay"] == 2


def test_the_models_rows_are_built_by_the_fast_path_bit_for_bit_and_before_any_replan():
    """mpc's model rows at reset come from the environment's fast path for
    drawn entries (about 0.03 ms instead of 1.2 ms each): the packed arrays
    are the general path's bit for bit at every load of the estimate's grid;
    and an entry's first step builds them all, so no replan does."""
    ctrl = make_agent("mpc:mass=auto,loads=auto,coarse=2,etd=1", make_env())
    for speed in (1.3, 6.9):
        for m in ctrl.mass_grid:
            over = {**ctrl.overrides(m), "speed": speed}
            slow = ctrl.core.entry(ctrl.core.scenario({}, over))
            fast = ctrl.core.prepare(over, None)[:3]
            assert all(np.array_equal(a, b) for a, b in zip(slow, fast))
    env = make_env()
    obs, _ = env.reset(options=suite_entries("validation")[60])
    ctrl._templates.clear()
    ctrl.predict(obs)
    speed = float(ctrl.view(obs.reshape(1, -1)).speed[0])
    assert {m for s, m in ctrl._templates if s == speed} >= set(ctrl.mass_grid)
