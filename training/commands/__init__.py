"""Subcommands of ``terminal-entry``, one module each.

A command module defines ``HELP`` (one line for the command list),
``add_arguments(parser)`` and ``run(args) -> int`` (the exit status), and is
listed in ``training.cli.COMMANDS``. Keep module import light (import the
simulator inside ``run``) so that ``terminal-entry --help`` stays quick.

Conventions shared by all commands: bad input raises
:class:`envs.physics.params.ScenarioError` (``key: reason``; exit status 2),
checked before anything runs; a run that cannot go on raises
:class:`envs.physics.run.SimulationError` (exit status 1); the dispatcher turns
either into one line on stderr.
"""
from __future__ import annotations

import importlib.util
import os
from pathlib import Path

from terminal_entry.envs.physics.params import ScenarioError, parse_value

PROJECT = Path(__file__).resolve().parents[2]


def recorded_path(path) -> str:
    """``path`` as a run's ``args.json`` records it: relative to the project
    where it lies inside it (``configs/ppo.yml``: the record reads the same
    on every checkout), else as given."""
    try:
        return str(Path(path).resolve().relative_to(PROJECT))
    except ValueError:
        return str(path)


def add_set_argument(parser) -> None:
    parser.add_argument(
        "--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
        help="override a scenario key by its dotted path, e.g. --set speed=6 "
             "--set vehicle.bodies.1.masses.0.mass=700 "
             "--set trumpet.profile.half_width=[0.02,0.04,0.08,0.13] (repeatable; the last wins)")


def parse_sets(items) -> dict:
    """``['a.b=1', ...]`` -> ``{'a.b': 1, ...}``; values parsed as YAML scalars or flow lists."""
    out = {}
    for item in items:
        key, eq, text = item.partition("=")
        key = key.strip()
        if not eq or not key:
            raise ScenarioError("--set", f"expected KEY=VALUE, got {item!r}")
        try:
            out[key] = parse_value(text)
        except ScenarioError as e:  # parse_value does not know the key
            raise ScenarioError(key, e.reason) from None
    return out


def int_option(option, minimum: int = 1, exponent: bool = False):
    """A parser of an integer option that is at least ``minimum``; bad values
    raise ScenarioError naming the option. ``exponent``: also take ``2e6``
    (through float, for timestep counts)."""
    def parse(text):
        try:
            v = int(float(text)) if exponent else int(text)
        except ValueError:
            raise ScenarioError(option, f"expected an integer, got {text!r}") from None
        if v < minimum:
            raise ScenarioError(option, f"expected an integer >= {minimum}, got {v}")
        return v
    return parse


def check_output_dir(path, option: str) -> Path:
    """A folder that exists or can be created, checked before the run (so that
    a long run does not end in an unwritable output)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ScenarioError(option, f"{str(path)!r} exists and is not a directory")
    base = path.absolute()
    while not base.exists():
        base = base.parent
    if not base.is_dir():
        raise ScenarioError(option, f"{str(base)!r} is not a directory")
    if not os.access(base, os.W_OK | os.X_OK):
        raise ScenarioError(option, f"{str(base)!r} is not writable")
    return path


def check_output_file(path, option: str) -> Path:
    """A regular file or a new path in a writable folder (a symlink, FIFO,
    device or directory is refused: the atomic rename would replace it)."""
    from terminal_entry.envs.physics.run import check_regular_target
    path = Path(path)
    try:
        check_regular_target(path)
    except OSError as e:
        raise ScenarioError(option, f"{str(path)!r} is {e.strerror}") from None
    check_output_dir(path.absolute().parent, option)
    return path


def check_contact_available(scenario) -> None:
    """The rigid mode lives in envs/physics/reference.py; say so if it is absent
    rather than failing with an ImportError after validation."""
    if scenario.data["contact"]["model"] == "rigid" and importlib.util.find_spec("terminal_entry.envs.physics.reference") is None:
        raise ScenarioError("contact.model", "the rigid mode is not available in this installation "
                                             "(envs/physics/reference.py is missing); use compliant")


def add_iteration_arguments(parser, config: str, run_root: str, workers_help: str) -> None:
    """The options shared by the iterated imitation commands (``imitate``,
    ``plan-values``): config file, seed, run folder, workers, and the three
    overrides of :func:`iteration_overrides`."""
    parser.add_argument("--config", metavar="FILE", help=f"YAML keyed by TerminalEntry-v0 (default: {config})")
    parser.add_argument("--seed", default="0", metavar="S", help="random seed (default 0)")
    parser.add_argument("--out", metavar="DIR", help=f"run folder (default: {run_root}/TerminalEntry-v0_SEED/)")
    parser.add_argument("--workers", default="1", metavar="K", help=f"{workers_help} (default 1)")
    parser.add_argument("--iterations", metavar="N", help="iterations (overrides the config's)")
    parser.add_argument("--episodes", metavar="N", help="training entries per iteration (overrides the config's)")
    parser.add_argument("--validation-episodes", metavar="N", help="validation entries (0: none; overrides the config's)")


def add_resume_argument(parser, total: str = "iterations") -> None:
    parser.add_argument("--resume", metavar="RUN_DIR", help=f"go on from this run's last finished {total[:-1]} to "
                                                       f"--{total} (its own settings otherwise)")


def resume_settings(args, cfg: dict, run_seed: int, done: int, labelled: int | None = None,
                    total: str = "iterations", fixed=("config", "out", "episodes", "validation_episodes")) -> dict:
    """A resumed run's settings ``cfg`` (read from its folder) with
    ``--iterations`` (``--<total>``) applied. The options that would change
    the run (``fixed``: config, folder, entries; and the seed) are refused;
    so is a total that adds nothing to the ``done`` iterations (and, where a
    fit was cut short, one below the ``labelled`` iterations)."""
    for opt in fixed:
        if getattr(args, opt) is not None:
            raise ScenarioError("--" + opt.replace("_", "-"), "cannot change with --resume (the run's own "
                                                              "settings are used)")
    if args.seed != "0" and int_option("--seed", 0)(args.seed) != run_seed:
        raise ScenarioError("--seed", "cannot change with --resume (the run's own settings are used)")
    if getattr(args, total):
        cfg[total] = int_option("--" + total, 1)(getattr(args, total))
    labelled = done if labelled is None else labelled
    if cfg[total] < labelled or (cfg[total] <= done and labelled <= done):
        raise ScenarioError("--" + total, f"the run has done {done} {total}"
                            + (f" and labelled {labelled}" if labelled > done else "") + "; give a larger total")
    return cfg


def iteration_overrides(args) -> dict:
    """The config keys that ``--iterations``, ``--episodes`` and
    ``--validation-episodes`` override (None: not given)."""
    return {"iterations": int_option("--iterations", 1)(args.iterations) if args.iterations else None,
            "episodes": int_option("--episodes", 1)(args.episodes) if args.episodes else None,
            "validation_episodes": (int_option("--validation-episodes", 0)(args.validation_episodes)
                                    if args.validation_episodes is not None else None)}


def fresh_run_dir(out, default) -> Path:
    """``--out`` (or ``default``), checked writable and not holding a finished run."""
    run_dir = check_output_dir(out if out else default, "--out")
    if (run_dir / "status.json").is_file():
        raise ScenarioError("--out", f"{str(run_dir)!r} already holds a run; choose another --out / --seed")
    return run_dir
