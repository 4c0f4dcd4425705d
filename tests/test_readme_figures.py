"""The README's benchmark table says what the committed results hold: every
row's figures (mean return and its interval, the paired difference to
best-passive and its interval, the mean / p95 peak contact force, energy
out, residual swing, headroom captured) are the committed summaries'
(benchmarks/results/benchmark.json, and the held-out additions'
benchmarks/results/added/test/summaries/) to the digits shown. The table is
written by hand after a final run; this is what keeps it honest."""
from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
HEADER = "| controller | mean return [95 % CI] |"
# rows that name their controller in words, not as a spec in backticks
BY_WORDS = {"oracle version": ["oracle"], "mpc (causal": ["mpc"], "best-passive, d =": ["best-passive"], "skyhook": ["skyhook"],
            "balance logic": ["balance"], "force limiting": ["force-limit"],
            "scheduled-passive": ["scheduled-passive"], "passive, nominal": ["passive:4950"],
            "SAC on the envelope": ["models/sac_env/TerminalEntry-v0_0"],
            "ES, the other seeds": ["models/es_edges/TerminalEntry-v0_2", "models/es_edges/TerminalEntry-v0_0",
                                    "models/es_env/TerminalEntry-v0_2"],
            "PPO, the other two seeds": ["models/ppo_env/TerminalEntry-v0_0", "models/ppo_env/TerminalEntry-v0_1"]}
NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?")


@functools.lru_cache(maxsize=1)
def _summaries() -> dict:
    d = json.loads((RESULTS / "benchmark.json").read_text())
    out = {c["label"]: c["summary"] for c in d["controllers"] if c.get("summary")}
    for f in sorted((RESULTS / "added" / "test" / "summaries").glob("*.json")):
        s = json.loads(f.read_text())
        out.setdefault(s["agent"], s)
    return out


def _rows() -> list[list[str]]:
    lines = (ROOT / "README.md").read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(HEADER))
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip().replace("**", "") for c in line.strip().strip("|").split(" | ")])
    return rows


def _labels(cell: str, known) -> list[str]:
    for words, labels in BY_WORDS.items():
        if cell.startswith(words):
            return labels
    for tok in re.findall(r"`([^`]+)`", cell):
        if tok in known:
            return [tok]
    raise AssertionError(f"README benchmark row names no committed controller: {cell[:80]!r}")


def _check(cell: str, values: list[float], what: str) -> None:
    """Every number shown in ``cell`` equals its value rounded as shown."""
    shown = NUMBER.findall(cell)
    assert len(shown) == len(values), f"{what}: {cell!r} shows {len(shown)} numbers, expected {len(values)}"
    for s, v in zip(shown, values):
        dp = len(s.split(".")[1]) if "." in s else 0
        assert abs(float(s) - v) <= 0.5 * 10 ** -dp + 1e-9, f"{what}: {s} shown, the results hold {v:.6g}"


def _split(cell: str, n: int) -> list[str]:
    """A cell of a row of ``n`` controllers: their figures, comma-separated
    outside brackets, or one figure that holds for all."""
    parts, depth, cur = [], 0, ""
    for ch in cell:
        depth += (ch == "[") - (ch == "]")
        if ch == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
        else:
            cur += ch
    parts.append(cur.strip())
    if len(parts) == 1:
        return parts * n
    assert len(parts) == n, f"{cell!r}: expected {n} comma-separated figures"
    return parts


ROWS = _rows()


def test_the_table_is_there():
    assert len(ROWS) >= 10


@pytest.mark.parametrize("row", ROWS, ids=[r[0][:40] for r in ROWS])
def test_a_readme_row_holds_the_committed_figures(row):
    s = _summaries()
    ref = s["best-passive"]["return"]["mean"]
    headroom_base = s["oracle"]["return"]["mean"] - ref
    labels = _labels(row[0], s)
    cols = [_split(c, len(labels)) if len(labels) > 1 else [c] for c in row[1:]]
    for k, label in enumerate(labels):
        m = s[label]
        what = f"{label} in README"
        ret, diff, peak = m["return"], m["paired_difference"], m["peak_contact_force"]
        mean_cell, diff_cell, peak_cell, energy_cell, swing_cell, head_cell = (c[k] for c in cols)
        n_ret = len(NUMBER.findall(mean_cell))
        _check(mean_cell, [ret["mean"], ret["ci_low"], ret["ci_high"]][:n_ret], what + ", mean return")
        if diff_cell.strip() != "0":
            n_diff = len(NUMBER.findall(diff_cell))
            _check(diff_cell, [diff["mean"], diff["ci_low"], diff["ci_high"]][:n_diff], what + ", difference")
        _check(peak_cell, [peak["mean"] / 1e3, peak["p95"] / 1e3], what + ", peak force")
        _check(energy_cell, [m["energy_transferred"]["mean"]], what + ", energy out")
        _check(swing_cell, [m["residual_swing"]["mean"]], what + ", residual swing")
        _check(head_cell, [100 * diff["mean"] / headroom_base], what + ", headroom")
