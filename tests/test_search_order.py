"""benchmarks/search_order.py: the plan search with its network's order
replaced by orders that learn nothing (issue 12's ablation)."""
import csv
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import benchmark_module

from terminal_entry.training import evaluate as E
from terminal_entry.training.stats import paired_difference_ci

ROOT = Path(__file__).resolve().parents[1]
P = "plans:models/plan_values/TerminalEntry-v0_1/best"
RESULTS = ROOT / "benchmarks" / "results" / "search_order"


@pytest.fixture(scope="module")
def SO():
    return benchmark_module("search_order")


def _fast_entry():
    """The validation entry with the fewest control steps, among the first
    30's with contact under best-passive (the order can matter only there)."""
    entries = E.suite_entries("validation", 30)
    rows = E.run_block("best-passive", {}, list(range(30)), entries, [E.episode_seed(0, i) for i in range(30)])
    steps = np.where(E.column(rows, "contact_time") > 0, E.column(rows, "episode_length"), np.inf)
    i = int(np.argmin(steps))
    return i, entries[i]


def test_the_orders_rate_as_documented(SO):
    env = E.make_env({})
    ctrl = SO.Ordered(f"{P},search=16", "list")(env)
    r = ctrl.rate(None, 0, 500.0, obs=np.zeros(16))
    assert list(np.argsort(-r, kind="stable")) == list(range(ctrl.policy.nb))
    x, y = np.linspace(0, 1, 16), np.linspace(1, 2, 16)
    a = SO.Ordered(f"{P},search=16", "random", 0)(env)
    b = SO.Ordered(f"{P},search=16", "random", 1)(env)
    assert np.array_equal(a.rate(None, 0, 500.0, obs=x), a.rate(None, 0, 500.0, obs=x))   # the state names it
    assert not np.array_equal(a.rate(None, 0, 500.0, obs=x), a.rate(None, 0, 500.0, obs=y))
    assert not np.array_equal(a.rate(None, 0, 500.0, obs=x), b.rate(None, 0, 500.0, obs=x))
    with pytest.raises(ValueError, match="order="):
        SO.Ordered(P, "best")
    with pytest.raises(ValueError, match="not a plan search"):
        SO.Ordered("best-passive", "list")(env)


def test_with_every_plan_searched_and_no_budget_the_order_changes_nothing(SO):
    """The control: where every plan is rated the order cannot matter, so
    the ablation's factory changes the search's order and nothing else (the
    same return bit for bit); under a small budget it does change it."""
    i, entry = _fast_entry()
    seed = [E.episode_seed(0, i)]

    def ret(spec):
        return E.run_block(spec, {}, [i], [entry], seed)[0]["return"]

    full = f"{P},search=78,coarse=2,etd=1"
    base = ret(full)
    assert ret(SO.Ordered(full, "list")) == base
    assert ret(SO.Ordered(full, "random", 0)) == base
    tight = f"{P},search=16,coarse=2,etd=1,budget=300"
    assert {ret(tight), ret(SO.Ordered(tight, "list")), ret(SO.Ordered(tight, "random", 0))} != {ret(tight)}


def test_a_held_out_suite_is_refused(SO, capsys):
    with pytest.raises(SystemExit) as e:
        SO.main(["--suite", "test"])
    assert e.value.code == 2 and "held-out" in capsys.readouterr().err


@pytest.mark.parametrize("folder", sorted(p.name for p in RESULTS.iterdir() if p.is_dir()))
def test_the_committed_ablation_is_its_returns(SO, folder):
    """Each committed search_order.json's figures recomputed from its
    returns.csv: every controller's paired difference to best-passive and
    the network's to each ablation; and what docs/training.md states of
    them: the network's order above every order that learns nothing, by
    less than 0.01."""
    rep = json.loads((RESULTS / folder / "search_order.json").read_text())
    assert E.slug(rep["spec"].partition(",")[2]) == folder
    with open(RESULTS / folder / "returns.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == rep["entries"] == 100 and rep["suite"] == "validation"
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "index"}
    ref = col["best-passive"]
    for k, s in rep["controllers"].items():
        assert np.allclose(s["vs_best_passive"], paired_difference_ci(col[k], ref), atol=1e-8)
    for k, v in rep["network_vs"].items():
        assert np.allclose(v, paired_difference_ci(col["network"], col[k]), atol=1e-8)
    assert all(0 < v[0] < 0.01 for k, v in rep["network_vs"].items() if k != SO.CEILING)
