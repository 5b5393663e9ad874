"""Confidence intervals and tests for the report: Wilson intervals for rates, Student t intervals
for means, and the two-proportion z-test."""

from __future__ import annotations

import math

import numpy as np

Z95 = 1.959963984540054
# Two-sided 95% Student t quantiles t_{0.975, df} for df = 1..30.
_T975 = (12.7062047, 4.3026527, 3.1824463, 2.7764451, 2.5705818, 2.4469119, 2.3646243, 2.3060041,
         2.2621572, 2.2281389, 2.2009852, 2.1788128, 2.1603687, 2.1447867, 2.1314495, 2.1199053,
         2.1098156, 2.100922, 2.0930241, 2.0859634, 2.0796138, 2.0738731, 2.0686576, 2.0638986,
         2.0595386, 2.0555294, 2.0518305, 2.0484071, 2.0452296, 2.0422725)


def t_quantile(df: int) -> float:
    """t_{0.975, df}: exact table up to 30, Cornish-Fisher expansion beyond (error < 1e-4)."""
    if df < 1:
        return math.nan
    if df <= 30:
        return _T975[df - 1]
    z = Z95
    return (z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)
            + (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / (384 * df**3))


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float, float]:
    """(proportion, low, high) with the Wilson score interval; NaNs when n == 0."""
    if n == 0:
        return (math.nan, math.nan, math.nan)
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # the interval always holds p (k == n gives an upper bound of exactly 1; guard the rounding)
    return (p, min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half)))


def mean_ci(values) -> tuple[float, float, float, int]:
    """(mean, low, high, n) of the finite values with a t interval (low = high = mean when n == 1)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    n = int(v.size)
    if n == 0:
        return (math.nan, math.nan, math.nan, 0)
    m = float(v.mean())
    if n == 1:
        return (m, math.nan, math.nan, 1)
    half = t_quantile(n - 1) * float(v.std(ddof=1)) / math.sqrt(n)
    return (m, m - half, m + half, n)


def two_proportion_p(k1: int, n1: int, k2: int, n2: int) -> float:
    """Two-sided p value of the pooled two-proportion z-test of k1/n1 against k2/n2 (normal
    approximation; 1.0 when both rates are 0 or both are 1, NaN when a side has no episodes)."""
    if n1 == 0 or n2 == 0:
        return math.nan
    pooled = (k1 + k2) / (n1 + n2)
    var = pooled * (1 - pooled) * (1 / n1 + 1 / n2)
    if var <= 0:
        return 1.0
    z = (k1 / n1 - k2 / n2) / math.sqrt(var)
    return math.erfc(abs(z) / math.sqrt(2))
