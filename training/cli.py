"""``terminal-entry``: the project's command line, a small dispatcher.

Each subcommand is a module (see :mod:`training.commands`); adding one is one
line in :data:`COMMANDS`. Exit status: 0 success; 2 bad input (a scenario,
``--set`` or option error: one line ``terminal-entry CMD: error: KEY: REASON``
on stderr, before anything runs); 1 a run that cannot go on (the mouth too
narrow for the swing, a blown-up simulation) or an output that cannot be
written (one line ``terminal-entry CMD: failed: ...``); 130 interrupted.
"""
from __future__ import annotations

import argparse
import importlib
import sys

# name -> module with HELP, add_arguments(parser), run(args)
COMMANDS = {
    "simulate": "terminal_entry.training.commands.simulate",
    "study": "terminal_entry.training.commands.study",
    "evaluate": "terminal_entry.training.commands.evaluate",
    "benchmark": "terminal_entry.training.commands.benchmark",
    "train": "terminal_entry.training.commands.train",
    "imitate": "terminal_entry.training.commands.imitate",
    "es": "terminal_entry.training.commands.es",
    "plan-values": "terminal_entry.training.commands.plan_values",
    "tune": "terminal_entry.training.commands.tune",
    "design": "terminal_entry.training.commands.design",
    "export": "terminal_entry.training.commands.export",
}

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class _ParserExit(Exception):
    def __init__(self, status: int):
        self.status = status


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors in one line and never exits the
    interpreter itself, so that ``main`` can be called in-process."""

    def error(self, message):
        _say(f"{self.prog}: error: {message} (see {self.prog} --help)")
        raise _ParserExit(EXIT_USAGE)

    def exit(self, status=0, message=None):
        if message:
            sys.stderr.write(message)
        raise _ParserExit(status)


def _say(line: str) -> None:
    # one line whatever the exception text holds (YAML messages can span lines)
    print(" ".join(str(line).split()), file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="terminal-entry",
                     description="Terminal entry of a detachable ropeway vehicle: simulate the "
                                 "grip's guide sheave entering a hinged entry trumpet.",
                     epilog="exit status: 0 done; 2 bad input (one line naming the key; nothing "
                            "runs); 1 the run stopped (mouth too narrow for the swing, blow-up) or "
                            "an output could not be written. Outputs are written whole or not at all.")
    from terminal_entry import __version__
    parser.add_argument("--version", action="version", version=f"terminal-entry {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, module in COMMANDS.items():
        mod = importlib.import_module(module)
        p = sub.add_parser(name, help=mod.HELP, description=mod.__doc__,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv=None) -> int:
    """Run ``terminal-entry`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    from terminal_entry.envs.physics.params import ScenarioError
    from terminal_entry.envs.physics.run import SimulationError

    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except _ParserExit as e:
        return e.status
    prog = f"{parser.prog} {args.command}"
    restore = _interrupt_on_sigterm()
    try:
        return int(args._run(args) or 0)
    except ScenarioError as e:
        _say(f"{prog}: error: {e}")
        return EXIT_USAGE
    except SimulationError as e:
        _say(f"{prog}: failed: {e}")
        return EXIT_FAILED
    except OSError as e:  # after validation: an output that cannot be written
        where = f": {e.filename}" if getattr(e, "filename", None) else ""
        _say(f"{prog}: failed: {e.strerror or e}{where}")
        return EXIT_FAILED
    except KeyboardInterrupt:
        _say(f"{prog}: interrupted")
        return EXIT_INTERRUPTED
    finally:
        restore()


def _interrupt_on_sigterm():
    """Make SIGTERM (``kill``, a scheduler's stop) interrupt the command as
    Ctrl-C does, so its clean-up runs (worker pools end with it, not after
    it). Returns what restores the previous handler; outside the main
    thread, where no handler can be set, nothing changes."""
    import signal
    import threading

    def interrupt(signum, frame):
        raise KeyboardInterrupt
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    old = signal.signal(signal.SIGTERM, interrupt)
    return lambda: signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":
    sys.exit(main())
