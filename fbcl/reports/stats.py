"""The intervals the reports give: a percentile bootstrap of a mean over runs, and the Wilson score
interval of a pass rate k/n.

Both are deterministic: the bootstrap draws from ``numpy.random.default_rng(seed)``, so a report
of the same runs gives the same intervals on every machine and every rebuild.

    bootstrap_ci([0.5, 1.0, 0.75])     # (lo, hi) of the mean, 95 %
    wilson_interval(9, 10)             # (0.596, 0.982)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from statistics import NormalDist

LEVEL = 0.95  # the reports' interval level
RESAMPLES = 10_000  # bootstrap resamples per interval
SEED = 0  # numpy default_rng seed of every bootstrap


def _check_level(level: float) -> None:
    if not 0.0 < float(level) < 1.0:
        raise ValueError(f"level: {level!r} must lie in (0, 1), e.g. 0.95")


def bootstrap_ci(
    values: Sequence[float], level: float = LEVEL, resamples: int = RESAMPLES, seed: int = SEED
) -> tuple[float, float]:
    """The ``level`` percentile bootstrap interval of the mean of ``values`` (runs, e.g. seeds).

    ``resamples`` resamples of len(values) values drawn with replacement (numpy default_rng(seed));
    the interval is the (1 - level)/2 and (1 + level)/2 quantiles of their means. One value:
    [x, x] (nothing to resample); identical values: [x, x]. Refused: no values, NaN or infinite values.
    """
    import numpy as np

    _check_level(level)
    if int(resamples) < 1:
        raise ValueError(f"resamples: {resamples!r} must be at least 1")
    data = np.asarray([float(v) for v in values], dtype=float)
    if data.size == 0:
        raise ValueError("bootstrap_ci: no values (an interval needs at least one run)")
    if not np.all(np.isfinite(data)):
        raise ValueError(f"bootstrap_ci: values must be finite numbers (got {list(values)})")
    if data.size == 1 or np.all(data == data[0]):
        x = float(data[0]) if data.size == 1 else float(data.mean())
        return x, x
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, data.size, size=(int(resamples), data.size))
    means = data[picks].mean(axis=1)
    lo, hi = np.quantile(means, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return float(lo), float(hi)


def wilson_interval(k: int, n: int, level: float = LEVEL) -> tuple[float, float]:
    """The ``level`` Wilson score interval of a proportion of ``k`` successes in ``n`` trials.

    For 7/7 about [0.646, 1]; 9/10 about [0.596, 0.982]; 0/n starts at exactly 0 and n/n ends at
    exactly 1. Refused: n < 1 (no trials, no interval), k outside [0, n], a level outside (0, 1).
    """
    _check_level(level)
    if isinstance(k, bool) or isinstance(n, bool) or int(k) != k or int(n) != n:
        raise ValueError(f"wilson_interval: k and n must be whole numbers (got k={k!r}, n={n!r})")
    k, n = int(k), int(n)
    if n < 1:
        raise ValueError(f"wilson_interval: n={n}; a pass rate needs at least one run")
    if not 0 <= k <= n:
        raise ValueError(f"wilson_interval: k={k} must lie in [0, n={n}]")
    z = NormalDist().inv_cdf(0.5 + level / 2.0)
    p = k / n
    z2n = z * z / n
    centre = (p + z2n / 2.0) / (1.0 + z2n)
    half = z * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n)) / (1.0 + z2n)
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return lo, hi
