"""Search terminal designs: trumpet mounting, profile and hanger damping (training/design.py).

Each --vary KEY=LOW:HIGH[:log] is a design key of the base scenario (any
numeric key: trumpet.spring.stiffness, trumpet.damper.coefficient,
trumpet.spring.lever, trumpet.profile.half_width.3,
vehicle.joints.0.damping, ...). Every candidate design runs the first N
entries of a scenario suite (their speeds, carrier masses and swings over the
design) in compliant mode; the objectives are kept apart (Optuna NSGA-II; one
objective: TPE), with mean and 95th-percentile peak contact force, energy
taken out, residual swing and mean return recorded for every trial. The
study lives in --storage (default sqlite:///OUT/study.db): run the same
command again to resume a killed search or to add trials (--trials is the
total); several processes (--workers) or machines (a database URL) share it.

Then, for the three Pareto designs with the best mean return (D1-D3): their
parameters (designs.json, design_D*.yaml), the rigid-mode re-check of their
critical entries, the study-style chart of the most critical entry, the
sensitivity map over two keys (the others at D1), and passive against
semi-active per mounting (best-passive and the --compare laws re-tuned for
each mounting; a learned --policy only where the mounting is inside its
training distribution). Everything lands in OUT; summary.md lists it.

Exit status: 0 done; 2 bad input (unknown key, a range outside physical
sense, LOW >= HIGH, an empty suite, a study started with other settings;
one line, nothing runs); 1 no feasible design or an output that cannot be
written.
"""
from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

from terminal_entry.envs.physics.params import ScenarioError

from . import add_set_argument, check_output_dir, int_option, parse_sets
from .evaluate import positive_int

HELP = "multi-objective design search (Optuna NSGA-II): Pareto front, sensitivity map, rigid re-check"


