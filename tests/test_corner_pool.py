"""benchmarks/corner_pool.py and corner_iteration.py: the large-swing face
pool of the corner plan-value iteration (issue 12), its committed file, and
the comparison on validation and the train-class corners."""
import json
from pathlib import Path

import pytest
import yaml
from conftest import benchmark_module

from terminal_entry.envs.scenarios import PHASE_STEP, distribution, suite
from terminal_entry.training.evaluate import column, evaluate, suite_entries

POOL = Path(__file__).resolve().parents[1] / "configs" / "plan_values_corner_pool.yaml"
MASS = "vehicle.bodies.1.masses.0.mass"


def test_the_pool_puts_large_swings_at_the_faces_on_train_phases():
    CP = benchmark_module("corner_pool")
    lo, hi = distribution("envelope").carrier_range(400.0)
    pool = CP.corner_pool(200, 0.5, 0.25, 0.4, 0.3, seed=3)
    assert pool == CP.corner_pool(200, 0.5, 0.25, 0.4, 0.3, seed=3)
    assert all(0.125 <= e["swing.amplitude"] <= 0.25 for e in pool)
    fast = sum(e["speed"] == 7.0 for e in pool)
    slow = sum(e["speed"] == 1.0 for e in pool)
    full = sum(e[MASS] == hi for e in pool)
    empty = sum(e[MASS] == lo for e in pool)
    assert 75 <= fast <= 125 and 30 <= slow <= 70 and 55 <= full <= 105 and 35 <= empty <= 85
    none = CP.corner_pool(50, 0.0, 0.0, 0.0, 0.0, seed=3)
    assert sum(e["speed"] in (1.0, 7.0) or e[MASS] in (lo, hi) for e in none) < 3
    grid = {tuple(sorted(e.items())) for e in suite("envelope")}
    for e in pool:
        k = e["swing.phase"] / PHASE_STEP
        assert abs(k - round(k)) < 1e-6 and round(k) % 4 == 0      # the train class of the phase grid
        assert tuple(sorted(e.items())) not in grid


def test_the_committed_pool_is_the_scripts_output(tmp_path):
    """The training input in configs/ is what its header's command writes,
    and it reads as a suite file."""
    CP = benchmark_module("corner_pool")
    head = POOL.read_text().splitlines()[0]
    args = head.split("corner_pool.py ", 1)[1].split()
    CP.main(args + ["--out", str(tmp_path / "pool.yaml")])
    assert (tmp_path / "pool.yaml").read_text() == POOL.read_text()
    assert suite_entries(str(POOL)) == yaml.safe_load(POOL.read_text()) and len(suite_entries(str(POOL))) == 128


def test_the_comparison_pairs_each_spec_with_best_passive_and_learned(tmp_path):
    """benchmarks/corner_iteration.py on the first 3 entries of each suite:
    learned's row is its own evaluation's, a second spec is paired with it,
    and the corners' groups are the gains of their entries."""
    CI = benchmark_module("corner_iteration")
    other = "plans:models/plan_values/TerminalEntry-v0_1/best"
    assert CI.main(["--spec", other, "--episodes", "3", "--workers", "1", "--out", str(tmp_path)]) == 0
    out = json.loads((tmp_path / "comparison.json").read_text())
    assert set(out) == {"validation", "train_corners", "validation_corners"}
    assert list(out["validation"]["rows"]) == ["learned", other, CI.SEARCH]
    own = evaluate("learned", "validation", 3, seed=0)
    ret, ref = column(own["rows"], "return"), column(own["reference_rows"], "return")
    row = out["validation"]["rows"]["learned"]
    assert row["vs_learned"] is None and row["mean_return"] == pytest.approx(ret.mean(), abs=1e-12)
    assert row["vs_best_passive"][0] == pytest.approx((ret - ref).mean(), abs=1e-12)
    assert len(out["validation"]["rows"][other]["vs_learned"]) == 3
    corners = evaluate("learned", str(POOL.parents[1] / CI.CORNERS), 3, seed=0)
    gain = column(corners["rows"], "return") - column(corners["reference_rows"], "return")
    g = out["train_corners"]["rows"]["learned"]["corners"]
    assert g == {"7 m/s, 1200 kg": [pytest.approx(gain[0], abs=1e-12), 1]}      # entries 1, 2: no swing
    assert "7 m/s, 1200 kg" in (tmp_path / "comparison.md").read_text()


def test_the_validation_corners_are_the_documented_draw():
    """The validation-class corner suite is what its header's call draws:
    every entry at a corner, on the validation phase class."""
    from terminal_entry.training.es import edge_entries
    path = POOL.parents[1] / "benchmarks" / "results" / "bare_settings" / "validation_corners.yaml"
    assert suite_entries(str(path)) == edge_entries("envelope", 80, 1.0, seed=20261224, split="validation")
    assert all(round(e["swing.phase"] / PHASE_STEP) % 4 == 2 for e in suite_entries(str(path)))
