"""Charts in the style of the source study (its section 5).

Top view (docs/model.md, section 1): travel x to the right, transverse y up. The trumpet
walls undeflected (brown) and at the run's largest deflection (black), the
fixed guide rail, the sheave centre's path y_S(x) (blue; its rim in light blue
for a sheave of non-zero radius) and, on a secondary axis, the contact force
F_N along x (red: trumpet solid, rail dashed).

Figures are built on the Agg canvas directly (no pyplot: no global backend,
no figure registry), and saved whole or not at all.
"""
from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from terminal_entry.envs.physics.params import profile_half_widths
from terminal_entry.envs.physics.profile import wall_samples
from terminal_entry.envs.physics.run import atomic_write_bytes

PLOT_FORMATS = ("png", "pdf", "svg")
BROWN = "#8b4513"
BLUE = "#1f3fbf"
LIGHT_BLUE = "#7fb2ff"
RED = "#d62728"


def _world(xi, eta, phi_t):
    """Trumpet body frame -> world (docs/model.md, section 1)."""
    c, s = math.cos(phi_t), math.sin(phi_t)
    return -xi * c + eta * s, xi * s + eta * c


def entry_figure(result, name: str = "", title: str = "") -> Figure:
    """The study-style chart of one run (a :class:`envs.physics.run.RunResult`)."""
    s = result.scenario.data
    cols = result.columns
    summ = result.summary
    prof = s["trumpet"]["profile"]
    wl, wr = profile_half_widths(prof)
    xi, yl, yr = wall_samples(prof["shape"], prof["stations"], wl, wr)
    rail = s["trumpet"]["rail_length"]
    radius = s["vehicle"]["sheave"]["radius"]

    x = np.asarray(cols["x"])
    phi_t = np.asarray(cols["phi_T"])
    if "y_S" in cols:
        y_s = np.asarray(cols["y_S"])
    else:
        y_s = s["vehicle"]["sheave"]["distance"] * np.sin(np.asarray(cols["phi_1"]))
    f_n = np.asarray(cols["F_N"])
    f_rail = np.asarray(cols["F_N_rail"]) if "F_N_rail" in cols else np.zeros_like(f_n)
    f_trumpet = f_n - f_rail
    k = int(np.argmax(np.abs(phi_t)))  # the output row of the largest deflection

    fig = Figure(figsize=(11.0, 6.0), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax2 = ax.twinx()

    # rope axis, hinge and stations (where a polyline's force steps sit)
    ax.axhline(0.0, color="0.6", lw=0.8, ls=":", zorder=0)
    for st in prof["stations"][1:-1]:
        ax.axvline(-st, color="0.7", lw=0.8, ls="--", zorder=2)
    # trumpet undeflected and at its largest deflection
    for eta in (yl, -yr):
        ax.plot(*_world(xi, eta, 0.0), color=BROWN, lw=1.6)
        ax.plot(*_world(xi, eta, phi_t[k]), color="black", lw=1.6)
    # fixed guide rail beyond the hinge
    for yw in (yl[0], -yr[0]):
        ax.plot([0.0, rail], [yw, yw], color="0.35", lw=3.0, solid_capstyle="butt")
    ax.plot([0.0], [0.0], marker="o", color="black", ms=5, zorder=5)
    ax.annotate("hinge L", (0.0, 0.0), xytext=(4, -12), textcoords="offset points", fontsize=8)
    # sheave path
    if radius > 0.0:
        for sign in (1.0, -1.0):
            ax.plot(x, y_s + sign * radius, color=LIGHT_BLUE, lw=1.0)
    ax.plot(x, y_s, color=BLUE, lw=1.4)
    # contact force along x
    ax2.plot(x, f_trumpet / 1e3, color=RED, lw=1.4)
    if np.any(f_rail > 0.0):
        ax2.plot(x, f_rail / 1e3, color=RED, lw=1.4, ls="--")

    ax.set_xlabel("x, along travel [m]   (trumpet x < 0, guide rail x > 0)")
    ax.set_ylabel("y, transverse [m]")
    ax2.set_ylabel("contact force F_N [kN]", color=RED)
    ax2.tick_params(axis="y", colors=RED)
    fmax = float(np.nanmax(f_n)) if len(f_n) else 0.0
    ax2.set_ylim(0.0, 1.15 * fmax / 1e3 if fmax > 0.0 else 1.0)
    ax.set_xlim(float(x[0]), float(x[-1]))
    ax.grid(True, color="0.92", lw=0.6)

    t_k = float(cols["t"][k])
    handles = [
        Line2D([], [], color=BROWN, lw=1.6, label="trumpet, undeflected"),
        Line2D([], [], color="black", lw=1.6,
               label=f"trumpet at largest deflection (phi_T = {phi_t[k]:+.4f} rad, t = {t_k:.3f} s)"),
        Line2D([], [], color="0.35", lw=3.0, label="fixed guide rail"),
        Line2D([], [], color=BLUE, lw=1.4, label="sheave centre path y_S(x)"),
        Line2D([], [], color="0.7", lw=0.8, ls="--", label="profile stations (undeflected)"),
    ]
    if radius > 0.0:
        handles.append(Line2D([], [], color=LIGHT_BLUE, lw=1.0, label=f"sheave rim (radius {radius:g} m)"))
    handles += [Line2D([], [], color=RED, lw=1.4, label="F_N on the trumpet"),
                Line2D([], [], color=RED, lw=1.4, ls="--", label="F_N on the rail")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 0.0))

    head = f"{name}: {title}" if name and title else (name or title or "terminal entry")
    contact = s["contact"]["model"]
    figures = (f"peak F_N trumpet {summ.get('peak_contact_force_trumpet', float('nan')) / 1e3:.2f} kN, "
               f"rail {summ.get('peak_contact_force_rail', float('nan')) / 1e3:.2f} kN;  "
               f"max |phi_T| {summ.get('max_trumpet_angle', float('nan')):.4f} rad;  "
               f"energy transferred {summ.get('energy_transferred', float('nan')):.1f} J;  "
               f"damper work {summ.get('damper_work', float('nan')):.1f} J")
    ax.set_title(f"{head}\n{figures}   [{contact} contact, {s['speed']:g} m/s]", fontsize=10)
    fig.subplots_adjust(left=0.08, right=0.92, top=0.88, bottom=0.2)
    return fig


