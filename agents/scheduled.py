"""``scheduled-passive``: a gain-scheduled passive damper, set once per entry.

A terminal would run it like this: a sensor ahead of the trumpet (here at
the episode's start, the sheave ``approach`` = 0.5 m before the mouth) reads
the sheave's swing angle and rate (phi_1, dphi_1) and the line speed; from
them a table gives the damper coefficient, which is then held for the whole
entry. The carrier's load is not used (the scenario's mass is never read).
The swing readings come from the ``full`` observation's first step only.

Features (physical, readable):

* ``speed`` [m/s];
* ``amplitude`` [rad]: the lowest-mode swing amplitude (of the last body,
  as ``swing.amplitude``) estimated from phi_1 and dphi_1 with the nominal
  vehicle's lowest mode (frequency omega_1, first-body component u_1):
  ``sqrt(phi_1^2 + (dphi_1/omega_1)^2) / |u_1|``;
* ``phase_at_mouth`` [rad, 0..2 pi): the swing's phase when the sheave
  reaches the mouth, ``atan2(-dphi_1/omega_1, phi_1) + omega_1 approach / speed``
  (0: the carrier at its outermost on the positive side).

The table: equal-width bins of each feature over the train suite's range
(``speed_bins`` x ``amplitude_bins`` x ``phase_bins``); each cell holds the
constant, out of :data:`CANDIDATES` log-spaced coefficients and the tuned
``best-passive`` one, with the highest total return over the cell's train
entries among those that do not raise the cell's worst load (the highest
peak contact force over its train entries no higher than best-passive's:
a damper that trades load for energy is no better); a cell with fewer than
``min_count`` train entries keeps best-passive. The bin counts are chosen on
the ``validation`` suite: the highest mean return among the tables whose
95th-percentile peak contact force there is no higher than best-passive's.

``python -m terminal_entry.agents.scheduled`` fits it: it runs every candidate constant on
every train and validation entry (``scheduled_passive_returns.csv``: the
data the table is fitted from, each constant's return and peak contact force), chooses the bins on validation and writes
``models/baselines/scheduled_passive.json`` (the table, readable) and
``scheduled_passive.md``. One coefficient per entry, not per section: before
the first contact the command acts only through the actuator lag and after
the hinge not at all, so the trumpet is the only section it could differ in.
No carrier-load input (the environment observes no load signal). Because a
passive run's command is the same from the first step on, an entry's return
under the table is exactly that constant's return in the stored data.
"""
from __future__ import annotations

import argparse
import csv
import io
import itertools
import json
import math
import sys
from pathlib import Path

import numpy as np

from terminal_entry.envs.physics.chain import linear_modes

from .base import Controller, find_core
from .passive import Passive

__all__ = ["ScheduledPassive", "fit_table", "swing_features", "load_table", "TABLE_PATH", "main"]

TWO_PI = 2.0 * math.pi
CANDIDATES = 13                          # log-spaced constants over [d_min, d_max]
BIN_GRID = {"speed_bins": (1, 2, 3), "amplitude_bins": (1, 2, 3), "phase_bins": (1, 2, 4, 6, 8)}
MIN_COUNT = 3
TABLE_PATH = Path(__file__).resolve().parents[1] / "models" / "baselines" / "scheduled_passive.json"
RETURNS_FILE = "scheduled_passive_returns.csv"
COMMAND = "python -m terminal_entry.agents.scheduled"


def mode_constants(core):
    """(omega_1, u_1, approach) of the nominal vehicle of ``core``'s base set."""
    omega, U = linear_modes(core.base.data["vehicle"])
    return float(omega[0]), float(U[0, 0]), float(core.base.data["approach"])


def swing_features(phi1, dphi1, speed, omega, u1, approach):
    """(speed, amplitude, phase_at_mouth) arrays (module doc)."""
    phi1, dphi1, speed = (np.asarray(x, dtype=np.float64) for x in (phi1, dphi1, speed))
    x, v = phi1 / u1, dphi1 / (u1 * omega)
    amp = np.hypot(x, v)
    phase = np.mod(np.arctan2(-v, x) + omega * approach / speed, TWO_PI)
    return speed, amp, phase