def add_arguments(p) -> None:
    p.add_argument("--vary", action="append", default=[], metavar="KEY=LOW:HIGH[:log]",
                   help="a design key and its range (repeatable; ':log' samples log-uniformly)")
    p.add_argument("--params", metavar="SET|FILE", help="base scenario: parameter set or YAML (default reference)")
    add_set_argument(p)
    p.add_argument("--suite", default="train", metavar="SUITE", help="scenario suite (default: train)")
    p.add_argument("--episodes", metavar="N", help="the suite's first N entries (default: all)")
    p.add_argument("--objective", default="peak_mean,energy_out", metavar="LIST",
                   help="comma-separated: peak_mean, peak_p95, energy_out, residual_swing, return "
                        "(default peak_mean,energy_out)")
    p.add_argument("--controller", default="passive", metavar="NAME",
                   help="damper of each candidate: passive (its own coefficient) or re-tuned per candidate: "
                        "best-passive, skyhook, balance, force-limit (default passive)")
    p.add_argument("--trials", default="100", metavar="N", help="finished trials the study should hold (default 100)")
    p.add_argument("--population", default="20", metavar="P", help="NSGA-II population size (default 20)")
    p.add_argument("--seed", default="0", metavar="S", help="sampler seed (the k-th worker ever started on the study uses S + k; default 0)")
    p.add_argument("--workers", default="1", metavar="K", help="search processes on this machine (default 1)")
    p.add_argument("--storage", metavar="URL", help="sqlite:///PATH, journal:PATH or a database URL "
                                                    "(default sqlite:///OUT/study.db)")
    p.add_argument("--study-name", default="design", metavar="NAME", help="study name (default design)")
    p.add_argument("--map", metavar="KEY1,KEY2", help="sensitivity map keys (default: the first two --vary keys)")
    p.add_argument("--map-points", default="9", metavar="N", help="map grid points per key (default 9; 0: no map)")
    p.add_argument("--rigid-episodes", default="8", metavar="N",
                   help="critical entries per chosen design re-run in rigid mode (default 8; 0: none)")
    p.add_argument("--compare", default="skyhook,balance,force-limit", metavar="LAWS",
                   help="semi-active laws re-tuned per mounting for the comparison (default "
                        "skyhook,balance,force-limit; 'none': no comparison)")
    p.add_argument("--tune-episodes", default="32", metavar="N",
                   help="entries the comparison re-tunes the laws on (the first N of the suite's; default 32)")
    p.add_argument("--policy", metavar="sb3:PATH", help="a learned policy for the comparison (run only on "
                                                        "mountings inside its training distribution)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def _options(args):
    from .. import design as D
    if not args.vary:
        raise ScenarioError("--vary", "give at least one KEY=LOW:HIGH")
    variables = [D.parse_vary(t) for t in args.vary]
    space = D.DesignSpace.build(variables, args.params, parse_sets(args.sets))
    objectives = D.parse_objectives(args.objective)
    controller = D.check_controller(args.controller.strip().lower())
    from terminal_entry.envs import scenarios as sc
    if not sc.is_suite(args.suite):
        raise ScenarioError("--suite", f"unknown suite {args.suite!r}; expected one of "
                                       f"{', '.join(sc.suite_names(qualified=True))}")
    entries = sc.suite(args.suite, space.base)
    if args.episodes is not None:
        n = int_option("--episodes", 0)(args.episodes)
        if n == 0:
            raise ScenarioError("--episodes", "the suite would be empty: give N >= 1")
        if n > len(entries):
            raise ScenarioError("--episodes", f"suite {args.suite!r} has {len(entries)} entries, asked for {n}")
        entries = entries[:n]
    if not entries:
        raise ScenarioError("--suite", f"suite {args.suite!r} is empty")
    keys = space.keys
    if args.map:
        mk = tuple(k.strip() for k in args.map.split(","))
        if len(mk) != 2 or mk[0] == mk[1] or any(k not in keys for k in mk):
            raise ScenarioError("--map", f"expected two different --vary keys, got {args.map!r}")
    else:
        mk = keys[:2] if len(keys) >= 2 else None
    laws = () if args.compare.strip().lower() == "none" else tuple(
        x.strip().lower() for x in args.compare.split(",") if x.strip())
    for law in laws:
        if law not in D.LAWS:
            raise ScenarioError("--compare", f"unknown law {law!r}; expected some of {', '.join(D.LAWS)} or none")
    if args.policy:
        if not args.policy.startswith("sb3:") or not Path(args.policy[4:]).is_file():
            raise ScenarioError("--policy", f"expected sb3:PATH.zip of an existing model file, got {args.policy!r}")
    out = check_output_dir(args.out, "--out")
    storage = args.storage or f"sqlite:///{(out / 'study.db').as_posix()}"
    return dict(space=space, objectives=objectives, controller=controller, entries=entries, map_keys=mk,
                laws=laws, out=out, storage=storage,
                trials=positive_int("--trials")(args.trials), population=positive_int("--population")(args.population),
                workers=positive_int("--workers")(args.workers), seed=int_option("--seed", 0)(args.seed),
                map_points=int_option("--map-points", 0)(args.map_points),
                rigid_n=int_option("--rigid-episodes", 0)(args.rigid_episodes),
                tune_n=positive_int("--tune-episodes")(args.tune_episodes))


def run(args) -> int:
    import yaml

    from terminal_entry.envs.physics.run import SimulationError, atomic_write_text

    from .. import design as D
    from .. import design_report as R
    from ..evaluate import Evaluator, csv_text
    from ..pareto import hypervolume, reference_point
    o = _options(args)
    space, objectives, entries, out = o["space"], o["objectives"], o["entries"], o["out"]
    progress = not args.no_progress
    try:
        import optuna  # noqa: F401  (a dependency; say so plainly if it is missing)
    except ImportError:
        raise ScenarioError("--storage", "optuna is not installed (pip install optuna)") from None
    job = D.search_job(space, entries, objectives, o["controller"], o["trials"], o["storage"], args.study_name,
                       args.suite, o["seed"], o["population"], progress)
    D.open_study(o["storage"], args.study_name, job["settings"], objectives)   # refuses other settings: exit 2
    out.mkdir(parents=True, exist_ok=True)
    study = D.run_search(job, o["workers"])

    rows = D.trial_table(study, space, objectives)
    R.write_trials(out, rows, space)
    chosen = D.choose_designs(rows, space.keys, 3)
    if not chosen:
        raise SimulationError(f"no feasible design among {len(rows)} trials (see {out / 'trials.csv'})")
    pts = D.front_points(rows, objectives)
    ref = reference_point(pts)
    hv = hypervolume(pts, ref) if len(objectives) > 1 else None
    atomic_write_text(out / "pareto.json", json.dumps(
        {"objectives": list(objectives), "directions": D.directions(objectives),
         "minimized_form": "maximized objectives negated", "reference_point": ref.tolist(),
         "hypervolume": hv, "front": [{k: r[k] for k in (*space.keys, *D.METRICS)}
                                      for r in rows if r["pareto"]]}, indent=2) + "\n")
    R.save_figure(R.pareto_figure(rows, objectives, chosen, title=f"{', '.join(space.keys)}; suite {args.suite} "
                                  f"({len(entries)} entries), controller {o['controller']}"), out / "pareto.png")

    with Evaluator(1, progress=False) as ev:
        labelled = [(f"D{k}", {key: r[key] for key in space.keys}, r) for k, r in enumerate(chosen, 1)]
        results = {lab: D.evaluate_design(space, v, entries, o["controller"], ev, params=r["controller_params"])
                   for lab, v, r in labelled}
        designs = {}
        for lab, v, r in labelled:
            scen = space.candidate(v)
            data = scen.data
            if o["controller"] in ("passive", "best-passive"):
                data = scen.replace({"trumpet.damper.coefficient": results[lab].controller_params["coefficient"]}).data
            atomic_write_text(out / f"design_{lab}.yaml", f"# {lab} of `terminal-entry design` ({args.study_name})\n"
                              + yaml.safe_dump(data, sort_keys=False))
            designs[lab] = {"values": v, "metrics": results[lab].metrics, "trial": r["trial"],
                            "controller": o["controller"], "controller_params": results[lab].controller_params,
                            "file": f"design_{lab}.yaml"}
        atomic_write_text(out / "designs.json", json.dumps(designs, indent=2) + "\n")

        rigid, charts = [], []
        for lab, v, _ in labelled:
            coef = results[lab].controller_params.get("coefficient")   # laws: the mounting's own passive damper
            rows_d = results[lab].rows if coef is not None else \
                D.evaluate_design(space, v, entries, "passive", ev).rows
            if o["rigid_n"]:
                rigid += R.rigid_check(space, lab, v, coef, rows_d, entries, min(o["rigid_n"], len(entries)))
            charts.append(R.entry_chart(space, lab, v, coef, rows_d, entries, out / f"entry_{lab}.png"))
        if rigid:
            atomic_write_text(out / "rigid_check.csv", csv_text(rigid, list(rigid[0])))

        if o["map_keys"] and o["map_points"]:
            grid = R.sensitivity_grid(space, o["map_keys"], labelled[0][1], entries, o["controller"],
                                      o["map_points"], ev, progress)
            cols = [*o["map_keys"], *D.METRICS, "failures", "invalid_reason"]
            atomic_write_text(out / "sensitivity.csv", csv_text(grid["rows"], cols))
            R.save_figure(R.heatmap_figure(grid, o["map_keys"]), out / "sensitivity.png")

        comparison = []
        if o["laws"] or args.policy:
            mounts = [("base", space.base_values())] + [(lab, v) for lab, v, _ in labelled]
            comparison = R.semi_active_comparison(space, mounts, entries, entries[:o["tune_n"]], o["laws"], ev,
                                                  args.policy, progress)
            atomic_write_text(out / "semi_active.csv", csv_text(comparison, list(comparison[0])))

    command = "terminal-entry design " + " ".join(shlex.quote(a) for a in sys.argv[2:]) \
        if len(sys.argv) > 1 and sys.argv[1] == "design" else "terminal-entry design ..."
    text = R.summary_markdown(space, {**job["settings"], "tune_episodes": min(o["tune_n"], len(entries))}, rows, chosen, hv, comparison, rigid, charts, command)
    atomic_write_text(out / "summary.md", text)
    print(text)
    return 0
