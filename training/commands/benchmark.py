"""Run every controller on the same suite and tabulate (training/benchmark.py).

Controllers: passive at a sweep of coefficients (the damper's min and max
included), best-passive (the reference), asymmetric-passive, the classical
semi-active laws, scheduled-passive and mpc (every named spec of
agents.known_agents()), the oracle and
every trained model found as MODELS/**/model.zip (as sb3:PATH). Each runs on
the suite's first N entries with the evaluator (training/evaluate.py: fixed
blocks over K worker processes, numbers independent of K).

Writes into DIR: benchmark.md (table: mean return with its bootstrap 95 % CI,
paired difference to best-passive with its CI, mean and p95 peak contact
force, energy taken out, residual swing, share of the best-passive-to-oracle
headroom captured), benchmark.csv, benchmark.json, episodes/*.csv and the
plots return_ci.png, peak_vs_energy.png, breakdown.png (by line speed and
carrier mass), passive_sweep.png and time_histories.png, and by scenario
group (speed thirds x carrier-mass halves x amplitude halves: groups.md,
groups.csv, groups.png). A controller that fails to load or to run is listed
with its reason.

--quick: 8 episodes, 3 passive points and a cheap oracle (small budget,
constant warm starts, no cache): the CI version.

--skip LABEL (repeatable): leave that controller out, listed as left out
(``shield:learned`` around the plan-value policy, whose model rollouts
take about two hours over test and the grid); an unknown label is
refused with exit status 2, naming the labels there are.

Exit status: 0 done (also when some controllers failed: they are reported);
2 bad input (one line, nothing runs); 1 an output that cannot be written.
"""
from __future__ import annotations

import shlex
import sys

from . import check_output_dir
from .evaluate import add_common, parse_common

HELP = "run every controller on one suite: Markdown table, CSV and plots"


def add_arguments(p) -> None:
    add_common(p)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if needed)")
    p.add_argument("--quick", action="store_true",
                   help="the small version for CI: 8 episodes, 3 passive points, a cheap oracle")
    p.add_argument("--no-oracle", action="store_true", help="leave the oracle out")
    p.add_argument("--reference", default="best-passive", metavar="SPEC",
                   help="controller of the paired differences and the headroom (default: best-passive)")
    p.add_argument("--models", metavar="DIR",
                   help="where trained models are found as DIR/**/model.zip (default: the shipped models, "
                        "found from the installed package whatever the current folder)")
    p.add_argument("--skip", action="append", default=[], metavar="LABEL",
                   help="leave out the controller of this label (repeatable; listed as left out), "
                        "e.g. 'shield:learned', whose model rollouts take hours on a full suite")
    p.add_argument("--retrain", action="store_true",
                   help="first train every model of --models again from scratch (same config, seed and "
                        "timesteps) into DIR/runs/, export them to DIR/models/ and benchmark those")


def retrain_all(models_dir, out, progress: bool = True):
    """--retrain: every exported model of ``models_dir`` trained again into
    OUT/runs/ and exported into OUT/models/ (the committed models stay as they are)."""
    from pathlib import Path

    from terminal_entry.envs.physics.params import ScenarioError

    from .. import train as T
    runs = T.model_runs(models_dir)
    if not runs:
        raise ScenarioError("--models", f"no trained model folders (model.zip with args.json and config.yml) "
                                        f"under {str(models_dir)!r} to retrain")
    dest_root = Path(out) / "models"
    for k, src in enumerate(runs, 1):
        rel = src.relative_to(models_dir)
        print(f"retrain {k}/{len(runs)}: {rel}", file=sys.stderr)
        run_dir = T.retrain_model(src, Path(out) / "runs" / rel, progress_bar=progress)
        T.export_model(run_dir, dest_root / rel, T.read_run(src)[0].get("exported", "final"))
    return dest_root


def run(args) -> int:
    from ..benchmark import run_benchmark
    from ..evaluate import suite_entries

    episodes, workers, seed, env_kwargs = parse_common(args)
    suite_entries(args.suite, episodes, env_kwargs)
    out = check_output_dir(args.out, "--out")
    from terminal_entry.agents import MODELS_DIR
    from terminal_entry.envs.physics.params import ScenarioError
    from ..benchmark import model_files
    models_dir = args.models
    if models_dir is not None and not model_files(models_dir):
        raise ScenarioError("--models", f"no trained model folders (DIR/**/model.zip or DIR/**/plan_values.npz) "
                                         f"under {models_dir!r}")
    if args.retrain:
        models_dir = retrain_all(args.models or MODELS_DIR, out, progress=not args.quick)
    command = "terminal-entry benchmark " + " ".join(shlex.quote(a) for a in sys.argv[2:]) \
        if len(sys.argv) > 1 and sys.argv[1] == "benchmark" else None
    res = run_benchmark(suite=args.suite, episodes=episodes, workers=workers, seed=seed, out=out,
                        env_kwargs=env_kwargs, quick=args.quick, oracle=not args.no_oracle,
                        models_dir=models_dir, command=command, reference=args.reference, skip=args.skip)
    failed = [c for c in res["entries"] if c.error]
    done = [c for c in res["entries"] if c.summary]
    print(f"benchmark: {len(done)} controller(s) on {res['summary']['episodes']} entries of "
          f"{args.suite} in {res['summary']['wall_time_s']:.0f} s; wrote {out / 'benchmark.md'}, "
          f"benchmark.csv and plots")
    for c in failed:
        print(f"  not evaluated: {c.label}: {c.error}", file=sys.stderr)
    return 0
