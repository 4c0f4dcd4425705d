"""The rope's lateral give across its stiffness (docs/model.md, section 6).

Runs study-convention entries (0.2 rad lowest-mode swing, phase 2 pi/3 at the
mouth) with the rope compliant, its stiffness k = T (1/a + 1/b) swept by the
tension T with the grip at the mouth a = 30 m past the last tower and
b = 4.74 m before the station's first rope sheave (0.5 m past the rail's
end), 5 % damping, in both settings of rope.stiffness_at: ``mouth`` (k held
at that value) and ``grip`` (the supports fixed in space: k follows the grip,
soft at the mouth, stiff at the sheave); and the rigid-rod limit of the
``mouth`` setting (T = 1e7 N, a = b = 0.1 m: k = 2e8 N/m). Compliant contact.
Prints a Markdown table (T = 1e5, 2e5, 5e5 N, the limit) and writes a chart
of the whole sweep against k at the mouth.

    python benchmarks/rope_compliance.py [--out docs/rope_compliance.png]
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from terminal_entry.envs.physics.chain import rope_stiffness
from terminal_entry.envs.physics.params import load_scenario
from terminal_entry.envs.physics.run import SimulationError, simulate
from terminal_entry.training.study import phase_at_start, study_scenario

SPAN_BEFORE, SPAN_AFTER, ZETA = 30.0, 4.74, 0.05
TENSIONS = (2e4, 5e4, 1e5, 2e5, 5e5, 1e6, 2e6, 5e6, 1e7)
TABLE_TENSIONS = (1e5, 2e5, 5e5)
SETTINGS = ("mouth", "grip")
RIGID_LIMIT = {"rope.tension": 1e7, "rope.support_before": 0.1, "rope.support_after": 0.1}


def entries():
    """name -> a validated scenario in compliant contact, study swing convention."""
    out = {n: study_scenario(n, "compliant") for n in ("reference", "speed_6", "rigid")}
    for name in ("gondola", "chair"):
        s = load_scenario(name, {"swing.amplitude": 0.2, "swing.phase": 0.0})
        out[name] = s.replace({"swing.phase": phase_at_start(s)})
    return out


def rope(over: dict):
    return {"rope.model": "compliant", "rope.damping_ratio": ZETA, **over}


def measure(s) -> dict:
    try:
        r = simulate(s)
    except SimulationError as e:        # a soft rope may carry the sheave out of the mouth
        return {"error": str(e)}
    sm = r.summary
    return {"peak": sm["peak_contact_force"], "peak_trumpet": sm["peak_contact_force_trumpet"],
            "phiT": sm["max_trumpet_angle"], "rope_work": float(r.columns["W_rope"][-1]),
            "energy_out": sm["energy_transferred"], "e0": float(r.columns["E_vehicle"][0]),
            "a_y_g": sm["max_lateral_acceleration_g"], "u_max": float(np.abs(r.columns["u_grip"]).max())}


def with_phase(s, over):
    """The entry with the rope keys set and the phase re-fixed at the mouth
    for the coupled mode (its period is longer than the rigid rod's)."""
    t = s.replace(over)
    return t.replace({"swing.phase": phase_at_start(t)})


def sweep():
    """name -> (rigid rod, {setting: [(T, k at the mouth, measures)]})."""
    rows = {}
    for name, s in entries().items():
        rod = measure(s)
        series = {}
        for at in SETTINGS:
            pts = []
            for T in TENSIONS:
                over = rope({"rope.tension": T, "rope.support_before": SPAN_BEFORE,
                             "rope.support_after": SPAN_AFTER, "rope.stiffness_at": at})
                t = with_phase(s, over)
                pts.append((T, rope_stiffness(t.data["rope"]), measure(t)))
            if at == "mouth":
                t = with_phase(s, rope(RIGID_LIMIT))
                pts.append((RIGID_LIMIT["rope.tension"], rope_stiffness(t.data["rope"]), measure(t)))
            series[at] = pts
        rows[name] = (rod, series)
    return rows


def table(rows) -> str:
    lines = ["| entry | rope | T [kN] | k at mouth [N/m] | peak F_N [kN] | / rigid rod | max abs(phi_T) / rod "
             "| rope drive work [J] | energy out [J] | max abs(a_y) [g] | max abs(u) [mm] |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, (rod, series) in rows.items():
        lines.append(f"| {name} | rigid rod | | | {rod['peak'] / 1e3:.1f} | 1 | 1 | {rod['rope_work']:.0f} | "
                     f"{rod['energy_out']:.0f} | {rod['a_y_g']:.2f} | 0 |")
        for at, pts in series.items():
            for i, (T, k, m) in enumerate(pts):
                limit = at == "mouth" and i == len(pts) - 1
                if T not in TABLE_TENSIONS and not limit:
                    continue
                label = "limit" if limit else at
                if "error" in m:
                    lines.append(f"| {name} | {label} | {T / 1e3:g} | {k:.3g} | sheave outside the mouth | | | | | | |")
                    continue
                lines.append(f"| {name} | {label} | {T / 1e3:g} | {k:.3g} | {m['peak'] / 1e3:.1f} | "
                             f"{m['peak'] / rod['peak']:.3f} | {m['phiT'] / rod['phiT']:.3f} | {m['rope_work']:.0f} | "
                             f"{m['energy_out']:.0f} | {m['a_y_g']:.2f} | {1e3 * m['u_max']:.1f} |")
    return "\n".join(lines)


def chart(rows, path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 2, figsize=(10.5, 7.5), sharex=True)
    panels = (("peak", "peak F_N / rigid rod", True), ("phiT", "max |phi_T| / rigid rod", True),
              ("rope_work", "rope drive work into the swing [kJ]", False), ("a_y_g", "max |a_y| carrier [g]", False))
    style = {"mouth": "o-", "grip": "s--"}
    for (key, label, ratio), a in zip(panels, ax.ravel()):
        for j, (name, (rod, series)) in enumerate(rows.items()):
            color = f"C{j}"
            for at, pts in series.items():
                ok = [(k, m) for _, k, m in pts if "error" not in m]
                k = np.array([kk for kk, _ in ok])
                v = np.array([m[key] for _, m in ok])
                if ratio:
                    v = v / rod[key]
                elif key == "rope_work":
                    v = v / 1e3
                a.semilogx(k, v, style[at], color=color, ms=3, lw=1,
                           label=f"{name} ({at})" if key == "peak" else None)
            ref = 1.0 if ratio else (rod[key] / 1e3 if key == "rope_work" else rod[key])
            a.axhline(ref, color=color, lw=0.6, ls=":")
        a.set_ylabel(label)
        a.grid(True, which="both", lw=0.3)
    for a in ax[1]:
        a.set_xlabel("rope lateral stiffness at the mouth k = T (1/a + 1/b) [N/m]")
    ax[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle("Lateral rope compliance, a = 30 m, b = 4.74 m at the mouth, 5 % damping\n"
                 "solid: k held at the mouth; dashed: k follows the grip; dotted: the rigid rod")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/rope_compliance.png", help="chart path")
    args = ap.parse_args(argv)
    rows = sweep()
    print(table(rows))
    chart(rows, args.out)
    print(f"\nwrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
