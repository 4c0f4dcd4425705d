"""The benchmark by scenario group: line-speed thirds x carrier-mass halves x
swing-amplitude halves of the suite's range (12 groups).

Per controller and group: the entries, the mean return, the paired
difference to the reference (best-passive) on the group's entries with its
bootstrap 95 % interval (``training.stats``), the mean and 95th-percentile
peak contact force. Written by the benchmark as ``groups.md``,
``groups.csv`` and ``groups.png``.
"""
from __future__ import annotations

import itertools
import math

import numpy as np

from .stats import bootstrap_ci, paired_difference_ci

AXES = (("speed", "speed", 3, "m/s"), ("carrier_mass", "mass", 2, "kg"),
        ("swing.amplitude", "amplitude", 2, "rad"))
RANGES = ("speed_range", "mass_range", "amplitude_range")      # a group's name in the breakdown's rows
# "no higher" up to float rounding: a controller that plays best-passive on the
# group's p95 entry has its peak, and episodes run by two versions of the code
# (a final run, an addition) can differ in the last bit (1e-9: 58 uN at 58 kN)
PEAK_TIE = 1e-9
FIELDS = ("controller", "group", "speed_range", "mass_range", "amplitude_range", "entries", "mean_return",
          "diff", "diff_ci_low", "diff_ci_high", "peak_force_mean", "peak_force_p95")


def _col(rows, key):
    return np.array([float(r[key]) for r in rows])


def group_edges(rows) -> dict:
    """{column: edges} of each axis over the suite's range (its rows' min and max)."""
    return {key: np.linspace(_col(rows, key).min(), _col(rows, key).max(), n + 1) for key, _, n, _ in AXES
            if rows and key in rows[0]}


def group_index(rows, edges) -> list[tuple]:
    """The (speed, mass, amplitude) bin of every row."""
    idx = []
    for key, _, n, _ in AXES:
        x = _col(rows, key)
        idx.append(np.clip(np.searchsorted(edges[key], x, side="right") - 1, 0, n - 1))
    return list(zip(*idx))


def breakdown(ctrls, reference) -> list[dict]:
    """One row per controller and group (FIELDS). ``ctrls``: benchmark entries
    with rows; ``reference``: the entry of the paired differences."""
    if reference is None or not reference.rows or any(k not in reference.rows[0] for k, *_ in AXES):
        return []
    edges = group_edges(reference.rows)
    gi = group_index(reference.rows, edges)
    r_ref = _col(reference.rows, "return")
    out = []
    for c in ctrls:
        if not c.rows:
            continue
        r = _col(c.rows, "return")
        peak = _col(c.rows, "peak_contact_force")
        for g in itertools.product(*(range(n) for _, _, n, _ in AXES)):
            sel = np.array([x == g for x in gi])
            row = {"controller": c.label, "group": c.group, "entries": int(sel.sum())}
            for (key, short, _, unit), b in zip(AXES, g):
                e = edges[key]
                row[f"{short}_range"] = f"{e[b]:.3g}-{e[b + 1]:.3g} {unit}"
            if sel.any():
                d, lo, hi = paired_difference_ci(r[sel], r_ref[sel]) if sel.sum() > 1 else (
                    float(r[sel][0] - r_ref[sel][0]), math.nan, math.nan)
                row.update(mean_return=bootstrap_ci(r[sel])[0], diff=d, diff_ci_low=lo, diff_ci_high=hi,
                           peak_force_mean=float(peak[sel].mean()),
                           peak_force_p95=float(np.percentile(peak[sel], 95)))
            else:
                row.update({k: math.nan for k in FIELDS[6:]}, mean_return=math.nan)
            out.append(row)
    return out


def _f(v, fmt):
    return "n/a" if not isinstance(v, (int, float)) or not math.isfinite(v) else fmt.format(v)


