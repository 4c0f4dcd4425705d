"""Re-run the source study's entries (training/study.py) and chart them.

Writes into DIR, per entry, ENTRY.csv (time series, docs/model.md, section 9) and ENTRY.png
(the study-style chart), and one summary table, summary.md and summary.csv:
peak contact force on the trumpet and on the rail [N], impulse on the trumpet
[N s], contact duration on the trumpet [s], number of trumpet contacts,
largest trumpet deflection max |phi_T| [rad], energy transferred (vehicle
energy in minus out, E_vehicle + E_contact) [J], damper work [J] and the
carrier's largest lateral and vertical accelerations [g].

The default contact model is rigid, the event-driven reference; compliant is
the fast fixed-step model. --set applies to every entry. The study is written
whole or not at all: files are produced in a staging folder inside DIR and
moved into place once every entry has run (an existing file of the same name
is replaced).
"""
from __future__ import annotations

import csv
import io
import os
import shutil
import sys
import tempfile
from pathlib import Path

from terminal_entry.envs.physics.params import ScenarioError

from . import add_set_argument, check_contact_available, check_output_dir, parse_sets

HELP = "re-run the study's entries: per-entry CSV and chart, plus a summary table"

# summary key (envs.physics.run.summarize) -> (Markdown header, format)
SUMMARY_COLUMNS = {
    "peak_contact_force_trumpet": ("peak F_N trumpet [N]", "{:.0f}"),
    "peak_contact_force_rail": ("peak F_N rail [N]", "{:.0f}"),
    "impulse": ("impulse [N s]", "{:.1f}"),
    "contact_time": ("contact duration [s]", "{:.3f}"),
    "n_contacts": ("contacts", "{:d}"),
    "max_trumpet_angle": ("max abs(phi_T) [rad]", "{:.4f}"),
    "energy_transferred": ("energy transferred [J]", "{:.2f}"),
    "damper_work": ("damper work [J]", "{:.2f}"),
    "max_lateral_acceleration_g": ("max abs(a_y) carrier [g]", "{:.2f}"),
    "max_vertical_acceleration_g": ("max abs(a_z) carrier [g]", "{:.2f}"),
}


def add_arguments(p) -> None:
    p.add_argument("--out", required=True, metavar="DIR", help="folder for the outputs (created if needed)")
    p.add_argument("--contact", choices=("rigid", "compliant"), default="rigid",
                   help="contact model (default: rigid, the reference)")
    p.add_argument("--entries", nargs="+", metavar="ENTRY",
                   help="run only these entries (default: all of training/study.py)")
    add_set_argument(p)


def _swing_text(swing: dict) -> str:
    if "amplitude" in swing:
        return f"lowest mode, amplitude {swing['amplitude']:.4g} rad, phase {swing['phase']:.4g} rad at t = 0"
    return "angles " + ", ".join(f"{a:.4g}" for a in swing["angles"]) + " rad at t = 0"


def summary_markdown(rows, contact: str, convention: str, sets) -> str:
    lines = ["# Terminal-entry study: summary", "",
             f"Contact model: {contact}. Each entry is the `reference` parameter set with the "
             f"changes its title names. {convention}"]
    if sets:
        lines.append("Overrides applied to every entry: " + ", ".join(f"`{s}`" for s in sets) + ".")
    lines += ["", "| entry | " + " | ".join(h for h, _ in SUMMARY_COLUMNS.values()) + " |",
              "|---|" + "---:|" * len(SUMMARY_COLUMNS)]
    for name, _, summ, _ in rows:
        cells = [fmt.format(summ[k]) for k, (_, fmt) in SUMMARY_COLUMNS.items()]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", "Impulse, contact duration and contacts are the trumpet's (the rail's are left out). "
              "Energy transferred: the vehicle's energy (E_vehicle + E_contact) at the start minus at "
              "the end; it can be negative, the rope drive doing work through the tapered walls. "
              "Peaks are taken over every integration step.", "", "Entries:", ""]
    lines += [f"- `{name}`: {title} (swing: {_swing_text(swing)})" for name, title, _, swing in rows]
    return "\n".join(lines) + "\n"


def summary_csv(rows, contact: str) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["entry", *SUMMARY_COLUMNS, "contact", "title"])
    for name, title, summ, _ in rows:
        w.writerow([name, *(repr(summ[k]) for k in SUMMARY_COLUMNS), contact, title])
    return buf.getvalue()


def swing_convention(study, sets) -> str:
    """The study's swing convention in words (training/study.py states it)."""
    if any(s.startswith("swing") for s in sets):
        return "The initial swing is set by --set (below)."
    amp = getattr(study, "SWING_AMPLITUDE", None)
    phase = getattr(study, "PHASE_AT_MOUTH", None)
    if amp is None or phase is None:
        return "The initial swing is listed with each entry."
    return (f"The same carrier swing for all: the lowest mode, amplitude {amp:g} rad of the carrier, "
            f"phase {phase:.4f} rad when the sheave reaches the mouth (so the phase at t = 0, "
            f"listed with each entry, depends on speed and vehicle; see training/study.py).")


def run(args) -> int:
    from tqdm import tqdm

    from terminal_entry.envs.physics.run import SimulationError, atomic_write_text, simulate

    from .. import study
    from ..plots import atomic_write_bytes, entry_figure, figure_bytes
    from ..study import STUDY_ENTRIES, study_scenario

    out = check_output_dir(args.out, "--out")
    names = list(STUDY_ENTRIES) if not args.entries else list(dict.fromkeys(args.entries))
    for n in names:
        if n not in STUDY_ENTRIES:
            raise ScenarioError("--entries", f"unknown entry {n!r} (known: {', '.join(STUDY_ENTRIES)})")
    overrides = parse_sets(args.sets)
    # every scenario is validated before the first entry runs
    scenarios = {n: study_scenario(n, args.contact, overrides) for n in names}
    for s in scenarios.values():
        check_contact_available(s)

    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=out, prefix=".staging-"))
    done = False
    try:
        rows = []
        # disable=None: the bar shows on a terminal and stays out of logs and pipes
        with tqdm(names, desc=f"study ({args.contact})", unit="entry", file=sys.stderr,
                  disable=None, leave=False) as bar:
            for name in bar:
                bar.set_postfix_str(name)
                title = STUDY_ENTRIES[name][0]
                try:
                    result = simulate(scenarios[name])
                except SimulationError as e:
                    raise SimulationError(f"entry {name!r}: {e}") from None
                result.to_csv(staging / f"{name}.csv")
                atomic_write_bytes(staging / f"{name}.png", figure_bytes(entry_figure(result, name, title)))
                rows.append((name, title, result.summary, scenarios[name].data["swing"]))
        atomic_write_text(staging / "summary.md",
                          summary_markdown(rows, args.contact, swing_convention(study, args.sets), args.sets))
        atomic_write_text(staging / "summary.csv", summary_csv(rows, args.contact))
        written = sorted(p.name for p in staging.iterdir())
        for fname in written:
            os.replace(staging / fname, out / fname)
        done = True
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        if not done and created:  # a failed study leaves no trace, not even its folder
            shutil.rmtree(out, ignore_errors=True)

    print((out / "summary.md").read_text(), end="")
    print(f"\nwrote {len(written)} files to {out}/: " + ", ".join(written))
    return 0