def figure_bytes(fig: Figure, fmt: str = "png") -> bytes:
    """Render a figure in memory, so that a failing render writes nothing."""
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt)
    return buf.getvalue()


def plot_format(path) -> str:
    fmt = Path(path).suffix.lower().lstrip(".")
    return fmt if fmt in PLOT_FORMATS else ""


def save_entry_plot(result, path, name: str = "", title: str = "") -> None:
    fmt = plot_format(path) or "png"
    atomic_write_bytes(path, figure_bytes(entry_figure(result, name, title), fmt))


def learning_curve_figure(groups: dict, reference: dict | None = None) -> Figure:
    """Validation return against timesteps: one panel per group (e.g. per
    algorithm), one line per run.

    ``groups``: panel title -> {label: evaluations.csv path} (training/train.py's
    columns); ``reference``: label -> a constant return drawn as a dashed line
    in every panel (e.g. best-passive on the same validation suite)."""
    import csv

    n = max(1, len(groups))
    fig = Figure(figsize=(4.6 * n, 4.0), dpi=110)
    FigureCanvasAgg(fig)
    for j, (title, runs) in enumerate(groups.items()):
        ax = fig.add_subplot(1, n, j + 1)
        for label, path in runs.items():
            with open(path) as f:
                rows = list(csv.DictReader(f))
            ax.plot([float(r["timesteps"]) for r in rows], [float(r["mean_return"]) for r in rows],
                    marker="o", ms=3, label=label)
        for label, value in (reference or {}).items():
            ax.axhline(value, ls="--", color="k", lw=1, label=label)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("timesteps")
        if j == 0:
            ax.set_ylabel("mean return, validation suite")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
