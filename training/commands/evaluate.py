"""Evaluate one controller on a scenario suite (training/evaluate.py).

AGENT is a controller spec of agents.make_agent: passive:5000 (a fixed
coefficient in N s/m), best-passive, asymmetric-passive, balance, force-limit,
skyhook, scheduled-passive, mpc (mpc:replan=4,...; mpc:mass=auto,loads=auto
plans and checks on its online load estimate; ...,budget=S,delay=D each
replan at most S model steps, begun D control steps ahead), oracle, sb3:PATH.zip (a
trained Stable-Baselines3 model, read without running code from it; its
statistics are found beside it, RL-Zoo's RUN/TerminalEntry-v0/vecnormalize.pkl
included, and named in summary.json; a model without them is warned about on
stderr; docs/security.md), learned (the shipped policy chosen on validation,
models/learned.json), plans:FOLDER (a plan-value policy; plans:FOLDER,search=K
mpc searching the K plans it rates best, budget and delay as mpc's),
shield:SPEC (SPEC's actions where mpc's load check
passes them, else best-passive's; shield[replan=4,lead=10,loads=auto]:learned
checks on the online load estimate). SUITE is a named suite (train, validation, test,
envelope, DIST/NAME such as envelope/test) or a file of your own entries: a
JSON or YAML list of reset-option mappings with the suites' dotted scenario
keys, e.g. [{"speed": 6.5, "swing.amplitude": 0.25, "swing.phase": 1.0,
"vehicle.bodies.1.masses.0.mass": 1200}], read within the input-file limits
and validated entry by entry before anything runs. The suite's
first N entries (all by default) run as reset(seed=SEED + i, options=entry_i)
with nothing drawn, in fixed blocks of 16 entries spread over K worker
processes: the numbers do not depend on K.

Writes into DIR (default runs/eval/AGENT_SUITE/): episodes.csv (one row per
episode: suite index, seed, the entry's scenario keys, hanger, carrier mass,
return, objective and its energy and peak terms, peak contact force total /
trumpet / rail, energy taken out of the vehicle, residual swing, contact time,
damper work, episode length) and summary.json (mean return with its bootstrap
95 % interval, the paired difference to best-passive on the same entries with
its interval, mean and 95th percentile of the peak contact force, means of
the other metrics). best-passive's episodes are cached in DIR/reference/.

Exit status: 0 done; 2 bad input (unknown agent, missing or corrupt model
file, a model whose spaces do not fit the environment, a bad option, a bad
suite file or entry: one line naming the entry's index and the key; nothing
runs); 1 a run that stopped or an output that cannot be written.
"""
from __future__ import annotations

import os

from terminal_entry.envs.physics.params import ScenarioError

from . import check_output_dir, int_option

HELP = "evaluate a controller on a scenario suite: per-episode CSV and summary JSON with CIs"


def default_workers(agent: str | None = None) -> int:
    """The CPUs up to 4 for the expensive controllers (oracle: a per-scenario
    optimization; mpc: rollouts of its plans at every replan; sb3: a policy
    network) and for the benchmark; 1 for the
    cheap laws, whose 100 episodes take about 1 s (a worker costs a few seconds
    to start: it imports and loads the compiled kernels)."""
    cpus = max(1, min(os.cpu_count() or 1, 4))
    if agent is None:
        return cpus
    name = agent.strip().lower()
    return cpus if name.startswith(("oracle", "sb3:", "mpc", "learned")) else 1


def positive_int(option):
    return int_option(option, 1)


def add_common(p, suite_default="test") -> None:
    p.add_argument("--suite", default=suite_default, metavar="SUITE",
                   help="scenario suite: train, validation, test, envelope (the operating envelope's "
                        "corners and edges), DIST/NAME (a drawn suite of another distribution: "
                        "envelope/test, legacy/validation, ...), or FILE (.json / .yaml: a list of "
                        "reset-option mappings with dotted scenario keys, e.g. "
                        f"[{{speed: 4, swing.amplitude: 0.1}}]) (default: {suite_default})")
    p.add_argument("--episodes", metavar="N", help="the suite's first N entries (default: all)")
    p.add_argument("--workers", metavar="K", help="worker processes (default: the CPUs up to 4 for the "
                                                   "benchmark, the oracle and sb3 models; 1 for the others)")
    p.add_argument("--seed", default="0", metavar="S", help="reset seed of entry i is S + i (default 0)")
    p.add_argument("--observation", choices=("full", "sensors"), default="full",
                   help="observation mode of the environment (default: full)")
    p.add_argument("--params", metavar="SET", help="parameter set of the environment (default: reference)")


def parse_common(args):
    """(episodes, workers, seed, env_kwargs) validated; bad values -> ScenarioError."""
    episodes = positive_int("--episodes")(args.episodes) if args.episodes is not None else None
    workers = positive_int("--workers")(args.workers) if args.workers is not None \
        else default_workers(getattr(args, "agent", None))
    try:
        seed = int(args.seed)
    except ValueError:
        raise ScenarioError("--seed", f"expected an integer, got {args.seed!r}") from None
    if seed < 0:
        raise ScenarioError("--seed", f"expected an integer >= 0, got {seed}")
    env_kwargs = {}
    if args.observation != "full":
        env_kwargs["observation"] = args.observation
    if args.params:
        from terminal_entry.envs.scenarios import available_parameter_sets
        if args.params not in available_parameter_sets():
            raise ScenarioError("--params", f"unknown parameter set {args.params!r}; expected one of "
                                            f"{', '.join(available_parameter_sets())}")
        env_kwargs["params"] = args.params
    return episodes, workers, seed, env_kwargs


def add_arguments(p) -> None:
    p.add_argument("agent", metavar="AGENT",
                   help="controller spec: passive:COEF, best-passive, asymmetric-passive, balance, "
                        "force-limit, skyhook, scheduled-passive, mpc, oracle, learned, sb3:PATH.zip")
    add_common(p)
    p.add_argument("--out", metavar="DIR", help="output folder (default: runs/eval/AGENT_SUITE/)")
    p.add_argument("--reference", default="best-passive", metavar="SPEC",
                   help="controller of the paired difference (default: best-passive)")
    p.add_argument("--no-reference", action="store_true",
                   help="no paired difference (do not evaluate the reference)")


def run(args) -> int:
    from ..evaluate import default_out_dir, evaluate, suite_entries, summary_text

    episodes, workers, seed, env_kwargs = parse_common(args)
    suite_entries(args.suite, episodes, env_kwargs)          # bad suite / episode count: refused first
    out = check_output_dir(args.out if args.out else default_out_dir(args.agent, args.suite), "--out")
    res = evaluate(args.agent, suite=args.suite, episodes=episodes, workers=workers, seed=seed, out=out,
                   env_kwargs=env_kwargs, compare=not args.no_reference, reference=args.reference)
    print(summary_text(res["summary"]))
    print(f"wrote {out / 'episodes.csv'} and {out / 'summary.json'} "
          f"({res['summary']['wall_time_s']:.1f} s for {res['summary']['episodes']} episodes, "
          f"{workers} worker(s))")
    return 0
