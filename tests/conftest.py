"""Shared fixtures of the physics tests (small: paths and base scenarios).

Exact figures are never taken from configs/params/reference.yaml (it may be
re-calibrated): tests build on the test vectors (tests/vectors), whose YAML files give
every key, or on explicit scenarios.
"""
from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

from terminal_entry.envs.physics.params import NUMERICS_DEFAULTS, load_scenario

# The test vectors: scenarios with the output of an independent implementation
# of the model (tests/vectors/README.md).
VECTORS_DIR = Path(__file__).resolve().parent / "vectors"
VECTOR_NAMES = ("v1_articulated_400kg_3ms", "v2_rigid_250kg_5ms_spline_r006",
                "v3_double_500kg_2ms_asym", "v4_articulated_400kg_3ms_d80k")
BENCHMARKS_DIR = Path(__file__).resolve().parents[1] / "benchmarks"


def benchmark_module(name: str):
    """The script ``benchmarks/NAME.py`` imported as a module (the folder on
    the path only while it imports, for its sibling imports)."""
    sys.path.insert(0, str(BENCHMARKS_DIR))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.pop(0)


# the compliant integrator's documented default numerics
DEFAULT_NUMERICS = {f"numerics.{k}": NUMERICS_DEFAULTS[k]
                    for k in ("max_step", "contact_step", "event_tol", "step_scale")}


def refined(factor: float) -> dict:
    """Overrides that divide every step the integrator takes and the event
    tolerance by ``factor``."""
    return {"numerics.step_scale": NUMERICS_DEFAULTS["step_scale"] / factor,
            "numerics.event_tol": NUMERICS_DEFAULTS["event_tol"] / factor}


def vector_scenario(name: str, overrides=None):
    """A test vector's scenario (every key given), compliant, at the default numerics."""
    s = load_scenario(VECTORS_DIR / f"{name}.yaml")
    return s.replace({**DEFAULT_NUMERICS, **(overrides or {})})


@pytest.fixture(scope="session")
def v1():
    """The articulated 400 kg / 3 m/s entry of test vector v1 (polyline, point sheave)."""
    return vector_scenario(VECTOR_NAMES[0])


@pytest.fixture(scope="session")
def v3():
    """Test vector v3: double articulated hanger, asymmetric profile, 2 m/s."""
    return vector_scenario(VECTOR_NAMES[2])


def cli(capsys, *argv):
    """Run the terminal-entry command in-process: (exit status, stdout, stderr)."""
    from terminal_entry.training.cli import main
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def read_csv(path):
    """(header, rows) of a CSV file, as strings."""
    import csv
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]
