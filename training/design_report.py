"""What a design search reports (``terminal-entry design``): the trials and
the Pareto front as CSV and plot, the chosen designs as scenario files, a
sensitivity map, the rigid-mode re-check, the semi-active comparison and
the study-style chart of each chosen design's critical entry.

Every file is written whole or not at all (``atomic_write_*``); a re-run
on the same study rewrites them from the storage.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from terminal_entry.envs.physics.params import ScenarioError, load_scenario
from terminal_entry.envs.physics.run import SimulationError, atomic_write_bytes, atomic_write_text

from .design import METRICS, DesignSpace, evaluate_design, metrics_of
from .evaluate import csv_text
from .plots import figure_bytes, save_entry_plot
from .stats import paired_difference_ci

LABELS = {"peak_mean": "mean peak contact force [kN]", "peak_p95": "p95 peak contact force [kN]",
          "energy_out": "energy taken out [J]", "residual_swing": "residual swing [rad]",
          "return": "mean return"}
SCALE = {"peak_mean": 1e-3, "peak_p95": 1e-3}


def _shown(metric, values):
    return np.asarray(values, float) * SCALE.get(metric, 1.0)


def write_trials(out: Path, rows, space: DesignSpace) -> None:
    cols = ["trial", "state", "worker", *space.keys, *METRICS, "failures", "feasible", "pareto",
            "controller_params", "invalid_reason"]
    atomic_write_text(out / "trials.csv", csv_text(rows, cols))
    front = sorted((r for r in rows if r["pareto"]), key=lambda r: r[space.keys[0]])
    atomic_write_text(out / "pareto.csv", csv_text(front, cols[:1] + cols[3:-1]))


# --------------------------------------------------------------------------
# plots

def pareto_figure(rows, objectives, chosen=(), title: str = "") -> Figure:
    """The first two objectives: every feasible trial, the front, the chosen
    designs; a third objective colours the points."""
    fig = Figure(figsize=(7.0, 5.0), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    a, b = objectives[0], objectives[1] if len(objectives) > 1 else "return"
    feas = [r for r in rows if r["feasible"]]
    infeas = [r for r in rows if r["state"] == "complete" and not r["feasible"]]
    colour = objectives[2] if len(objectives) > 2 else None
    sc = ax.scatter(_shown(a, [r[a] for r in feas]), _shown(b, [r[b] for r in feas]), s=14,
                    c=_shown(colour, [r[colour] for r in feas]) if colour else "0.65",
                    label="feasible designs", zorder=2)
    if colour:
        fig.colorbar(sc, ax=ax, label=LABELS[colour])
    if infeas:
        ax.scatter(_shown(a, [r[a] for r in infeas]), _shown(b, [r[b] for r in infeas]), s=14, marker="x",
                   color="#d62728", label="infeasible (sheave behind a lip at the mouth)", zorder=2)
    front = sorted((r for r in rows if r["pareto"]), key=lambda r: r[a])
    ax.plot(_shown(a, [r[a] for r in front]), _shown(b, [r[b] for r in front]), "-o", color="#1f3fbf", ms=4,
            label=f"Pareto front ({len(front)})", zorder=3)
    for k, r in enumerate(chosen, 1):
        ax.annotate(f"D{k}", (_shown(a, [r[a]])[0], _shown(b, [r[b]])[0]), xytext=(8, 10 - 12 * k),
                    textcoords="offset points", fontsize=9, weight="bold")
        ax.plot(_shown(a, [r[a]]), _shown(b, [r[b]]), "s", color="#ff7f0e", ms=8, mfc="none", zorder=4)
    ax.set_xlabel(LABELS[a] + f" ({METRICS[a][0]})")
    ax.set_ylabel(LABELS[b] + f" ({METRICS[b][0]})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def _edges(v, log: bool) -> np.ndarray:
    """Cell edges around grid values: midpoints (geometric on a log axis)."""
    v = np.log(v) if log else np.asarray(v, float)
    if len(v) == 1:
        e = np.array([v[0] - 0.5, v[0] + 0.5])
    else:
        mid = 0.5 * (v[1:] + v[:-1])
        e = np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
    return np.exp(e) if log else e


def heatmap_figure(grid: Mapping, keys, metrics=("peak_mean", "energy_out", "return")) -> Figure:
    """One panel per metric over the two keys; infeasible cells crossed."""
    fig = Figure(figsize=(5.0 * len(metrics), 4.4), dpi=100)
    FigureCanvasAgg(fig)
    x, y = grid["x"], grid["y"]
    logs = grid.get("log", (False, False))
    xe, ye = _edges(x, logs[0]), _edges(y, logs[1])
    for j, m in enumerate(metrics):
        ax = fig.add_subplot(1, len(metrics), j + 1)
        z = np.ma.masked_invalid(_shown(m, grid[m]))
        # better is yellow in every panel
        mesh = ax.pcolormesh(xe, ye, z.T, shading="flat", cmap="viridis" if METRICS[m][0] == "maximize"
                             else "viridis_r")
        fig.colorbar(mesh, ax=ax, label=LABELS[m])
        bad = ~np.asarray(grid["feasible"], bool)
        if bad.any():
            ii, jj = np.nonzero(bad)
            ax.plot(np.asarray(x)[ii], np.asarray(y)[jj], "x", color="r", ms=6)
        ax.set_xlabel(keys[0])
        ax.set_ylabel(keys[1])
        for axis, log in ((ax.xaxis, logs[0]), (ax.yaxis, logs[1])):
            if log:
                (ax.set_xscale if axis is ax.xaxis else ax.set_yscale)("log")
                axis.set_minor_formatter(NullFormatter())     # decade labels only: no overlapping digits
        ax.set_title(f"{METRICS[m][1]} ({METRICS[m][0]})", fontsize=9)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------
# sensitivity map

def sensitivity_grid(space: DesignSpace, keys, centre: Mapping[str, float], entries, controller: str,
                     points: int, evaluator, progress: bool = False) -> dict:
    """Every metric over a ``points`` x ``points`` grid of two design keys,
    the other keys at ``centre``."""
    from tqdm import tqdm
    va, vb = (next(v for v in space.variables if v.key == k) for k in keys)
    x, y = va.grid(points), vb.grid(points)
    out = {m: np.full((points, points), np.nan) for m in METRICS}
    out.update(x=x, y=y, feasible=np.zeros((points, points), bool), log=(va.log, vb.log), rows=[])
    with tqdm(total=points * points, desc="sensitivity map", unit="design", disable=not progress,
              leave=False) as bar:
        for i, xv in enumerate(x):
            for j, yv in enumerate(y):
                values = {**centre, keys[0]: float(xv), keys[1]: float(yv)}
                row = {keys[0]: float(xv), keys[1]: float(yv)}
                try:
                    res = evaluate_design(space, values, entries, controller, evaluator)
                except ScenarioError as e:
                    row["invalid_reason"] = f"{e.key}: {e.reason}"
                else:
                    for m in METRICS:
                        out[m][i, j] = res.metrics[m]
                        row[m] = res.metrics[m]
                    out["feasible"][i, j] = res.failures == 0
                    row["failures"] = res.failures
                out["rows"].append(row)
                bar.update(1)
    return out


# --------------------------------------------------------------------------
# rigid re-check, critical entries, semi-active comparison

def _entry_scenario(space: DesignSpace, values, entry, coefficient=None, rigid=False):
    from terminal_entry.envs.scenarios import build_scenario
    s = build_scenario(entry, space.candidate(values))
    over = {}
    if coefficient is not None:
        over["trumpet.damper.coefficient"] = float(coefficient)
    if rigid:
        over["contact.model"] = "rigid"
    return s.replace(over) if over else s


def critical_entries(rows, n: int) -> list[int]:
    """Positions of the ``n`` entries with the largest peak contact force."""
    peaks = np.array([r["peak_contact_force"] for r in rows])
    return [int(i) for i in np.argsort(-peaks, kind="stable")[:n]]


def rigid_check(space: DesignSpace, label: str, values, coefficient, rows, entries, n: int) -> list[dict]:
    """The ``n`` critical entries of a design re-run in rigid (event-driven)
    mode with its passive coefficient: compliant and rigid peak force and
    energy out side by side."""
    from terminal_entry.envs.physics.run import simulate
    out = []
    for i in critical_entries(rows, n):
        r = {"design": label, "suite_index": rows[i]["suite_index"],
             "peak_compliant": rows[i]["peak_contact_force"], "energy_out_compliant": rows[i]["energy_transferred"]}
        try:
            res = simulate(_entry_scenario(space, values, entries[i], coefficient, rigid=True))
        except SimulationError as e:
            r.update(peak_rigid=float("nan"), energy_out_rigid=float("nan"), rigid_status=f"failed: {e}")
        else:
            r.update(peak_rigid=res.summary["peak_contact_force"],
                     energy_out_rigid=res.summary["energy_transferred"], rigid_status="ok")
        r["peak_ratio"] = r["peak_rigid"] / r["peak_compliant"] if r["peak_compliant"] > 0 else float("nan")
        out.append(r)
    return out


def entry_chart(space: DesignSpace, label: str, values, coefficient, rows, entries, path: Path) -> dict:
    """Study-style chart (training.plots) of the design's critical entry."""
    from terminal_entry.envs.physics.run import simulate
    i = critical_entries(rows, 1)[0]
    s = _entry_scenario(space, values, entries[i], coefficient)
    res = simulate(s)
    e = entries[i]
    save_entry_plot(res, path, name=label,
                    title=f"{label}: critical entry (suite index {rows[i]['suite_index']}: {e.get('speed', '')} m/s, "
                          f"swing {e.get('swing.amplitude', '')} rad)")
    return {"design": label, "suite_index": rows[i]["suite_index"], "file": path.name,
            "peak_contact_force": res.summary["peak_contact_force"]}


