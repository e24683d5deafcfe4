"""Summary statistics of a sweep: mean ± std, the paired test, the median run.

scipy.stats does the test; these helpers fix the conventions every table shares.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
from scipy import stats

__all__ = ["mean_std", "median_index", "paired_wilcoxon", "percent_change"]


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (ddof = 1; NaN for fewer than two values)."""
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        return float("nan"), float("nan")
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else float("nan")


def paired_wilcoxon(x: Sequence[float], y: Sequence[float], alternative: str = "two-sided"):
    """p-value of the Wilcoxon signed-rank test of paired samples (same seeds).

    NaN when there is nothing to test: fewer than one pair, or every difference zero (the
    two algorithms gave the same values on every seed).
    """
    a = np.asarray(x, dtype=np.float64)
    b = np.asarray(y, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in length: {a.size} and {b.size}")
    d = a - b
    ok = np.isfinite(d)
    if not ok.any() or np.all(d[ok] == 0.0):
        return float("nan")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # small samples: scipy warns about the exact table
        return float(stats.wilcoxon(a[ok], b[ok], alternative=alternative).pvalue)


def median_index(values: Sequence[float], seeds: Sequence[int]) -> int:
    """Index of the median run: the lower median by value, ties broken by the seed."""
    if len(values) == 0:
        raise ValueError("median_index: no values")
    order = sorted(range(len(values)), key=lambda i: (values[i], seeds[i]))
    return order[(len(order) - 1) // 2]


def percent_change(value: float, reference: float) -> float:
    """(value − reference) / |reference| in per cent."""
    if reference == 0 or not np.isfinite(reference):
        return float("nan")
    return (value - reference) / abs(reference) * 100.0
