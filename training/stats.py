"""Confidence intervals for comparisons over scenario suites.

Percentile bootstrap over scenarios, with a fixed seed so that a report is
reproducible. Paired differences resample scenarios jointly, which is what
makes a comparison of two controllers on the same suite sharp.
"""
from __future__ import annotations

import numpy as np

N_BOOT = 10_000
SEED = 20261213


def bootstrap_ci(values, level: float = 0.95, n_boot: int = N_BOOT, seed: int = SEED):
    """(mean, low, high) of the mean of ``values``."""
    v = np.asarray(values, float)
    if v.ndim != 1 or len(v) == 0:
        raise ValueError("bootstrap_ci needs a non-empty 1-D sample")
    rng = np.random.Generator(np.random.PCG64(seed))
    idx = rng.integers(0, len(v), size=(n_boot, len(v)))
    means = v[idx].mean(axis=1)
    a = (1.0 - level) / 2.0
    lo, hi = np.quantile(means, [a, 1.0 - a])
    return float(v.mean()), float(lo), float(hi)


def paired_difference_ci(a, b, level: float = 0.95, n_boot: int = N_BOOT, seed: int = SEED):
    """(mean, low, high) of mean(a - b), scenarios resampled as pairs."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in shape: {a.shape} vs {b.shape}")
    return bootstrap_ci(a - b, level, n_boot, seed)
