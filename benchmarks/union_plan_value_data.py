"""The union of plan-value runs' labelled samples, as a run folder a refit can read.

    python benchmarks/union_plan_value_data.py runs/plan_values/union runs/plan_values/corner runs/plan_values/mass_cf2
    python benchmarks/plan_values_refits.py runs/plan_values/union --refit "net_arch=[256, 256, 256]" --workers 3

Runs that went on from the same ``init_data`` begin with its samples: of
each later run, the samples after the longest prefix it shares with a run
before it are added (a sample is its observation, load evidence, carrier
mass, labels, entry, step, counterfactual flag and iteration). So the
union holds what one run doing all their iterations would, repeated
visits of a state included (deterministic roll-ins on one entry meet the
same states, and the data keeps them as often as they are met). OUT
gets the first run's ``config.yml``, ``args.json`` (its seed) and
``best/`` (what the refit script scores first), and the union's
``dataset.npz`` (the iteration of each later run's samples shifted past
the runs before it, so that iterations stay distinct), and
``union.json`` naming where every sample came from. The runs must label
the same plan set with the same inputs (``config.yml`` alike but for the
pool and iteration count), else exit 2.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from terminal_entry.envs.physics.run import atomic_write_npz  # noqa: E402
from terminal_entry.training import plan_values as P  # noqa: E402

# settings that decide what a sample means: they must agree across the runs
SAME = ("distribution", "label_every", "lead", "mass_input", "load_inputs", "counterfactual_loads")


def sample_keys(d: dict) -> list[bytes]:
    """One digest per sample of everything it holds."""
    cols = [np.ascontiguousarray(d[k]).reshape(len(d["obs"]), -1).view(np.uint8) for k in P.DATA_KEYS]
    rows = np.concatenate(cols, axis=1)
    return [hashlib.blake2b(r.tobytes(), digest_size=16).digest() for r in rows]


def shared_prefix(a: list, b: list) -> int:
    n = min(len(a), len(b))
    return next((i for i in range(n) if a[i] != b[i]), n)


def union(runs: list[Path]) -> tuple[dict, list[dict]]:
    keys, parts, record, shift = [], [], [], 0
    for run in runs:
        d = P.load_dataset(run / "dataset.npz", key="RUN")
        k = sample_keys(d)
        start = max((shared_prefix(k, prev) for prev in keys), default=0)
        keys.append(k)
        new = {name: v[start:] for name, v in d.items()}
        new["iteration"] = new["iteration"] + shift
        parts.append(new)
        record.append({"run": str(run), "samples": int(len(k)), "shared_prefix": int(start),
                       "kept": int(len(k) - start), "iterations": sorted(int(x) for x in np.unique(new["iteration"]))})
        if len(new["iteration"]):
            shift = max(shift, int(new["iteration"].max()) + 1)
    return {k: np.concatenate([p[k] for p in parts]) for k in P.DATA_KEYS}, record


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args(argv)
    runs = [Path(r) for r in a.runs]
    if len(runs) < 2:
        ap.error("give two or more runs")
    try:
        cfgs = [yaml.safe_load((r / "config.yml").read_text())[P.ENV_ID] for r in runs]
        for r, c in zip(runs[1:], cfgs[1:]):
            for k in SAME:
                if c.get(k) != cfgs[0].get(k):
                    raise ValueError(f"{r}: config.{k} is {c.get(k)!r}, {runs[0]}'s {cfgs[0].get(k)!r}")
        data, record = union(runs)
    except (OSError, KeyError, ValueError) as e:
        print(f"union_plan_value_data: {e}", file=sys.stderr)
        return 2
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for f in ("config.yml", "args.json"):
        shutil.copyfile(runs[0] / f, out / f)
    if (runs[0] / "best").is_dir():
        shutil.copytree(runs[0] / "best", out / "best", dirs_exist_ok=True)
    atomic_write_npz(out / "dataset.npz", data)                   # compressed, as a run writes it
    (out / "union.json").write_text(json.dumps({"runs": record, "samples": int(len(data["obs"]))}, indent=2) + "\n")
    print(f"union_plan_value_data: {len(data['obs'])} samples of "
          + ", ".join(f"{r['run']} ({r['kept']} of {r['samples']})" for r in record) + f" in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
