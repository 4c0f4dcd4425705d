"""Simulate one terminal entry and write its time series (docs/model.md, section 9).

SCENARIO is a YAML scenario file (docs/model.md, section 10, merged over the
`reference` parameter set) or the name of a parameter set (reference, chair,
gondola, gondola_double); without it, the `reference` set. --set overrides any
dotted key after the file. The contact model is the scenario's
`contact.model` (--set contact.model=rigid for the event-driven reference).

Exit status: 0 done; 2 bad input (nothing runs, nothing is written); 1 the run
stopped (the mouth too narrow for the swing, a blow-up; nothing is written).
"""
from __future__ import annotations

from pathlib import Path

from terminal_entry.envs.physics.params import PARAMETER_SETS, ScenarioError

from . import add_set_argument, check_contact_available, check_output_file, parse_sets

HELP = "simulate one entry: scenario file in, time-series CSV (docs/model.md, section 9) (and a chart) out"


def add_arguments(p) -> None:
    p.add_argument("scenario", nargs="?", metavar="SCENARIO",
                   help="scenario YAML file or parameter-set name (default: reference)")
    add_set_argument(p)
    p.add_argument("--out", metavar="RUN.csv",
                   help="time-series CSV to write (default: NAME.csv in the current folder, NAME the "
                        "scenario file's stem or the parameter set's name, e.g. reference.csv)")
    p.add_argument("--plot", metavar="CHART.png",
                   help="also write the study-style chart (.png, .pdf or .svg)")


def scenario_source(arg):
    """A parameter-set name stays a name; anything else is a file path, which must exist."""
    if arg is None or arg in PARAMETER_SETS:
        return arg
    path = Path(arg)
    if not path.is_file():
        what = "no such file" if not path.exists() else "not a file"
        raise ScenarioError("SCENARIO", f"{arg!r}: {what}, and not a parameter set "
                                        f"(known: {', '.join(PARAMETER_SETS)})")
    return path


def run(args) -> int:
    from terminal_entry.envs.physics.params import load_scenario
    from terminal_entry.envs.physics.run import simulate

    from terminal_entry.envs.physics.run import atomic_write_many

    from ..plots import entry_figure, figure_bytes, plot_format

    # everything that can be refused is refused before the run
    name = Path(args.scenario).stem if args.scenario else "reference"
    out = check_output_file(args.out if args.out else f"{name}.csv", "--out")
    plot = check_output_file(args.plot, "--plot") if args.plot else None
    if plot is not None and not plot_format(plot):
        raise ScenarioError("--plot", f"unsupported chart format {plot.suffix or '(none)'!r}; use .png, .pdf or .svg")
    scenario = load_scenario(scenario_source(args.scenario), parse_sets(args.sets))
    check_contact_available(scenario)

    result = simulate(scenario)
    files = {out: result.csv_bytes()}
    if plot is not None:
        title = ", ".join(args.sets) or "terminal entry"
        title = title if len(title) <= 90 else title[:87] + "..."
        files[plot] = figure_bytes(entry_figure(result, name, title), plot_format(plot))
    atomic_write_many(files)      # the CSV and the chart together, or neither

    s = result.summary
    print(f"wrote {out} ({len(result)} rows, {s.get('n_contacts', 0)} trumpet contact(s), "
          f"peak F_N trumpet {s.get('peak_contact_force_trumpet', float('nan')):.0f} N, "
          f"rail {s.get('peak_contact_force_rail', float('nan')):.0f} N, "
          f"energy transferred {s.get('energy_transferred', float('nan')):.2f} J, "
          f"carrier max |a_y| {s.get('max_lateral_acceleration_g', float('nan')):.2f} g)")
    if plot is not None:
        print(f"wrote {plot}")
    return 0
