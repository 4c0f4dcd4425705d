"""Pareto fronts and hypervolume, for objectives that are all minimized.

Pure NumPy. A point ``a`` dominates ``b`` when it is no worse in every
objective and better in at least one. The hypervolume of a set is the measure
of the region it dominates inside the box bounded by a reference point
(every objective of interest must be below it); it is computed exactly, in two
dimensions by a sweep and in more by slicing along the last objective (the
"hypervolume by slicing objectives" recursion, fine for fronts of a few
hundred points).
"""
from __future__ import annotations

import numpy as np

__all__ = ["non_dominated", "hypervolume", "reference_point"]


def _as_points(points) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2:
        raise ValueError(f"points: expected an (n, m) array, got shape {p.shape}")
    return p


def non_dominated(points) -> np.ndarray:
    """Boolean mask of the non-dominated rows (all objectives minimized).
    Rows with a non-finite value are never on the front; duplicates of a
    front point are all kept."""
    p = _as_points(points)
    n = len(p)
    ok = np.all(np.isfinite(p), axis=1)
    mask = ok.copy()
    for i in np.flatnonzero(ok):
        if not mask[i]:
            continue
        others = p[ok]
        dominated = np.all(others <= p[i], axis=1) & np.any(others < p[i], axis=1)
        if dominated.any():
            mask[i] = False
    return mask if n else np.zeros(0, dtype=bool)


def reference_point(*sets, margin: float = 0.01) -> np.ndarray:
    """The worst value of every objective over all the given point sets,
    moved out by ``margin`` of each objective's range (so that extreme
    points still add volume): one reference point shared by the fronts
    that are compared."""
    p = np.vstack([_as_points(s) for s in sets])
    p = p[np.all(np.isfinite(p), axis=1)]
    lo, hi = p.min(axis=0), p.max(axis=0)
    span = np.where(hi > lo, hi - lo, np.maximum(np.abs(hi), 1.0))
    return hi + margin * span


def hypervolume(points, ref) -> float:
    """Exact hypervolume dominated by ``points`` (minimized) up to ``ref``."""
    p = _as_points(points)
    r = np.asarray(ref, dtype=float)
    if p.shape[1] != r.shape[0]:
        raise ValueError(f"ref has {r.shape[0]} objectives, points have {p.shape[1]}")
    p = p[np.all(np.isfinite(p), axis=1) & np.all(p < r, axis=1)]
    if len(p) == 0:
        return 0.0
    p = p[non_dominated(p)]
    return float(_hv(np.unique(p, axis=0), r))


def _hv(p: np.ndarray, r: np.ndarray) -> float:
    m = p.shape[1]
    if m == 1:
        return float(r[0] - p[:, 0].min())
    if m == 2:
        q = p[np.lexsort((p[:, 1], p[:, 0]))]       # by f1, then f2
        total, f2_best = 0.0, r[1]
        for k in range(len(q)):
            if q[k, 1] < f2_best:
                right = r[0]
                total += (right - q[k, 0]) * (f2_best - q[k, 1])
                f2_best = q[k, 1]
        return total
    # slice along the last objective: between consecutive levels the section
    # is the (m-1)-dimensional hypervolume of the points at or below the level
    q = p[np.argsort(p[:, -1])]
    levels = np.append(q[:, -1], r[-1])
    total = 0.0
    for k in range(len(q)):
        depth = levels[k + 1] - levels[k]
        if depth > 0:
            sub = q[:k + 1, :-1]
            sub = sub[non_dominated(sub)]
            total += depth * _hv(sub, r[:-1])
    return total
