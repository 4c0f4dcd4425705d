"""Merge plan-value model folders into one ensemble (a snapshot ensemble).

    python benchmarks/merge_plan_values.py OUT FOLDER FOLDER [FOLDER ...]

Every member of every FOLDER (each a ``terminal-entry plan-values`` model
folder over the same plan set and inputs: the fits of two iterations, or
of two seeds) becomes a member of OUT, whose output is their mean
(``training.plan_values.merge_folders``: the first folder's input
normalization, the others' folded into their first layers). OUT acts as
``plans:OUT`` (``kappa=K`` over all the members). Tried in docs/training.md
("A second counterfactual iteration"), judged on validation only.
"""
from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from terminal_entry.training.plan_values import folder_members, merge_folders  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("folders", nargs="+")
    a = ap.parse_args(argv)
    if len(a.folders) < 2:
        ap.error("give two or more folders to merge")
    try:
        out = merge_folders(a.folders, a.out)
    except (OSError, ValueError) as e:
        print(f"merge_plan_values: {e}", file=sys.stderr)
        return 2
    n = len(folder_members(out)[0])
    print(f"merge_plan_values: {n} members of {len(a.folders)} folders in {out} (plans:{out})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