def _flat(d, prefix=""):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _flat(v, f"{prefix}{k}.")
    elif isinstance(d, list):
        for k, v in enumerate(d):
            yield from _flat(v, f"{prefix}{k}.")
    else:
        yield prefix[:-1], d


def policy_scope(scenario) -> list[str]:
    """Keys in which a mounting differs from the learned policies' training
    base (the ``reference`` set: the default TerminalEntry-v0 distribution
    varies only speed, carrier mass and swing, which the suite entries set):
    empty when a policy trained on the default environment applies."""
    ref = dict(_flat(load_scenario("reference").data))
    have = dict(_flat(scenario.data))
    return sorted(k for k in set(ref) | set(have) if ref.get(k) != have.get(k))


def semi_active_comparison(space: DesignSpace, designs: Sequence[tuple[str, dict]], entries, tune_entries,
                           laws: Sequence[str], evaluator, policy: str | None = None,
                           progress: bool = False) -> list[dict]:
    """For each (label, values) mounting: its own passive damper, then
    best-passive and each law in ``laws`` re-tuned on ``tune_entries`` for
    that mounting, all run on ``entries``; the paired difference of return to
    the mounting's passive damper with its bootstrap 95 % interval. A learned
    ``policy`` (``sb3:PATH``) is run only on mountings inside its training
    distribution (:func:`policy_scope`); elsewhere the row says why not."""
    from tqdm import tqdm
    out = []
    todo = [(lab, v, c) for lab, v in designs for c in ("passive", "best-passive", *laws)]
    bar = tqdm(total=len(todo) + (len(designs) if policy else 0), desc="semi-active comparison",
               unit="run", disable=not progress, leave=False)
    for label, values in designs:
        base_ret = None
        for c in ("passive", "best-passive", *laws):
            res = evaluate_design(space, values, entries, c, evaluator, tune_entries=tune_entries)
            ret = np.array([r["return"] for r in res.rows])
            if base_ret is None:
                base_ret = ret
            out.append(_comparison_row(label, c, res.controller_params, res.metrics, res.failures, ret, base_ret))
            bar.update(1)
        if policy:
            outside = policy_scope(space.candidate(values))
            if outside:
                out.append({"design": label, "controller": policy, "params": {},
                            "note": "not run: the mounting is outside the policy's training distribution ("
                                    + ", ".join(outside[:4]) + (" ..." if len(outside) > 4 else "") + " differ)"})
            else:
                rows = evaluator.run(policy, entries, env_kwargs={"params": space.candidate(values).data})
                m, f = metrics_of(rows)
                out.append(_comparison_row(label, policy, {}, m, f, np.array([r["return"] for r in rows]),
                                           base_ret))
            bar.update(1)
    bar.close()
    return out


