"""Is the plan-value fit short of data or of capacity? Fit on part of a run's entries, judge on the rest.

    python benchmarks/plan_values_capacity.py runs/plan_values/corner --arch 256,256 --arch 512,512 --workers 2
    python benchmarks/plan_values_capacity.py RUN --arch "256,256,256;weight_decay=1e-4" --arch "256,256,256;epochs=60"

The samples of a ``terminal-entry plan-values`` run's ``dataset.npz`` are
split by entry (every labelled state of an entry on the same side; an
entry is its pool index within its iteration's pool, the pools told apart
by ``--pool-break``, the first iteration of the later pool), a fraction
``--held-out`` of the entries held out (seeded). Each ``--arch`` (hidden
widths) is fitted on the rest under the run's own settings
(``training.plan_values.fit``, one member) and judged on both sides, at
each sample's own carrier mass:

* the fit's Huber loss (its own units);
* the choice regret: the labelled gain of the plan the labels choose less
  that of the plan the network's values choose (``select_plans``, the
  policy's rule), mean per labelled state;
* the unsafe share: the states where the network's plan raises the
  labelled peak by more than ``--unsafe-kN``.

A held-out regret well above the fitted side's says data; the two level
and high says capacity. Labels are on the training distribution's states
(the run's roll-ins), not on validation: a diagnosis of the fit, not a
score of a policy. Printed and written to ``--out`` as JSON.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from plan_values_refits import settings  # noqa: E402
from terminal_entry.agents.plan_values import (activation, input_std, mlp_outputs, scaled_values,  # noqa: E402
                                               select_plans)
from terminal_entry.training import plan_values as P  # noqa: E402


def entry_split(data: dict, held_out: float, seed: int, pool_break: int | None) -> np.ndarray:
    """Mask of the held-out samples: a seeded share of the distinct entries."""
    pool = (data["iteration"] >= pool_break) if pool_break is not None else np.zeros(len(data["entry"]), bool)
    key = data["entry"].astype(np.int64) * 2 + pool
    keys = np.unique(key)
    rng = np.random.default_rng(seed)
    out = rng.choice(keys, size=max(1, int(round(held_out * len(keys)))), replace=False)
    return np.isin(key, out)


def outputs(layers, mean, var, x, cfg) -> np.ndarray:
    """The fitted MLP's raw outputs, as the policy computes them from its saved folder."""
    return mlp_outputs(layers, mean, input_std(var), x, activation(cfg["activation"]))


def judge(y, gain, rise, cfg, f_ref, jp, unsafe_n) -> dict:
    """The fit's loss and the choices of raw outputs ``y`` against the labels."""
    d = np.abs(y - P.fit_targets(gain, rise, cfg, f_ref))
    huber = float(np.where(d < 1.0, 0.5 * d ** 2, d - 0.5).mean())     # torch's HuberLoss, delta 1
    pg, pr = scaled_values(y, gain.shape[1], jp, cfg["scale"], f_ref)
    mine = select_plans(pg, pr, jp, cfg["min_gain"], cfg["peak_margin"])
    best = select_plans(gain, rise, jp, cfg["min_gain"], cfg["peak_margin"])
    i = np.arange(len(gain))
    regret = gain[i, best] - gain[i, mine]
    return {"samples": int(len(gain)), "huber": huber, "regret": float(regret.mean()),
            "regret_p95": float(np.percentile(regret, 95)), "best_gain": float(gain[i, best].mean()),
            "unsafe": float((rise[i, mine] > unsafe_n).mean()), "passive_share": float((mine == jp).mean())}


def parse_arch(text: str) -> tuple[tuple[int, ...], dict]:
    """``"256,256;weight_decay=1e-4"`` -> ((256, 256), {"weight_decay": 1e-4})."""
    widths, _, rest = text.partition(";")
    return tuple(int(w) for w in widths.split(",")), settings(rest)