def _cell(edges, x):
    return int(np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2))


class ScheduledPassive(Controller):
    """One coefficient per entry from the table, read at the entry's first step."""

    name = "scheduled-passive"
    requires = "full"
    state_size = 2                     # [coefficient chosen (0: not yet), last position]

    def __init__(self, table: dict):
        super().__init__()
        self.table = table
        self.edges = [np.asarray(table["edges"][k], dtype=np.float64) for k in ("speed", "amplitude", "phase")]
        shape = tuple(len(e) - 1 for e in self.edges)
        self.grid = np.full(shape, float(table["default"]))
        for c in table["cells"]:
            self.grid[c["speed_bin"], c["amplitude_bin"], c["phase_bin"]] = float(c["coefficient"])

    def bind(self, env):
        super().bind(env)
        from terminal_entry.envs.core import EnvCore
        core = find_core(env) if not isinstance(env, EnvCore) else env
        self._modes = mode_constants(core if core is not None else EnvCore(distribution=None))
        return self

    def params(self):
        return {"cells": int(self.grid.size), "default": float(self.table["default"])}

    def coefficient(self, speed, amp, phase):
        """The table's coefficient for features (arrays)."""
        return np.array([self.grid[_cell(self.edges[0], s), _cell(self.edges[1], a), _cell(self.edges[2], p)]
                         for s, a, p in zip(np.atleast_1d(speed), np.atleast_1d(amp), np.atleast_1d(phase))])

    def damper(self, q, state):
        fresh = (state[:, 0] == 0.0) | (q.position < state[:, 1] - 1e-9)   # first step, or an autoreset
        if fresh.any():
            f = swing_features(q.phi_1[fresh], q.dphi_1[fresh], q.speed[fresh], *self._modes)
            state[fresh, 0] = self.coefficient(*f)
        state[:, 1] = q.position
        return state[:, 0].copy(), state


