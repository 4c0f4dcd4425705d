"""Write a plan-value model folder with other acting settings.

    python benchmarks/plan_values_settings.py SRC OUT min_gain=0.005 [peak_margin=N] [kappa=K] [kappa_rise=K]

OUT gets SRC's weights, copied, and SRC's ``plan_values.json`` with the
given selection settings (``agents.plan_values``: ``min_gain``,
``peak_margin``, ``kappa``, ``kappa_rise``) in place of its own and ``settings_from``
naming SRC and the settings, so ``plans:OUT`` acts exactly as
``plans:SRC,min_gain=0.005``. A folder, unlike a spec's overrides, is what
``models/`` ships and what the validation-only selection
(``benchmarks/select_policy.py``) runs. Settings so chosen are judged on
validation only (docs/training.md).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from terminal_entry.agents.plan_values import META, SETTINGS, WEIGHTS, PlanValues, parse_plans_spec  # noqa: E402


def write_settings(src, out, settings) -> Path:
    """OUT (module doc); ``settings`` ``KEY=VALUE`` texts of ``SETTINGS``, checked as a spec's."""
    src, out = Path(src), Path(out)
    _, over = parse_plans_spec(",".join([str(src), *settings]))
    if set(over) - set(SETTINGS):
        raise ValueError(f"only {', '.join(SETTINGS)} are a folder's acting settings, not "
                         f"{', '.join(sorted(set(over) - set(SETTINGS)))}")
    PlanValues(src, **over)                           # readable, and kappa > 0 only with member biases
    if out.resolve() == src.resolve():
        raise ValueError("OUT must be another folder than SRC")
    meta = json.loads((src / META).read_text())
    meta.update(over)
    meta["settings_from"] = {"folder": str(src), "settings": over}
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(src / WEIGHTS, out / WEIGHTS)
    (out / META).write_text(json.dumps(meta, indent=2) + "\n")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("src")
    ap.add_argument("out")
    ap.add_argument("settings", nargs="+", help="KEY=VALUE: min_gain, peak_margin, kappa or kappa_rise")
    a = ap.parse_args(argv)
    try:
        out = write_settings(a.src, a.out, a.settings)
    except (OSError, ValueError) as e:
        print(f"plan_values_settings: {e}", file=sys.stderr)
        return 2
    print(f"plan_values_settings: {out} (plans:{out}) acts as plans:{a.src},{','.join(a.settings)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
