"""Issue 12's verdict (benchmarks/envelope_verdict.py) and the validation-only
selection rule (benchmarks/select_policy.py), on synthetic episodes."""
from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import envelope_verdict as V  # noqa: E402
import select_policy as SP  # noqa: E402

FIELDS = ("suite_index", "speed", "carrier_mass", "swing.amplitude", "return", "peak_contact_force")


def _suite(n=96, seed=0):
    rng = np.random.default_rng(seed)
    return [{"suite_index": i, "speed": float(rng.uniform(1, 7)), "carrier_mass": float(rng.uniform(400, 1200)),
             "swing.amplitude": float(rng.uniform(0, 0.25)), "return": float(rng.normal(-0.6, 0.3)),
             "peak_contact_force": float(rng.uniform(1e4, 6e4))} for i in range(n)]


def _write(folder: Path, label: str, rows):
    (folder / "episodes").mkdir(parents=True, exist_ok=True)
    with open(folder / "episodes" / f"{V.slug(label)}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, FIELDS)
        w.writeheader()
        w.writerows(rows)


def _bench(folder: Path, policy_gain, policy_peak=1.0, seed=0):
    """best-passive and the laws at the base; the oracle 0.1 above; the policy
    ``policy_gain`` (per entry) above with peaks scaled by ``policy_peak``."""
    base = _suite(seed=seed)
    _write(folder, V.REFERENCE, base)
    for law in V.LAWS + (V.SCHEDULED,):
        _write(folder, law, [{**r, "return": r["return"] - 0.001} for r in base])
    _write(folder, V.ORACLE, [{**r, "return": r["return"] + 0.1} for r in base])
    gain = np.broadcast_to(policy_gain, (len(base),))
    _write(folder, "learned", [{**r, "return": r["return"] + g, "peak_contact_force": r["peak_contact_force"]
                                * policy_peak} for r, g in zip(base, gain)])
    return folder


def test_a_policy_that_meets_every_criterion(tmp_path):
    _bench(tmp_path / "t", 0.06, policy_peak=0.99)
    j = V.judge({lab: V.read_episodes(tmp_path / "t", lab)
                 for lab in ("learned", V.REFERENCE, V.SCHEDULED, V.ORACLE, *V.LAWS)}, "learned")
    assert j["all_met"], j["criteria"]
    assert j["headroom_share"]["share"] == pytest.approx(0.6)
    assert len(j["groups"]) == 12 and sum(g["entries"] for g in j["groups"]) == 96
    assert j["best_classical_law"] in V.LAWS


def test_each_criterion_can_fail(tmp_path):
    # too little headroom: the intervals hold, the 50 % does not
    _bench(tmp_path / "a", 0.02, policy_peak=0.99)
    # a higher load: the mean is better, the p95 peak in the groups is not
    _bench(tmp_path / "b", 0.06, policy_peak=1.05)
    # better on average, clearly worse in the slow third of the envelope
    rows = _suite()
    gain = np.array([0.12 if r["speed"] > 3 else -0.05 for r in rows])
    _bench(tmp_path / "c", gain, policy_peak=0.99)
    res = {k: V.judge({lab: V.read_episodes(tmp_path / k, lab)
                       for lab in ("learned", V.REFERENCE, V.SCHEDULED, V.ORACLE, *V.LAWS)}, "learned")
           for k in "abc"}
    assert not res["a"]["criteria"]["headroom_at_least_50pct"] and res["a"]["criteria"][
        "interval_above_0_vs_best_passive"]
    assert not res["b"]["criteria"]["every_group_p95_peak_not_higher"]
    assert res["c"]["criteria"]["interval_above_0_vs_best_passive"]
    assert not res["c"]["criteria"]["no_group_interval_below_0"]
    assert not any(r["all_met"] for r in res.values())


def test_the_group_criteria_flag_the_one_group_whose_largest_peak_rises():
    """What the selection shows on validation and the verdict judges held
    out (``training.groups.versus_reference``): raise the largest peak of one
    group and only that group's p95 is higher; lose in one group and only
    that group's interval is below 0."""
    from terminal_entry.training import groups as G
    base = _suite()
    gi = G.group_index(base, G.group_edges(base))
    g0 = gi[0]
    g1 = next(g for g in gi if g != g0)
    members = [i for i, g in enumerate(gi) if g == g0]
    top = max(members, key=lambda i: base[i]["peak_contact_force"])
    rows = [{**r, "peak_contact_force": r["peak_contact_force"] * (1.01 if i == top else 0.99),
             "return": r["return"] + (-0.05 if g == g1 else 0.01)}
            for i, (r, g) in enumerate(zip(base, gi))]
    groups = G.versus_reference(rows, base)
    assert sum(x["entries"] for x in groups) == len(base)
    assert [not x["peak_ok"] for x in groups].count(True) == 1
    assert sum(not x["not_below_0"] for x in groups) == 1


@pytest.mark.parametrize("scale,ok", [(1 + 1e-15, True), (1 + 1e-6, False)])
def test_a_peak_equal_to_best_passives_up_to_rounding_is_not_higher(tmp_path, scale, ok):
    """A group's p95 peak that is best-passive's but for the last bits (the
    same entry played by two versions of the code) is no higher; one 1e-6
    above (60 mN at 60 kN) is."""
    _bench(tmp_path / "t", 0.06, policy_peak=scale)
    j = V.judge({lab: V.read_episodes(tmp_path / "t", lab)
                 for lab in ("learned", V.REFERENCE, V.SCHEDULED, V.ORACLE, *V.LAWS)}, "learned")
    assert j["criteria"]["every_group_p95_peak_not_higher"] is ok


def test_the_script_writes_its_report_and_refuses_missing_runs(tmp_path, capsys):
    _bench(tmp_path / "t", 0.06, policy_peak=0.99)
    _bench(tmp_path / "e", 0.01, seed=1)
    assert V.main(["--suite", f"test={tmp_path / 't'}", "--suite", f"envelope={tmp_path / 'e'}", "--compare", "",
                   "--out", str(tmp_path / "v")]) == 0
    rep = json.loads((tmp_path / "v" / "verdict.json").read_text())
    assert rep["suites"]["test"]["learned"]["all_met"] and not rep["suites"]["envelope"]["learned"]["all_met"]
    assert "## `envelope` (96 entries)" in (tmp_path / "v" / "verdict.md").read_text()
    assert V.main(["--suite", f"test={tmp_path / 'nonesuch'}", "--out", str(tmp_path / "w")]) == 2
    assert V.main(["--suite", "no-equals-sign", "--out", str(tmp_path / "w")]) == 2
    capsys.readouterr()


def test_a_compared_controller_the_benchmark_could_not_run_is_named_not_judged(tmp_path, capsys):
    """A --compare label that the suite's benchmark.json lists with an error
    (the shield around a policy with memory) is reported with its reason;
    one with no episodes and no such record is still refused."""
    _bench(tmp_path / "t", 0.06, policy_peak=0.99)
    why = "failed to load: shield:learned: agent 'shield': plans keeps a memory"
    (tmp_path / "t" / "benchmark.json").write_text(json.dumps({"controllers": [
        {"label": "shield:learned", "error": why}, {"label": "learned", "error": None}]}))
    assert V.main(["--suite", f"test={tmp_path / 't'}", "--compare", "shield:learned",
                   "--out", str(tmp_path / "v")]) == 0
    rep = json.loads((tmp_path / "v" / "verdict.json").read_text())
    assert rep["not_judged"] == {"test": {"shield:learned": why}}
    assert list(rep["suites"]["test"]) == ["learned"] and rep["suites"]["test"]["learned"]["all_met"]
    assert f"Not judged: `shield:learned`, which the benchmark could not run ({why})." in \
        (tmp_path / "v" / "verdict.md").read_text()
    assert V.main(["--suite", f"test={tmp_path / 't'}", "--compare", "mpc", "--out", str(tmp_path / "w")]) == 2
    assert "no episodes of 'mpc'" in capsys.readouterr().err


def test_selection_prefers_the_best_policy_that_does_not_raise_the_load():
    groups = {"groups_higher_p95": 0, "groups_below_0": 0}
    scores = {"a": {"mean_return": -0.60, "peak_p95": 51e3, **groups},
              "b": {"mean_return": -0.62, "peak_p95": 49e3, **groups},
              "c": {"mean_return": -0.63, "peak_p95": 48e3, **groups}}
    assert SP.choose(scores, 50e3) == ("b", True)
    assert SP.choose(scores, 47e3) == ("a", False)        # none eligible: the best, flagged
    # issue 12's group criteria on validation: a group above best-passive's p95 or below 0 bars a policy
    scores["b"]["groups_higher_p95"] = 1
    assert SP.choose(scores, 50e3) == ("c", True)
    scores["c"]["groups_below_0"] = 1
    assert SP.choose(scores, 50e3) == ("b", False)        # none meets them all: the suite-wide p95 rule, flagged


def test_an_added_controller_is_judged_beside_a_finished_run_on_the_same_entries(tmp_path, capsys):
    """--suite NAME=ADDED:RUN: a controller evaluated after the benchmark (its
    episodes alone in ADDED) is judged against the run's; episodes of other
    entries are refused."""
    _bench(tmp_path / "run", 0.01)
    base = _suite()
    _write(tmp_path / "added", "shield:x", [{**r, "return": r["return"] + 0.06} for r in base])
    assert V.main(["--policy", "shield:x", "--compare", "learned", "--suite",
                   f"test={tmp_path / 'added'}:{tmp_path / 'run'}", "--out", str(tmp_path / "v")]) == 0
    rep = json.loads((tmp_path / "v" / "verdict.json").read_text())["suites"]["test"]
    assert rep["shield:x"]["headroom_share"]["share"] == pytest.approx(0.6)
    assert rep["learned"]["headroom_share"]["share"] == pytest.approx(0.1)
    # the same indices, another draw: not the same entries
    _write(tmp_path / "other", "shield:x", _suite(seed=5))
    capsys.readouterr()
    assert V.main(["--policy", "shield:x", "--compare", "", "--suite", f"test={tmp_path / 'other'}:{tmp_path / 'run'}",
                   "--out", str(tmp_path / "w")]) == 2
    err = capsys.readouterr().err
    assert "shield:x: not the same entries" in err and len(err.strip().splitlines()) == 1


ALL_CRITERIA = ["interval_above_0_vs_best_passive", "interval_above_0_vs_scheduled_passive",
                "interval_above_0_vs_best_classical_law", "headroom_at_least_50pct", "no_group_interval_below_0",
                "every_group_p95_peak_not_higher"]


@pytest.mark.parametrize("spec, compare, shares, unmet", [
    ("shield[loads=auto]:learned", "shield:learned,learned,mpc,scheduled-passive", (0.36, 0.37),
     ["headroom_at_least_50pct"]),
    ("mpc:mass=auto,loads=auto", "shield[loads=auto]:learned,shield:learned,learned,mpc,scheduled-passive",
     (0.64, 0.67), []),
    ("plans:models/plan_values/TerminalEntry-v0_0/best",
     "shield[loads=auto]:learned,shield:learned,learned,mpc,scheduled-passive", (0.39, 0.11),
     (["headroom_at_least_50pct", "every_group_p95_peak_not_higher"], ALL_CRITERIA)),
    ("plans:models/plan_values/TerminalEntry-v0_1/best",
     "shield[loads=auto]:learned,shield:learned,learned,mpc,scheduled-passive", (0.42, 0.24),
     (["headroom_at_least_50pct", "every_group_p95_peak_not_higher"], ALL_CRITERIA[3:])),
    ("shield[loads=auto]:plans:models/plan_values/TerminalEntry-v0_0/best",
     "shield[loads=auto]:learned,shield:learned,learned,mpc,scheduled-passive", (0.49, 0.43),
     ["headroom_at_least_50pct"]),
    ("plans:models/plan_values/TerminalEntry-v0_1/best,search=16",
     "shield[loads=auto]:plans:models/plan_values/TerminalEntry-v0_0/best,plans:models/plan_values/TerminalEntry-v0_1/best,"
     "learned,mpc,scheduled-passive", (0.64, 0.63), []),
    ("plans:models/plan_values/TerminalEntry-v0_1/best,search=16,coarse=2",
     "plans:models/plan_values/TerminalEntry-v0_1/best,learned,mpc,scheduled-passive", (0.64, 0.63), []),
])
def test_the_committed_added_verdicts_recompute_from_the_committed_episodes(tmp_path, capsys, spec, compare,
                                                                            shares, unmet):
    """benchmarks/results/added (held_out_addition.sh for the README's two
    additions) judged again from the committed episodes: the figures the
    README states; shield[loads=auto]:learned meets every criterion but the
    50 %, mpc:mass=auto,loads=auto every one."""
    from terminal_entry.training.evaluate import slug
    res = ROOT / "benchmarks" / "results"
    assert V.main(["--policy", spec, "--compare", compare,
                   "--suite", f"test={res / 'added' / 'test'}:{res}",
                   "--suite", f"envelope={res / 'added' / 'envelope'}:{res / 'envelope'}",
                   "--out", str(tmp_path / "v")]) == 0
    capsys.readouterr()
    new = json.loads((tmp_path / "v" / "verdict.json").read_text())["suites"]
    old = json.loads((res / "added" / "verdict" / slug(spec) / "verdict.json").read_text())["suites"]
    for suite, share in zip(("test", "envelope"), shares):
        j = new[suite][spec]
        assert j == old[suite][spec]
        assert j["headroom_share"]["share"] == pytest.approx(share, abs=0.005)
        want = unmet[("test", "envelope").index(suite)] if isinstance(unmet, tuple) else unmet
        assert [k for k, ok in j["criteria"].items() if not ok] == want


def test_the_paired_difference_to_another_controller_is_in_the_verdict(tmp_path, capsys):
    """--paired LABEL (one label, settings with commas kept): the policy's
    paired difference to that controller on each suite, as the committed
    verdict of the plan search holds it (level with mpc:mass=auto,loads=auto
    on test, below it on the grid)."""
    res = ROOT / "benchmarks" / "results"
    spec, other = "plans:models/plan_values/TerminalEntry-v0_1/best,search=16", "mpc:mass=auto,loads=auto"
    assert V.main(["--policy", spec, "--compare", "mpc", "--paired", other,
                   "--suite", f"test={res / 'added' / 'test'}:{res}",
                   "--suite", f"envelope={res / 'added' / 'envelope'}:{res / 'envelope'}",
                   "--out", str(tmp_path / "v")]) == 0
    assert f"against `{other}`, paired" in capsys.readouterr().out
    new = json.loads((tmp_path / "v" / "verdict.json").read_text())["paired"]
    old = json.loads((res / "added" / "verdict" / "plans-models-plan_values-TerminalEntry-v0_1-best-search-16" /
                      "verdict.json").read_text())["paired"]
    assert new == old
    test, grid = new["test"][other], new["envelope"][other]
    assert test["ci_low"] < 0 < test["ci_high"] and test["equal_entries"] == 131 and test["entries"] == 250
    assert grid["ci_high"] < 0 and grid["diff"] == pytest.approx(-0.0053, abs=5e-5)



_SEARCH = "plans:models/plan_values/TerminalEntry-v0_1/best,search=16"


def _added_verdict(tmp_path, capsys, spec, paired):
    """(recomputed, committed) verdict.json of the held-out addition ``spec``,
    against mpc, with the ``paired`` labels."""
    res = ROOT / "benchmarks" / "results"
    assert V.main(["--policy", spec, "--compare", "mpc", *[x for p in paired for x in ("--paired", p)],
                   "--suite", f"test={res / 'added' / 'test'}:{res}",
                   "--suite", f"envelope={res / 'added' / 'envelope'}:{res / 'envelope'}",
                   "--out", str(tmp_path / "v")]) == 0
    capsys.readouterr()
    return (json.loads((tmp_path / "v" / "verdict.json").read_text()),
            json.loads((res / "added" / "verdict" / V.slug(spec) / "verdict.json").read_text()))


@pytest.mark.parametrize("spec, fine, equal, within", [
    (f"{_SEARCH},coarse=2", _SEARCH, {"test": 217, "envelope": 81}, 1.5e-4),
    (f"{_SEARCH},coarse=2,etd=1", f"{_SEARCH},coarse=2", {"test": 208, "envelope": 88}, 5e-4),
])
def test_the_cheaper_model_searches_are_paired_level_with_the_search_before(tmp_path, capsys, spec, fine, equal,
                                                                             within):
    """plans:...,search=16,coarse=2 against the same search on the plant's
    steps, and ...,coarse=2,etd=1 against ...,coarse=2 (each with two
    --paired labels, the other mpc:mass=auto,loads=auto), recomputed from
    the committed episodes as each committed verdict holds it: the same
    return on most entries, a mean difference within ``within`` on either
    suite, and every criterion met on both."""
    rep, old = _added_verdict(tmp_path, capsys, spec, [fine, "mpc:mass=auto,loads=auto"])
    assert rep["paired"] == old["paired"]
    for suite in ("test", "envelope"):
        x = rep["paired"][suite][fine]
        assert x["equal_entries"] == equal[suite] and abs(x["diff"]) < within and x["ci_low"] > -3e-4
        assert rep["suites"][suite][spec]["all_met"] and old["suites"][suite][spec]["all_met"]


def test_the_search_with_a_bounded_latency_meets_every_criterion_on_both_suites(tmp_path, capsys):
    """plans:...,search=16,coarse=2,etd=1,delay=2,budget=1200 (each replan
    capped at 1200 model steps and started two control steps ahead),
    recomputed from the committed episodes as its committed verdict holds
    it: every criterion met on test and on the grid; paired against the
    same search without the cap or the delay, level on test and 0.0073
    below it on the grid."""
    spec = f"{_SEARCH},coarse=2,etd=1,delay=2,budget=1200"
    before = f"{_SEARCH},coarse=2,etd=1"
    rep, old = _added_verdict(tmp_path, capsys, spec, [before])
    for suite in ("test", "envelope"):
        assert rep["paired"][suite][before] == old["paired"][suite][before]
        assert rep["suites"][suite][spec]["all_met"] and old["suites"][suite][spec]["all_met"]
    t, g = rep["paired"]["test"][before], rep["paired"]["envelope"][before]
    assert t["ci_low"] < 0 < t["ci_high"] and t["equal_entries"] == 150
    assert g["ci_high"] < 0 and g["diff"] == pytest.approx(-0.0073, abs=5e-5)


def test_the_final_runs_learned_meets_every_criterion_on_both_suites(tmp_path, capsys):
    """The seventh final run's verdict recomputed from the committed episodes
    (``benchmarks/final_policies.sh``'s last step, with the sixth run's
    policy paired): every criterion met on test and on the grid; the shares,
    the two formerly failing test groups' margins and the cost against the
    sixth run's policy the README states; and the grid's share still at
    least 50 % with the oracle counted at the policy's return where the
    policy beats it (entry 29)."""
    from terminal_entry.training.evaluate import column
    res, sixth = ROOT / "benchmarks" / "results", "models/plan_values_union2/TerminalEntry-v0_1/best"
    assert V.main(["--suite", f"test={res}", "--suite", f"envelope={res / 'envelope'}", "--paired", sixth,
                   "--out", str(tmp_path / "v")]) == 0
    capsys.readouterr()
    rep = json.loads((tmp_path / "v" / "verdict.json").read_text())
    assert rep["suites"] == json.loads((res / "verdict" / "verdict.json").read_text())["suites"]
    for suite, share, cost in (("test", 0.5554, -0.0010), ("envelope", 0.5047, -0.0020)):
        j = rep["suites"][suite]["learned"]
        assert j["all_met"] and j["headroom_share"]["share"] == pytest.approx(share, abs=5e-5)
        assert rep["paired"][suite][sixth]["diff"] == pytest.approx(cost, abs=5e-5)
    margins = sorted(g["peak_p95_bp"] - g["peak_p95"] for g in rep["suites"]["test"]["learned"]["groups"])
    assert margins[0] == pytest.approx(25.8, abs=0.05) and margins[1] == pytest.approx(238.4, abs=0.05)
    r, o, b = (column(V.read_episodes(res / "envelope", lab), "return") for lab in ("learned", "oracle", "best-passive"))
    assert np.flatnonzero(r > o + 1e-5).tolist() == [29]
    assert 0.5 <= (r - b).mean() / (np.maximum(o, r) - b).mean() == pytest.approx(0.5046, abs=5e-5)
