"""benchmarks/delay_and_load.py: the delay's cost with the load estimated and known."""
import json
from pathlib import Path

import pytest
from conftest import benchmark_module

ROOT = Path(__file__).resolve().parents[1]
RESULT = ROOT / "benchmarks" / "results" / "delay_and_load" / "delay_and_load.json"


@pytest.fixture(scope="module")
def DL():
    return benchmark_module("delay_and_load")


def test_a_small_run_writes_both_variants_against_their_own_delay_0(DL, tmp_path):
    assert DL.main(["--episodes", "2", "--delays", "0,2", "--workers", "1", "--out", str(tmp_path)]) == 0
    rep = json.loads((tmp_path / "delay_and_load.json").read_text())
    assert rep["entries"] == 2 and set(rep) >= {"load estimated", "load known"}
    for label in ("load estimated", "load known"):
        assert set(rep[label]) == {"0", "2"}
        assert rep[label]["0"]["vs_delay_0"] == [0.0, 0.0, 0.0]
        assert rep[label]["2"]["spec"].endswith("delay=2")


@pytest.mark.parametrize("args", [["--suite", "test"], ["--delays", "2,3"]])
def test_bad_inputs_are_refused(DL, args, capsys):
    with pytest.raises(SystemExit) as e:
        DL.main(args)
    assert e.value.code == 2 and "--" in capsys.readouterr().err


def test_the_committed_diagnosis_says_what_docs_training_md_says():
    """With the load estimated, a delay of 3 or 4 steps costs (an interval
    below 0 against delay=0); with it known, no delay's interval lies
    below 0: the loss is the estimate's."""
    rep = json.loads(RESULT.read_text())
    assert rep["suite"] == "validation" and rep["entries"] == 100
    assert all(rep["load estimated"][d]["vs_delay_0"][2] < 0 for d in ("3", "4"))
    assert all(v["vs_delay_0"][1] <= 0 <= v["vs_delay_0"][2] for v in rep["load known"].values())