def load_table(path=None) -> dict:
    p = Path(path) if path is not None else TABLE_PATH
    if not p.is_file():
        raise FileNotFoundError(f"scheduled-passive: {p} does not exist; run `{COMMAND}` to fit it")
    try:
        data = json.loads(p.read_text())
        data["edges"], data["cells"], data["default"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise ValueError(f"scheduled-passive: {p} is not a valid table ({e})") from None
    return data


# --------------------------------------------------------------------------
# fitting

def entry_features(entries, env_kwargs=None):
    """(n, 3) features of suite entries, read from each entry's first observation."""
    from terminal_entry.envs.vector import TerminalEntryVectorEnv
    kw = dict(env_kwargs or {})
    kw.update(distribution=None, observation="full")
    venv = TerminalEntryVectorEnv(len(entries), **kw)
    obs, _ = venv.reset(seed=0, options={"scenarios": [dict(e) for e in entries]})
    ctrl = ScheduledPassive({"edges": {"speed": [0, 1], "amplitude": [0, 1], "phase": [0, 1]},
                             "cells": [], "default": 1.0}).bind(venv)
    q = ctrl.view(obs)
    return np.stack(swing_features(q.phi_1, q.dphi_1, q.speed, *ctrl._modes), axis=1)


def candidate_coefficients(plant, d_best: float) -> list[float]:
    ds = [float(f"{d:.4g}") for d in np.geomspace(plant.d_min, plant.d_max, CANDIDATES)]
    return sorted(set(ds + [float(d_best)]))


def constant_returns(entries, coefs, env_kwargs=None) -> tuple[np.ndarray, np.ndarray]:
    """(returns, peak contact forces [N]), each (n, len(coefs)): each constant on each entry."""
    from .rollout import rollout
    cache: dict = {}
    runs = [rollout(Passive(d), entries, env_kwargs=env_kwargs, chunk=32, venv_cache=cache) for d in coefs]
    return (np.stack([r.returns for r in runs], axis=1),
            np.stack([[s["peak_contact_force"] for s in r.summaries] for r in runs], axis=1))


def fit_table(features, returns, peaks, coefs, d_best, bins, ranges, min_count=MIN_COUNT) -> dict:
    """The table (module doc) from train features (n, 3), returns and peak
    contact forces (n, len(coefs))."""
    names = ("speed", "amplitude", "phase")
    edges = {k: np.linspace(ranges[k][0], ranges[k][1], bins[f"{k}_bins"] + 1).tolist() for k in names}
    j_best = coefs.index(d_best)
    cells = []
    idx = [np.array([_cell(np.asarray(edges[k]), x) for x in features[:, j]]) for j, k in enumerate(names)]
    for c in itertools.product(*(range(bins[f"{k}_bins"]) for k in names)):
        sel = (idx[0] == c[0]) & (idx[1] == c[1]) & (idx[2] == c[2])
        n = int(sel.sum())
        if n < min_count:
            continue
        tot = returns[sel].sum(axis=0)
        worst = peaks[sel].max(axis=0)
        tot = np.where(worst <= worst[j_best], tot, -np.inf)     # never a higher worst load
        j = int(np.argmax(tot))
        if j == j_best:
            continue
        cells.append({"speed_bin": c[0], "amplitude_bin": c[1], "phase_bin": c[2], "coefficient": coefs[j],
                      "train_entries": n, "train_gain": float((tot[j] - tot[j_best]) / n)})
    return {"features": {"speed": "line speed [m/s]",
                         "amplitude": "lowest-mode swing amplitude [rad] from phi_1, dphi_1 at the sensor",
                         "phase": "swing phase [rad] when the sheave reaches the mouth"},
            "edges": edges, "bins": dict(bins), "default": float(d_best), "min_count": min_count,
            "rule": "per cell the best total train return among the constants whose highest train peak "
                    "contact force is no higher than best-passive's", "cells": cells}


def table_returns(table, features, returns, coefs) -> np.ndarray:
    """Per-entry returns (or any per-constant column, e.g. peaks) of the table
    on entries with stored constant data."""
    ctrl = ScheduledPassive(table)
    d = ctrl.coefficient(features[:, 0], features[:, 1], features[:, 2])
    return returns[np.arange(len(d)), [coefs.index(float(x)) for x in d]]


def choose_bins(tr, va, coefs, d_best, ranges):
    """The bin counts of BIN_GRID with the best mean validation return among
    the tables whose validation 95th-percentile peak contact force is no
    higher than best-passive's (ties: fewer cells). Returns (bins, mean, p95)."""
    p95_ref = float(np.percentile(va[2][:, coefs.index(d_best)], 95))
    best = None
    for b in itertools.product(*BIN_GRID.values()):
        bins = dict(zip(BIN_GRID, b))
        t = fit_table(tr[0], tr[1], tr[2], coefs, d_best, bins, ranges)
        m = float(table_returns(t, va[0], va[1], coefs).mean())
        p95 = float(np.percentile(table_returns(t, va[0], va[2], coefs), 95))
        key = (p95 <= p95_ref, m, -int(np.prod(b)))
        if best is None or key > best[0]:
            best = (key, bins, m, p95)
    return best[1], best[2], best[3]


def returns_csv(rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["suite", "index", "speed", "amplitude", "phase"] + [f"d={c!r}" for c in rows["coefs"]]
               + [f"peak_contact_force:d={c!r}" for c in rows["coefs"]])
    for suite_name, (F, R, P) in rows["data"].items():
        for i, (f, r, pk) in enumerate(zip(F, R, P)):
            w.writerow([suite_name, i] + [repr(float(x)) for x in (*f, *r, *pk)])
    return buf.getvalue()


def read_returns(path):
    """({suite: (features, returns, peaks)}, coefs) from the stored CSV."""
    with open(path, newline="") as f:
        rd = csv.reader(f)
        head = next(rd)
        k = sum(h.startswith("d=") for h in head)
        coefs = [float(h[2:]) for h in head[5:5 + k]]
        data: dict = {}
        for r in rd:
            F, R, P = data.setdefault(r[0], ([], [], []))
            F.append([float(x) for x in r[2:5]])
            R.append([float(x) for x in r[5:5 + k]])
            P.append([float(x) for x in r[5 + k:5 + 2 * k]])
    return {s: tuple(np.array(x) for x in v) for s, v in data.items()}, coefs


def refit(data, coefs, d_best) -> dict:
    """The table from stored data: bins chosen on validation, fitted on train."""
    F = data["train"][0]
    ranges = {k: (float(F[:, j].min()), float(F[:, j].max())) for j, k in enumerate(("speed", "amplitude"))}
    ranges["phase"] = (0.0, TWO_PI)
    bins, val_mean, val_p95 = choose_bins(data["train"], data["validation"], coefs, d_best, ranges)
    table = fit_table(*data["train"], coefs, d_best, bins, ranges)
    j = coefs.index(d_best)
    table["selection"] = {"suite": "validation", "mean_return": val_mean,
                          "best_passive_mean_return": float(data["validation"][1][:, j].mean()),
                          "peak_contact_force_p95": val_p95,
                          "best_passive_peak_contact_force_p95": float(np.percentile(data["validation"][2][:, j], 95)),
                          "grid": {k: list(v) for k, v in BIN_GRID.items()}}
    table["candidates"] = coefs
    table["command"] = COMMAND
    return table


def table_markdown(table) -> str:
    e, sel = table["edges"], table["selection"]
    lines = ["# scheduled-passive: damper coefficient per entry", "",
             f"Fitted by `{table['command']}` on the train suite (bins chosen on validation: "
             f"{table['bins']}). Cells not listed use best-passive, {table['default']:.0f} N s/m. "
             f"Rule: {table['rule']}. Validation: mean return {sel['mean_return']:.4f} against best-passive's "
             f"{sel['best_passive_mean_return']:.4f}; 95th-percentile peak contact force "
             f"{sel['peak_contact_force_p95'] / 1e3:.1f} kN against {sel['best_passive_peak_contact_force_p95'] / 1e3:.1f} kN.",
             "",
             "| speed [m/s] | amplitude [rad] | phase at mouth [rad] | coefficient [N s/m] | train entries | "
             "train gain |", "|---|---|---|---:|---:|---:|"]
    for c in table["cells"]:
        def rng(k, i):
            return f"{e[k][i]:.3g} to {e[k][i + 1]:.3g}"
        lines.append(f"| {rng('speed', c['speed_bin'])} | {rng('amplitude', c['amplitude_bin'])} | "
                     f"{rng('phase', c['phase_bin'])} | {c['coefficient']:.0f} | {c['train_entries']} | "
                     f"{c['train_gain']:+.4f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    from terminal_entry.envs.scenarios import suite
    from terminal_entry.envs.physics.run import atomic_write_text
    from . import tuned_params
    from .base import Plant

    ap = argparse.ArgumentParser(prog=COMMAND, description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(TABLE_PATH.parent), help="folder (default models/baselines)")
    ap.add_argument("--from-returns", action="store_true",
                    help="refit from the stored returns CSV instead of running the constants")
    args = ap.parse_args(argv)
    out = Path(args.out)
    d_best = float(tuned_params("best-passive")["coefficient"])
    if args.from_returns:
        data, coefs = read_returns(out / RETURNS_FILE)
    else:
        coefs = candidate_coefficients(Plant.reference("full"), d_best)
        data = {}
        for name in ("train", "validation"):
            entries = suite(name)
            print(f"{name}: {len(coefs)} constants x {len(entries)} entries", file=sys.stderr)
            data[name] = (entry_features(entries), *constant_returns(entries, coefs))
        atomic_write_text(out / RETURNS_FILE, returns_csv({"coefs": coefs, "data": data}))
    table = refit(data, coefs, d_best)
    atomic_write_text(out / TABLE_PATH.name, json.dumps(table, indent=1) + "\n")
    atomic_write_text(out / "scheduled_passive.md", table_markdown(table))
    s = table["selection"]
    print(f"scheduled-passive: {len(table['cells'])} cells off best-passive, bins {table['bins']}; validation "
          f"mean return {s['mean_return']:.4f} vs best-passive {s['best_passive_mean_return']:.4f}, p95 peak "
          f"contact force {s['peak_contact_force_p95'] / 1e3:.1f} vs {s['best_passive_peak_contact_force_p95'] / 1e3:.1f} kN")
    return 0


if __name__ == "__main__":
    sys.exit(main())