def _comparison_row(label, controller, params, metrics, failures, ret, base_ret) -> dict:
    d, lo, hi = paired_difference_ci(ret, base_ret) if controller != "passive" else (0.0, 0.0, 0.0)
    return {"design": label, "controller": controller, "params": params, **metrics, "failures": failures,
            "diff_to_passive": d, "diff_ci_low": lo, "diff_ci_high": hi, "note": ""}


# --------------------------------------------------------------------------
# the summary

def _fmt(m, v):
    if not isinstance(v, float) or not math.isfinite(v):
        return "-"
    if m in SCALE:
        return f"{v * SCALE[m]:.2f}"
    return f"{v:.4g}" if m != "return" else f"{v:.4f}"


def summary_markdown(space: DesignSpace, settings: Mapping, rows, chosen, hv: float | None, comparison,
                     rigid, charts, command: str) -> str:
    keys = space.keys
    n_ok = sum(r["state"] == "complete" for r in rows)
    n_feas = sum(r["feasible"] for r in rows)
    lines = [f"# Design search: {', '.join(keys)}", "",
             f"Command: `{command}`", "",
             f"Suite `{settings['suite']}` ({settings['episodes']} entries), controller `{settings['controller']}`, "
             f"objectives {', '.join(f'{o} ({METRICS[o][0]})' for o in settings['objectives'])}. "
             f"{len(rows)} trials: {n_ok} evaluated, {n_feas} feasible, "
             f"{sum(r['pareto'] for r in rows)} on the Pareto front"
             + (f" (hypervolume {hv:.6g} against the reference point in `pareto.json`)." if hv is not None else "."),
             "", "## Chosen designs (Pareto designs with the best mean return)", "",
             "| design | " + " | ".join(keys) + " | peak mean / p95 [kN] | energy out [J] | residual swing [rad] | return |",
             "|---|" + "---:|" * (len(keys) + 4)]
    base = {v.key: v.base for v in space.variables}
    lines.append("| base | " + " | ".join(f"{base[k]:.4g}" for k in keys) + " | (see comparison) | | | |")
    for k, r in enumerate(chosen, 1):
        lines.append(f"| D{k} | " + " | ".join(f"{r[key]:.4g}" for key in keys)
                     + f" | {_fmt('peak_mean', r['peak_mean'])} / {_fmt('peak_p95', r['peak_p95'])} | "
                       f"{_fmt('energy_out', r['energy_out'])} | {_fmt('residual_swing', r['residual_swing'])} | "
                       f"{_fmt('return', r['return'])} |")
    if rigid:
        lines += ["", "## Rigid-mode re-check (critical entries, passive damper)", "",
                  "| design | entries | peak compliant / rigid [kN] (mean) | rigid / compliant peak (range) | "
                  "energy out compliant / rigid [J] (mean) |", "|---|---:|---:|---:|---:|"]
        for label in dict.fromkeys(r["design"] for r in rigid):
            rr = [r for r in rigid if r["design"] == label and r["rigid_status"] == "ok"]
            if not rr:
                lines.append(f"| {label} | 0 | rigid runs failed | | |")
                continue
            ratio = [r["peak_ratio"] for r in rr]
            lines.append(f"| {label} | {len(rr)} | {np.mean([r['peak_compliant'] for r in rr]) / 1e3:.2f} / "
                         f"{np.mean([r['peak_rigid'] for r in rr]) / 1e3:.2f} | {min(ratio):.2f} to {max(ratio):.2f} | "
                         f"{np.mean([r['energy_out_compliant'] for r in rr]):.1f} / "
                         f"{np.mean([r['energy_out_rigid'] for r in rr]):.1f} |")
        order = {}
        for mode in ("compliant", "rigid"):
            means = {lab: np.mean([r[f"peak_{mode}"] for r in rigid if r["design"] == lab and r["rigid_status"] == "ok"])
                     for lab in dict.fromkeys(r["design"] for r in rigid)}
            order[mode] = sorted((lab for lab in means if np.isfinite(means[lab])), key=lambda lab: means[lab])
        lines += ["", f"Designs by mean critical peak, compliant: {' < '.join(order['compliant'])}; rigid: "
                      f"{' < '.join(order['rigid'])} ({'the same order' if order['compliant'] == order['rigid'] else 'the order changes'}). "
                      "Rigid contact turns the tyre's compression into impacts and constraint forces, so its peaks "
                      "are higher; the re-check asks whether the ranking holds."]
    if comparison:
        lines += ["", "## Passive against semi-active, per mounting (controllers re-tuned for each mounting)", "",
                  f"Laws re-tuned on the first {settings.get('tune_episodes', '?')} entries, all run on the "
                  f"{settings['episodes']} entries; `base` is the mounting as given (no --vary applied).", "",
                  "| mounting | controller | peak mean / p95 [kN] | energy out [J] | residual swing [rad] | return | "
                  "return - passive [95 % CI] |", "|---|---|---:|---:|---:|---:|---:|"]
        for r in comparison:
            if r.get("note"):
                lines.append(f"| {r['design']} | {r['controller']} | {r['note']} | | | | |")
                continue
            diff = "0" if r["controller"] == "passive" else \
                f"{r['diff_to_passive']:+.4f} [{r['diff_ci_low']:+.4f}, {r['diff_ci_high']:+.4f}]"
            lines.append(f"| {r['design']} | {r['controller']} | {_fmt('peak_mean', r['peak_mean'])} / "
                         f"{_fmt('peak_p95', r['peak_p95'])} | {_fmt('energy_out', r['energy_out'])} | "
                         f"{_fmt('residual_swing', r['residual_swing'])} | {_fmt('return', r['return'])} | {diff} |")
    if charts:
        lines += ["", "## Critical entries", ""]
        lines += [f"* {c['design']}: suite entry {c['suite_index']}, peak {c['peak_contact_force'] / 1e3:.2f} kN: "
                  f"`{c['file']}`" for c in charts]
    lines += ["", "Files: `trials.csv` (every trial), `pareto.csv` / `pareto.png` (the front), `designs.json` and "
                  "`design_D*.yaml` (the chosen designs, full scenarios), `sensitivity.csv` / `sensitivity.png`, "
                  "`rigid_check.csv`, `semi_active.csv`, `entry_D*.png`.", ""]
    return "\n".join(lines)


def save_figure(fig: Figure, path: Path) -> None:
    atomic_write_bytes(path, figure_bytes(fig, "png"))