def fit_arch(arch, x, gain, rise, cfg, seed, f_ref):
    c = {**cfg, "net_arch": list(arch), "ensemble": 1}
    t = time.perf_counter()
    layers, mean, var, _loss, _ = P.fit(x, gain, rise, c, seed, f_ref)
    return layers, mean, var, time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--arch", action="append", default=[], help="hidden widths, comma-separated (repeatable)")
    ap.add_argument("--held-out", type=float, default=0.15)
    ap.add_argument("--split-seed", type=int, default=0)
    ap.add_argument("--pool-break", type=int, default=None, help="first iteration labelled on a second pool")
    ap.add_argument("--epochs", type=int, default=None, help="override the run's epochs (a quick check)")
    ap.add_argument("--limit", type=int, default=None, help="use only the first N samples (a quick check)")
    ap.add_argument("--unsafe-kN", type=float, default=1.0)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    run = Path(a.run)
    texts = a.arch or ["256,256"]
    try:
        parsed = [parse_arch(s) for s in texts]
    except (ValueError, SystemExit) as e:
        ap.error(f"--arch: hidden widths as integers, comma-separated, then ;KEY=VALUE ({e})")
    cfg0 = yaml.safe_load((run / "config.yml").read_text())[P.ENV_ID]
    seed = json.loads((run / "args.json").read_text())["seed"]
    base = {"epochs": a.epochs} if a.epochs else {}
    try:
        cfgs = [P.resolve_config({**cfg0, "init_data": None}, {**base, **over}) for _, over in parsed]
    except (KeyError, ValueError) as e:
        print(f"plan_values_capacity: {e}", file=sys.stderr)
        return 2
    archs = [arch for arch, _ in parsed]
    cfg = cfgs[0]
    data = {k: v[:a.limit] for k, v in P.load_dataset(run / "dataset.npz", key="RUN").items()}
    lab = P.Labeller()
    plant_f_ref, jp = lab.mpc.plant.f_ref, lab.jp
    held = entry_split(data, a.held_out, a.split_seed, a.pool_break)
    x = P.fit_inputs(data, cfg)
    fit_side = ~held
    print(f"plan_values_capacity: {fit_side.sum()} samples fitted, {held.sum()} held out "
          f"({a.held_out:.0%} of the entries, split seed {a.split_seed})", flush=True)
    units = [P.rise_unit(c, plant_f_ref) for c in cfgs]          # each fit's rise unit, its folder's f_ref
    jobs = [(arch, x[fit_side], data["gain"][fit_side], data["rise"][fit_side], c, seed, u)
            for arch, c, u in zip(archs, cfgs, units)]
    if a.workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(min(a.workers, len(jobs))) as pool:
            fits = list(pool.map(fit_arch, *zip(*jobs)))
    else:
        fits = [fit_arch(*j) for j in jobs]
    rows = []
    for text, arch, cfg, f_ref, (layers, mean, var, secs) in zip(texts, archs, cfgs, units, fits):
        row = {"fit": text, "arch": list(arch), "fit_seconds": secs, "epochs": cfg["epochs"],
               "weight_decay": cfg["weight_decay"]}
        for side, m in (("fitted", fit_side), ("held_out", held)):
            y = outputs(layers, mean, var, x[m], cfg)
            row[side] = judge(y, data["gain"][m], data["rise"][m], cfg, f_ref, jp, a.unsafe_kN * 1e3)
            if a.pool_break is not None:
                late = data["iteration"][m] >= a.pool_break
                if late.any():
                    row[side + "_later_pool"] = judge(y[late], data["gain"][m][late], data["rise"][m][late],
                                                      cfg, f_ref, jp, a.unsafe_kN * 1e3)
        f, h = row["fitted"], row["held_out"]
        print(f"{text:>30s}  {secs:6.0f} s  huber {f['huber']:.4f} / {h['huber']:.4f}"
              f"  regret {f['regret']:.4f} / {h['regret']:.4f} (of {h['best_gain']:.4f})"
              f"  unsafe {f['unsafe']:.3f} / {h['unsafe']:.3f}   (fitted / held out)", flush=True)
        rows.append(row)
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps({"run": str(a.run), "held_out": a.held_out, "split_seed": a.split_seed,
                                           "pool_break": a.pool_break, "rows": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