def markdown(rows, reference_label: str) -> str:
    lines = [f"# Benchmark by group: paired difference to {reference_label}", "",
             "Groups: line-speed thirds x carrier-mass halves x swing-amplitude halves of the suite's range. "
             "Intervals: paired bootstrap 95 % over the group's entries.", "",
             f"| controller | speed | carrier mass | amplitude | entries | mean return | diff. to "
             f"{reference_label} [95 % CI] | peak F mean / p95 [kN] |", "|---|---|---|---|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['controller']} | {r['speed_range']} | {r['mass_range']} | {r['amplitude_range']} | "
                     f"{r['entries']} | {_f(r['mean_return'], '{:.4f}')} | {_f(r['diff'], '{:+.4f}')} "
                     f"[{_f(r['diff_ci_low'], '{:+.4f}')}, {_f(r['diff_ci_high'], '{:+.4f}')}] | "
                     f"{_f(r['peak_force_mean'] / 1e3, '{:.1f}')} / {_f(r['peak_force_p95'] / 1e3, '{:.1f}')} |")
    return "\n".join(lines) + "\n"


def figure(rows, colors: dict):
    """The paired difference per group (x) and controller (markers), with intervals."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    labels = list(dict.fromkeys(r["controller"] for r in rows if r["group"] != "passive"))
    groups = list(dict.fromkeys((r["speed_range"], r["mass_range"], r["amplitude_range"]) for r in rows))
    fig = Figure(figsize=(12, 5), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    w = 0.8 / max(1, len(labels))
    for j, lab in enumerate(labels):
        rs = {(r["speed_range"], r["mass_range"], r["amplitude_range"]): r for r in rows if r["controller"] == lab}
        x = np.arange(len(groups)) + (j - (len(labels) - 1) / 2) * w
        d = np.array([rs[g]["diff"] for g in groups], float)
        lo = np.array([rs[g]["diff_ci_low"] for g in groups], float)
        hi = np.array([rs[g]["diff_ci_high"] for g in groups], float)
        grp = next(r["group"] for r in rows if r["controller"] == lab)
        ax.errorbar(x, d, yerr=[np.nan_to_num(d - lo), np.nan_to_num(hi - d)], fmt="o", ms=3, capsize=2,
                    lw=0.8, label=lab, color=colors.get(grp) if grp in ("reference", "oracle") else None)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(np.arange(len(groups)), ["\n".join(g) for g in groups], fontsize=6)
    ax.set_ylabel("paired difference to the reference (95 % CI)")
    ax.set_title("Return by group: speed thirds x carrier-mass halves x amplitude halves")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=6, ncol=2)
    return fig


def versus_reference(rows, reference_rows, label: str = "policy", reference_label: str = "best-passive") -> list[dict]:
    """The non-empty groups of a controller's episodes ``rows`` against the
    reference's on the same entries (``reference_rows``): the paired
    difference and its interval (a group of one entry has its difference as
    its interval), both p95 peaks, whether the interval reaches 0 or above
    (``not_below_0``) and whether the p95 peak is no higher (``peak_ok``, up
    to ``PEAK_TIE``). Issue 12's group criteria, on any suite."""
    from .benchmark import Entry                # the benchmark's own record of a controller's episodes
    ref = Entry(reference_label, reference_label, "reference", rows=reference_rows)
    by = breakdown([Entry(label, label, "policy", rows=rows), ref], ref)
    p95_ref = {tuple(x[k] for k in RANGES): x["peak_force_p95"] for x in by if x["controller"] == reference_label}
    out = []
    for x in by:
        if x["controller"] != label or not x["entries"]:
            continue
        d = x["diff"]
        lo, hi = (x["diff_ci_low"], x["diff_ci_high"]) if math.isfinite(x["diff_ci_high"]) else (d, d)
        key = tuple(x[k] for k in RANGES)
        out.append({**dict(zip(RANGES, key)), "entries": x["entries"], "diff": d, "ci_low": lo, "ci_high": hi,
                    "peak_p95": x["peak_force_p95"], "peak_p95_bp": p95_ref[key], "not_below_0": bool(hi >= 0),
                    "peak_ok": bool(x["peak_force_p95"] <= p95_ref[key] * (1 + PEAK_TIE))})
    return out
