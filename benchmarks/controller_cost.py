"""What a controller costs to run: simulated time against wall time.

    python benchmarks/controller_cost.py [--specs learned,mpc] [--entries 10] [--repeats 3]
    python benchmarks/controller_cost.py --spec mpc --spec "mpc:mass=auto,loads=auto" --entries 6

(``--spec``, repeatable, takes a spec whose settings hold commas.)

Each spec runs on the first ``--entries`` entries of the ``validation``
suite in this process, one entry at a time (``chunk=1``: a terminal
controls one vehicle), after one entry to compile; ``--repeats`` rounds,
interleaved, so every spec meets the same machine load. Prints per spec the
wall time per control step [ms] and the real-time factor (simulated seconds
per wall second: above 1, faster than real time; the environment's own
stepping included) over the rounds, min to max, the slowest entry's
factor (a terminal must meet it on every entry, not on average), the
control steps its model rollouts took per control step (the same every
round), and the decision latency: the wall time of the controller's own
call at each control step (its replans and estimate, not the plant's
step), its 99th percentile and its largest, against the control period,
and how many decisions of a round missed their deadline (the next control
step; with ``delay=D``, D control steps after the call).
A controller that acts from the state sampled at a control step must have
its command by the next one (``delay=D``: D periods later), so the
largest latency, not the average, is what a terminal's computer must
meet. For a model-based controller also the most wall time per model
step among its calls of 500 model steps or more: a ``budget=S`` replan
takes about S times that, the figure to size S for a machine by (printed:
the budget that fits 80 % of one control period at the largest of them).
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from terminal_entry.agents import make_agent  # noqa: E402
from terminal_entry.agents.rollout import rollout  # noqa: E402
from terminal_entry.training import evaluate as E  # noqa: E402


class Latency:
    """Times every ``predict`` / ``predict_rows`` call of a controller, with
    the model steps it took (0 without a model)."""

    def __init__(self, ctrl):
        self.times, self.steps = [], []
        self.stats = getattr(ctrl, "stats", {})
        for name in ("predict", "predict_rows"):
            f = getattr(ctrl, name, None)
            if f is not None:
                setattr(ctrl, name, self._timed(f))

    def _timed(self, f):
        def call(*a, **k):
            s0 = self.stats.get("model_steps", 0)
            t0 = time.perf_counter()
            out = f(*a, **k)
            self.times.append(time.perf_counter() - t0)
            self.steps.append(self.stats.get("model_steps", 0) - s0)
            return out
        return call


def deadline(ctrl, dt: float) -> float:
    """When a decision must be ready [s]: by the next control step, or with
    ``delay=D`` (a replan begun D steps ahead) D steps after its call."""
    st = getattr(ctrl, "settings", None)
    return max(1, int(st.get("delay", 0) or 0) if isinstance(st, dict) else 1) * dt


def timed_rollout(ctrl, entries):
    """(rollout result, wall seconds, simulated seconds) of ``ctrl`` on
    ``entries``, one entry at a time (``chunk=1``), in this process."""
    t0 = time.perf_counter()
    res = rollout(ctrl, entries, chunk=1)
    wall = time.perf_counter() - t0
    return res, wall, float(sum(s["t"] for s in res.summaries))


def cost(ctrl, entries) -> tuple[float, float, float, float]:
    """(wall ms per control step, real-time factor, model steps per control
    step: the control steps its model rollouts took, 0 for a controller
    without a model, the slowest entry's real-time factor: what a terminal
    must meet) of one round, the entries timed one by one."""
    stats = getattr(ctrl, "stats", {})
    m0 = stats.get("model_steps", 0)
    walls, sims, steps = [], [], 0
    for e in entries:
        res, wall, sim = timed_rollout(ctrl, [e])
        walls.append(wall)
        sims.append(sim)
        steps += int(res.steps.sum())
    wall = sum(walls)
    return (1e3 * wall / steps, sum(sims) / wall, (stats.get("model_steps", 0) - m0) / steps,
            min(s / w for s, w in zip(sims, walls)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--specs", default=None, help="comma-separated specs (default learned,mpc)")
    ap.add_argument("--spec", action="append", default=[], help="one spec, repeatable (settings with commas)")
    ap.add_argument("--entries", type=int, default=10, help="the first N validation entries (100: all)")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    entries = E.suite_entries("validation")[:a.entries]
    specs = [s for s in (a.specs or "").split(",") if s] + a.spec or ["learned", "mpc"]
    ctrls = {s: make_agent(s, E.make_env()) for s in specs}
    for c in ctrls.values():
        rollout(c, entries[:1], chunk=1)                 # compile
    lat = {s: Latency(c) for s, c in ctrls.items()}      # after compiling: its calls are not timed
    dt = E.make_env().core.control_dt
    dt_ms = 1e3 * dt
    runs = {s: [] for s in ctrls}
    lats = {s: [] for s in ctrls}
    for _ in range(a.repeats):
        for s, c in ctrls.items():
            lat[s].times.clear()
            lat[s].steps.clear()
            runs[s].append(cost(c, entries))
            t, n = np.array(lat[s].times), np.array(lat[s].steps)
            big = n >= 500
            per = 1e6 * (t[big] / n[big]).max() if big.any() else np.nan
            late = int((t > deadline(c, dt)).sum())
            lats[s].append((1e3 * np.percentile(t, 99), 1e3 * t.max(), per, late, len(t)))
    print(f"{a.entries} validation entries, {a.repeats} rounds, one process, load average "
          f"{os.getloadavg()[0]:.2f} at the end")
    for s, r in runs.items():
        ms, rtf, model, worst = zip(*r)
        print(f"{s:>26}: {min(ms):8.3f} to {max(ms):8.3f} ms per control step, real-time factor "
              f"{min(rtf):8.2f} to {max(rtf):8.2f} (slowest entry {min(worst):6.2f} to {max(worst):6.2f}), "
              f"{model[0]:7.0f} model steps per control step")
        p99, top, per, late, calls = zip(*lats[s])
        step_cost = "" if np.isnan(per).all() else \
            (f"; {np.nanmin(per):.1f} to {np.nanmax(per):.1f} us per model step at most, in calls of 500 or more: "
             f"budget={int(0.8 * dt_ms * 1e3 / np.nanmax(per))} fits 80 % of a control period here "
             "(times D with delay=D)")
        print(f"{'':>26}  decision latency: 99th percentile {min(p99):7.2f} to {max(p99):7.2f} ms, largest "
              f"{min(top):7.2f} to {max(top):7.2f} ms (control period {dt_ms:g} ms), past the deadline of "
              f"{1e3 * deadline(ctrls[s], dt):g} ms: {min(late)} to {max(late)} of {calls[0]} decisions{step_cost}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
