"""Rendering of a terminal entry: top view of trumpet, rail and sheave, and the
contact-force trace.

:class:`Renderer` draws with matplotlib's Agg canvas into an RGB array; it
builds its figure once, draws the static parts (axes, rest position of the
trumpet, the rail) once per scenario and blits the moving parts (current
trumpet walls, sheave and its path, force traces, text) on each
:meth:`Renderer.frame`. ``update`` only appends to arrays; all drawing happens
in ``frame``.

The walls are centimetres apart over metres of length, so the top view's
transverse axis (y, in cm) is exaggerated; the factor is printed on the
figure. The sheave's radius is drawn to the same (distorted) scale, so a
circle becomes a tall ellipse; a radius of 0 is drawn as a marker.
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Ellipse

from .physics import layout as Lo
from .physics.params import Scenario, load_scenario, profile_half_widths
from .physics.profile import wall_samples

__all__ = ["Renderer", "display_available"]

_NONINTERACTIVE = {"agg", "pdf", "ps", "svg", "pgf", "cairo", "template"}


def display_available() -> bool:
    """Whether a window can plausibly be opened (a display on Linux/BSD)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


_INFO = (("t=", 5, " s  "), ("d=", 5, " N s/m  "), ("\u03c6T=", 6, " mrad  "), ("F_N=", 5, " kN  "),
         ("peak=", 5, " kN"))


def _info_text():
    """The info line's labels and units, with blank fields for the numbers."""
    return "".join(lab + " " * w + unit for lab, w, unit in _INFO)


def _info_values(t, d, phiT, fn, peak):
    return (f"{t:.3f}", "-" if d is None else f"{d:.0f}", f"{1e3 * phiT:+.2f}",
            f"{fn / 1e3:.1f}", f"{peak / 1e3:.1f}")


class _Buffer:
    """A growable float64 column store (amortized O(1) append)."""

    def __init__(self, ncols, cap=256):
        self.a = np.empty((cap, ncols))
        self.n = 0

    def clear(self):
        self.n = 0

    def append(self, *vals):
        if self.n == len(self.a):
            self.a = np.concatenate([self.a, np.empty_like(self.a)])
        self.a[self.n] = vals
        self.n += 1

    def col(self, j):
        return self.a[: self.n, j]


