"""benchmarks/strict_top_entries.py: the privileged per-entry flag it bounds."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import benchmark_module
from terminal_entry.training import groups as G

S = benchmark_module("strict_top_entries")


def _suite(n=96, seed=0):
    rng = np.random.default_rng(seed)
    return [{"suite_index": i, "seed": 0, "speed": float(rng.uniform(1, 7)),
             "carrier_mass": float(rng.uniform(400, 1200)), "swing.amplitude": float(rng.uniform(0, 0.25)),
             "return": float(rng.normal(-0.6, 0.3)), "peak_contact_force": float(rng.uniform(1e4, 6e4))}
            for i in range(n)]


def test_strict_play_on_each_groups_top_entries_keeps_every_groups_p95():
    """A policy that gains everywhere but raises every peak by 1 % fails all
    12 groups' p95; played strict (best-passive's peaks, no gain) on each
    group's three highest entries it fails none, keeping its gain elsewhere."""
    ref = _suite()
    policy = [{**r, "return": r["return"] + 0.01, "peak_contact_force": r["peak_contact_force"] * 1.01} for r in ref]
    strict = [dict(r) for r in ref]
    flag = S.top_of_groups(ref, 3)
    gi = G.group_index(ref, G.group_edges(ref))
    for g in set(gi):
        members = [i for i, x in enumerate(gi) if x == g]
        peaks = sorted((ref[i]["peak_contact_force"] for i in members), reverse=True)
        assert sorted(ref[i]["peak_contact_force"] for i in members if flag[i])[::-1] == peaks[:3]
    rows = S.composite(policy, strict, flag)
    assert all((r is not p) and r == (s if f else p) for r, p, s, f in zip(rows, policy, strict, flag))
    before, after = S.judge(policy, ref, "policy"), S.judge(rows, ref, "composite")
    assert len(before["groups_higher_p95"]) == 12 and after["groups_higher_p95"] == []
    assert after["vs_best_passive"][0] == pytest.approx(0.01 * (1 - flag.mean())) and after["groups_below_0"] == 0


def test_runs_of_other_entries_and_the_held_out_suites_are_refused():
    ref = _suite(8)
    with pytest.raises(ValueError, match="suite index 3"):
        S.composite(ref, [{**r, "seed": 1} if r["suite_index"] == 3 else r for r in ref], np.zeros(8, bool))
    for suite in ("test", "envelope"):
        with pytest.raises(SystemExit) as e:
            S.main(["--suite", suite])
        assert e.value.code == 2
