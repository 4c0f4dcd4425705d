"""Overlay the Pareto fronts of benchmarks/design_example.sh: the same
spring-stiffness x damper-coefficient search at three hanger joint damping
settings. Writes hanger_damping_fronts.png and hanger_damping.md into the
results folder (argument; default benchmarks/results/design)."""
from __future__ import annotations

import csv
import sys
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from terminal_entry.envs.physics.run import atomic_write_text
from terminal_entry.training.design import minimized
from terminal_entry.training.design_report import save_figure
from terminal_entry.training.pareto import hypervolume, reference_point

OBJ = ("peak_mean", "energy_out")
KEYS = ("trumpet.spring.stiffness", "trumpet.damper.coefficient")
RUNS = {"1000": "hanger_damping_1000", "3000 (default)": "stiffness_damper", "10000": "hanger_damping_10000"}


def read(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return [{k: (float(v) if k in (*KEYS, "peak_mean", "peak_p95", "energy_out", "residual_swing", "return")
                     else v) for k, v in r.items()} for r in csv.DictReader(f)]


def main(root="benchmarks/results/design") -> int:
    root = Path(root)
    fronts = {lab: read(root / d / "pareto.csv") for lab, d in RUNS.items() if (root / d / "pareto.csv").is_file()}
    if not fronts:
        print(f"no pareto.csv under {root}", file=sys.stderr)
        return 1
    pts = {lab: minimized([[r[o] for o in OBJ] for r in f], OBJ) for lab, f in fronts.items()}
    ref = reference_point(*pts.values())
    fig = Figure(figsize=(7.0, 4.8), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    lines = ["# Hanger joint damping and the trumpet mounting's Pareto front", "",
             "Spring stiffness x damper coefficient, 64 `train` entries, 120 NSGA-II trials each "
             "(`bash benchmarks/design_example.sh`). Hypervolume against one shared reference point "
             f"(peak {ref[0] / 1e3:.2f} kN, energy out {-ref[1]:.1f} J).", "",
             "| hanger joint damping [N m s/rad] | front designs | lowest mean peak [kN] | most energy out [J] | "
             "best return: stiffness [N/m], damper [N s/m], return | hypervolume |",
             "|---:|---:|---:|---:|---|---:|"]
    for lab, f in fronts.items():
        f = sorted(f, key=lambda r: r["peak_mean"])
        ax.plot([r["peak_mean"] / 1e3 for r in f], [r["energy_out"] for r in f], "-o", ms=3,
                label=f"hanger joint damping {lab} N m s/rad")
        best = max(f, key=lambda r: r["return"])
        lines.append(f"| {lab} | {len(f)} | {min(r['peak_mean'] for r in f) / 1e3:.2f} | "
                     f"{max(r['energy_out'] for r in f):.1f} | {best[KEYS[0]]:.0f}, {best[KEYS[1]]:.0f}, "
                     f"{best['return']:.4f} | {hypervolume(pts[lab], ref):.4g} |")
    ax.set_xlabel("mean peak contact force [kN] (minimize)")
    ax.set_ylabel("energy taken out [J] (maximize)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, root / "hanger_damping_fronts.png")
    atomic_write_text(root / "hanger_damping.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
