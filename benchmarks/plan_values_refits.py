"""Refit a plan-values run's data under other settings and score each on validation.

    python benchmarks/plan_values_refits.py RUN --refit "floor=100" --refit "floor=0.3;epochs=300"
    python benchmarks/plan_values_refits.py RUN --act "min_gain=0.01" --act "peak_margin=-1000"

RUN is a ``terminal-entry plan-values`` run folder. Each ``--refit`` (keys of
configs/plan_values.yml, ``;``-separated, values as YAML) fits a fresh network
on the run's whole ``dataset.npz`` with the run's settings so overridden
(its seed) and writes it to ``RUN/refits/NAME/`` (``plans:RUN/refits/NAME``);
``--act`` scores the run's ``best/`` with other selection settings. Every
policy runs on the run's validation entries beside best-passive (the same
rows; the evaluator's returns): mean return, paired difference with a 95 %
bootstrap interval, p95 peak contact force, worst entry against
best-passive. A comparison of settings on one data set, on validation only
(never a held-out suite), printed and written to ``RUN/refits/refits.json``.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from terminal_entry.agents.plan_values import save_plan_values  # noqa: E402
from terminal_entry.training import plan_values as P  # noqa: E402
from terminal_entry.training.stats import paired_difference_ci  # noqa: E402


def settings(text: str) -> dict:
    out = {}
    for part in (p.strip() for p in text.split(";") if p.strip()):
        k, sep, v = part.partition("=")
        if not sep:
            raise SystemExit(f"plan_values_refits: expected KEY=VALUE, got {part!r}")
        out[k.strip()] = value(v.strip())
    return out


def value(text: str):
    """A setting's value as YAML reads it, but ``1e-4`` a number (YAML 1.1 wants ``1.0e-4``)."""
    got = yaml.safe_load(text)
    if isinstance(got, str):
        try:
            return float(got)
        except ValueError:
            pass
    return got


def line(name, ret, peak, ref) -> dict:
    m, lo, hi = paired_difference_ci(ret, ref["returns"])
    row = {"name": name, "mean_return": float(ret.mean()), "diff": m, "ci_low": lo, "ci_high": hi,
           "p95_peak": float(np.percentile(peak, 95)), "worst": float(np.min(ret - ref["returns"]))}
    print(f"{name:40s} {row['mean_return']:.4f}  {m:+.4f} [{lo:+.4f}, {hi:+.4f}]  p95 {row['p95_peak'] / 1e3:.1f} kN"
          f" (best-passive {ref['p95']:.1f})  worst {row['worst']:+.3f}", flush=True)
    return row


def refit(run: Path, text: str, cfg0: dict, data: dict, seed: int, lab, val, ref, pool) -> dict:
    """Fit ``text``'s settings on the run's whole data set, save the folder, score it on validation."""
    over = settings(text)
    c = P.resolve_config({**cfg0, "init_data": None}, over)
    f_ref = P.rise_unit(c, lab.mpc.plant.f_ref)
    layers, mean, var, loss, bias = P.fit(P.fit_inputs(data, c), data["gain"], data["rise"], c, seed, f_ref, pool)
    meta = json.loads((run / "best" / "plan_values.json").read_text())
    meta.update(activation=c["activation"], scale=float(c["scale"]), min_gain=float(c["min_gain"]),
                peak_margin=float(c["peak_margin"]), f_ref=f_ref, refit=over, samples=int(len(data["obs"])),
                load_inputs=bool(c["load_inputs"]), mass_input=bool(c["mass_input"]), ensemble=int(c["ensemble"]))
    meta.pop("member_bias", None)
    meta.pop("iteration", None)               # best/'s; a refit is of the whole data set
    meta["trained_by"] = f"benchmarks/plan_values_refits.py on {run / 'dataset.npz'} (the run's seed)"
    if bias is not None:
        meta["member_bias"] = P.EXACT_BIAS
    name = re.sub(r"[^A-Za-z0-9_.=-]+", "_", text)
    folder = save_plan_values(run / "refits" / name, layers, mean, var, lab.first_action, meta, bias)
    ret, peak, _ = P.score(folder, val)
    return line(f"refit {text}", ret, peak, ref)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--refit", action="append", default=[], help="settings to refit with (KEY=VALUE;...)")
    ap.add_argument("--act", action="append", default=[], help="selection settings for best/ (min_gain, peak_margin)")
    ap.add_argument("--workers", type=int, default=1, help="fit an ensemble's members side by side (the same weights)")
    a = ap.parse_args(argv)
    run = Path(a.run)
    cfg0 = yaml.safe_load((run / "config.yml").read_text())[P.ENV_ID]
    seed = json.loads((run / "args.json").read_text())["seed"]
    cfg = P.resolve_config({**cfg0, "init_data": None})
    val = P.validation_rows(cfg)
    lab = P.Labeller()
    r, pk = P.passive_reference(val, lab)
    ref = {"returns": r, "p95": float(np.percentile(pk, 95)) / 1e3}
    rows = []
    ret, peak, _ = P.score(run / "best", val)
    rows.append(line("best/ as trained", ret, peak, ref))
    for text in a.act:
        ret, peak, _ = P.score(run / "best", val, {k: float(v) for k, v in settings(text).items()})
        rows.append(line(f"best/, {text}", ret, peak, ref))
    data = P.load_dataset(run / "dataset.npz", key="RUN")
    pool = None
    if a.workers > 1 and a.refit:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor
        pool = ProcessPoolExecutor(a.workers, mp_context=mp.get_context("spawn"))
    try:
        for text in a.refit:
            rows.append(refit(run, text, cfg0, data, seed, lab, val, ref, pool))
    finally:
        if pool is not None:
            pool.shutdown()
    (run / "refits").mkdir(exist_ok=True)
    (run / "refits" / "refits.json").write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