class Renderer:
    """Top view of the trumpet with the sheave, and the contact-force trace.

    Args:
        scenario: a :class:`Scenario` or anything :func:`load_scenario` takes.
        width, height: frame size in pixels; :meth:`frame` returns
            ``(height, width, 3)`` uint8.

    Use: ``reset(t, y)`` at the start of an episode (optionally with the new
    scenario), ``update(t, y, contact_sample, d)`` after each step (``y`` the
    physics state vector, layout ``S_*``; ``contact_sample`` the ``C_*``
    vector of :func:`envs.physics.contact.compliant_sample`, or None; ``d``
    the damper coefficient in force, N s/m), ``frame()`` for the picture.
    The renderer pickles (its figure is rebuilt on the next frame).
    """

    def __init__(self, scenario=None, width: int = 640, height: int = 480, dpi: int = 100):
        for name, v in (("width", width), ("height", height), ("dpi", dpi)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 16:
                raise ValueError(f"{name} must be an integer >= 16, got {v!r}")
        self.width, self.height, self.dpi = int(width), int(height), int(dpi)
        self._path = _Buffer(2)        # x_S, y_S [m]
        self._trace = _Buffer(3)       # t, F trumpet, F rail [N]
        self._state = None             # (t, phi_1, phi_T, d, F_N)
        self._peak = 0.0
        self._win = None
        self._fig = None
        self._set_scenario(scenario)

    # ------------------------------------------------------------ scenario
    def _set_scenario(self, scenario):
        s = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        self.scenario = s
        d = s.data
        prof = d["trumpet"]["profile"]
        wl, wr = profile_half_widths(prof)
        per = 1 if prof["shape"] == "polyline" else 24
        self._xi, self._wl, self._wr = wall_samples(prof["shape"], prof["stations"], wl, wr,
                                                    per_segment=per)
        self._a = float(d["vehicle"]["sheave"]["distance"])
        self._r = float(d["vehicle"]["sheave"]["radius"])
        self._x0 = s.x_start
        self._speed = float(d["speed"])
        self._rail = float(d["trumpet"]["rail_length"])
        self._t_end = s.t_end
        self._ylim = 100.0 * 1.6 * max(self._wl[-1], self._wr[-1], abs(self._a) * 0.3)  # cm
        self._flim = 20.0                                                                 # kN (doubles as needed)
        self._default_lims = (self._ylim, self._flim)
        self._stale = True

    # ------------------------------------------------------------ figure
    def _build(self):
        fig = Figure(figsize=(self.width / self.dpi, self.height / self.dpi), dpi=self.dpi)
        canvas = FigureCanvasAgg(fig)
        fig.set_facecolor("white")
        W, H = self.width, self.height
        fs = max(6.0, min(9.0, 9.0 * min(W / 640, H / 480)))
        self._fs = fs
        top = fig.add_axes((0.09, 0.42, 0.89, 0.47))
        bot = fig.add_axes((0.09, 0.08, 0.89, 0.22))
        for ax in (top, bot):
            ax.tick_params(labelsize=fs * 0.9, length=3, pad=2)
        top.set_ylabel("y [cm]", fontsize=fs, labelpad=1)
        top.set_xlabel("x [m] (travel \u2192)", fontsize=fs, labelpad=1)
        bot.set_ylabel("F$_N$ [kN]", fontsize=fs, labelpad=1)
        bot.set_xlabel("t [s]", fontsize=fs, labelpad=1)
        # static artists (redrawn with the background)
        self._rest_l, = top.plot([], [], color="0.6", lw=1.0, ls="--", label="trumpet at rest")
        self._rest_r, = top.plot([], [], color="0.6", lw=1.0, ls="--")
        self._rail_l, = top.plot([], [], color="k", lw=2.0, label="fixed rail")
        self._rail_r, = top.plot([], [], color="k", lw=2.0)
        self._axis_line = top.axhline(0.0, color="0.8", lw=0.6, ls=":")
        self._hinge, = top.plot([0.0], [0.0], "k^", ms=4)
        self._scale_text = fig.text(0.98, 0.905, "", ha="right", va="bottom", fontsize=fs * 0.9,
                                    color="firebrick")
        fig.text(0.09, 0.905, "top view", ha="left", va="bottom", fontsize=fs, weight="bold")
        # dynamic artists
        anim = dict(animated=True)
        self._cur_l, = top.plot([], [], color="tab:blue", lw=1.8, label="trumpet", **anim)
        self._cur_r, = top.plot([], [], color="tab:blue", lw=1.8, **anim)
        self._path_line, = top.plot([], [], color="tab:orange", lw=1.0, label="sheave path", **anim)
        self._sheave_pt, = top.plot([], [], "o", color="tab:red", ms=4, **anim)
        self._sheave_circ = Ellipse((0.0, 0.0), 1.0, 1.0, fill=False, ec="tab:red", lw=1.0,
                                    visible=self._r > 0.0, **anim)
        top.add_patch(self._sheave_circ)
        self._f_tr, = bot.plot([], [], color="tab:blue", lw=1.2, label="trumpet", **anim)
        self._f_rail, = bot.plot([], [], color="k", lw=1.2, label="rail", **anim)
        # the info line: labels and units in the background, the numbers (same
        # monospace font and position, spaces elsewhere) redrawn each frame
        self._info_labels = fig.text(0.02, 0.955, _info_text(), ha="left", va="baseline", fontsize=fs,
                                     family="monospace")
        self._info = [fig.text(0.0, 0.955, "", ha="right", va="baseline", fontsize=fs,
                               family="monospace", **anim) for _ in _INFO]
        top.legend(loc="lower left", fontsize=fs * 0.8, ncol=4, frameon=False, borderaxespad=0.2,
                   handlelength=1.5, columnspacing=1.0)
        bot.legend(loc="upper left", fontsize=fs * 0.8, ncol=2, frameon=False, borderaxespad=0.2)
        self._dynamic = (self._cur_l, self._cur_r, self._path_line, self._sheave_circ,
                         self._sheave_pt, self._f_tr, self._f_rail, *self._info)
        self._fig, self._canvas, self._top, self._bot = fig, canvas, top, bot
        self._bg = None
        self._stale = True

    def _static(self):
        """Set the static artists for the scenario and redraw the background."""
        top, bot = self._top, self._bot
        c = 100.0  # m -> cm
        self._rest_l.set_data(-self._xi, c * self._wl)
        self._rest_r.set_data(-self._xi, -c * self._wr)
        self._rail_l.set_data([0.0, self._rail], [c * self._wl[0]] * 2)
        self._rail_r.set_data([0.0, self._rail], [-c * self._wr[0]] * 2)
        span_x = (self._rail + 0.1) - (self._x0 - 0.1)
        top.set_xlim(self._x0 - 0.1, self._rail + 0.1)
        top.set_ylim(-self._ylim, self._ylim)
        bot.set_xlim(0.0, self._t_end)
        bot.set_ylim(0.0, self._flim)
        self._sheave_circ.set_visible(self._r > 0.0)
        self._sheave_circ.set_width(2.0 * self._r)
        self._sheave_circ.set_height(2.0 * c * self._r)
        # exaggeration: metres per pixel along x over metres per pixel along y
        bb = top.get_position()
        mpp_x = span_x / (bb.width * self.width)
        mpp_y = (2.0 * self._ylim / c) / (bb.height * self.height)
        self._scale_text.set_text(f"transverse scale exaggerated \u00d7{mpp_x / mpp_y:.0f}")
        # the numbers right-aligned at the end of their blank fields (monospace)
        lab = self._info_labels
        ext = lab.get_window_extent(renderer=self._canvas.get_renderer())
        room = (0.995 - lab.get_position()[0]) * self.width
        if ext.width > room:                       # shrink the line to fit the frame
            size = lab.get_fontsize() * room / ext.width
            for txt in (lab, *self._info):
                txt.set_fontsize(size)
            ext = lab.get_window_extent(renderer=self._canvas.get_renderer())
        cw = ext.width / len(lab.get_text()) / self.width
        x0 = lab.get_position()[0]
        pos = 0
        for txt, (label, w, unit) in zip(self._info, _INFO):
            pos += len(label) + w
            txt.set_x(x0 + pos * cw)
            pos += len(unit)
        self._canvas.draw()
        self._bg = self._canvas.copy_from_bbox(self._fig.bbox)
        self._stale = False

    # ------------------------------------------------------------ data
    def reset(self, t, y, scenario=None, contact_sample=None, d=None) -> None:
        """Start a new episode at (t, y); ``scenario``: the new episode's
        scenario when it changed (anything :func:`load_scenario` takes)."""
        if scenario is not None and scenario is not self.scenario:
            self._set_scenario(scenario)
        if (self._ylim, self._flim) != self._default_lims:   # each episode starts at the same scales
            self._ylim, self._flim = self._default_lims
            self._stale = True
        self._path.clear()
        self._trace.clear()
        self._peak = 0.0
        self._state = None
        self.update(t, y, contact_sample, d)

    def update(self, t, y, contact_sample=None, d=None) -> None:
        """Append the state after a step (cheap: no drawing)."""
        t = float(t)
        phi1 = float(y[Lo.S_PHI])
        x = self._x0 + self._speed * t
        ys = self._a * math.sin(phi1)
        if contact_sample is None:
            fn = frail = 0.0
        else:
            fn = float(contact_sample[Lo.C_FN])
            frail = float(contact_sample[Lo.C_FRAIL])
        self._path.append(x, ys)
        self._trace.append(t, fn - frail, frail)
        self._peak = max(self._peak, fn)
        self._state = (t, x, ys, float(y[Lo.S_PHIT]), None if d is None else float(d), fn)

    # ------------------------------------------------------------ drawing
    def frame(self) -> np.ndarray:
        """The current picture, ``(height, width, 3)`` uint8."""
        if self._fig is None:
            self._build()
        n = self._trace.n
        if n:
            fmax = max(self._trace.col(1).max(), self._trace.col(2).max()) / 1e3
            if fmax > self._flim:
                while fmax > self._flim:
                    self._flim *= 2.0
                self._stale = True
        st = self._state
        if st is not None:
            phiT = st[3]
            cT, sT = math.cos(phiT), math.sin(phiT)
            reach = 100.0 * max(abs(self._xi[-1] * sT) + max(self._wl[-1], self._wr[-1]), abs(st[2]))
            if reach > self._ylim:
                self._ylim = 1.25 * reach
                self._stale = True
        if self._stale or self._bg is None:
            self._static()
        self._canvas.restore_region(self._bg)
        c = 100.0
        if st is not None:
            t, x, ys, phiT, d, fn = st
            xi = self._xi
            for line, eta in ((self._cur_l, self._wl), (self._cur_r, -self._wr)):
                line.set_data(-xi * cT + eta * sT, c * (xi * sT + eta * cT))
            self._path_line.set_data(self._path.col(0), c * self._path.col(1))
            self._sheave_pt.set_data([x], [c * ys])
            self._sheave_circ.set_center((x, c * ys))
            tt = self._trace.col(0)
            self._f_tr.set_data(tt, self._trace.col(1) / 1e3)
            self._f_rail.set_data(tt, self._trace.col(2) / 1e3)
            for txt, v in zip(self._info, _info_values(t, d, phiT, fn, self._peak)):
                txt.set_text(v)
            for a in self._dynamic:
                a.axes.draw_artist(a) if a.axes is not None else self._fig.draw_artist(a)
        buf = np.asarray(self._canvas.buffer_rgba())
        out = buf[:, :, :3]
        if out.shape[:2] != (self.height, self.width):  # figure-size rounding: pad or crop
            fixed = np.full((self.height, self.width, 3), 255, np.uint8)
            h, w = min(self.height, out.shape[0]), min(self.width, out.shape[1])
            fixed[:h, :w] = out[:h, :w]
            return fixed
        return np.ascontiguousarray(out)

    # ------------------------------------------------------------ human mode
    def show(self, frame=None) -> bool:
        """Show ``frame`` (default: a new one) in a matplotlib window. Without a
        display or with a non-interactive backend it does nothing and returns
        False; True when shown."""
        if not display_available():
            return False
        try:
            import matplotlib
            import matplotlib.pyplot as plt
            if str(matplotlib.get_backend()).lower() in _NONINTERACTIVE:
                return False
            if frame is None:
                frame = self.frame()
            if self._win is None or not plt.fignum_exists(self._win[0].number):
                fig = plt.figure("TerminalEntry-v0", figsize=(self.width / self.dpi, self.height / self.dpi),
                                 dpi=self.dpi)
                ax = fig.add_axes((0, 0, 1, 1))
                ax.set_axis_off()
                im = ax.imshow(frame, interpolation="nearest")
                self._win = (fig, im)
                plt.show(block=False)
            else:
                self._win[1].set_data(frame)
                self._win[0].canvas.draw_idle()
            plt.pause(1e-3)
            return True
        except Exception:  # a broken GUI stack must not break the environment
            self._win = None
            return False

    def close(self) -> None:
        if self._win is not None:
            try:
                import matplotlib.pyplot as plt
                plt.close(self._win[0])
            except Exception:
                pass
            self._win = None
        self._fig = self._canvas = self._bg = None
        self._dynamic = ()

    # ------------------------------------------------------------ pickling
    _UNPICKLED = ("_fig", "_canvas", "_top", "_bot", "_bg", "_dynamic", "_win", "_rest_l",
                  "_rest_r", "_rail_l", "_rail_r", "_axis_line", "_hinge", "_scale_text",
                  "_cur_l", "_cur_r", "_path_line", "_sheave_pt", "_sheave_circ", "_f_tr",
                  "_f_rail", "_info", "_info_labels")

    def __getstate__(self):
        st = {k: v for k, v in self.__dict__.items() if k not in self._UNPICKLED}
        return st

    def __setstate__(self, st):
        self.__dict__.update(st)
        self._fig = self._canvas = self._bg = self._win = None
        self._dynamic = ()
        self._stale = True
