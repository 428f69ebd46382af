"""Success rates with Wilson confidence intervals, and outcome shares, by sweep columns."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy.stats import binomtest

CONFIDENCE = 0.95


def wilson_interval(
    successes: int, trials: int, confidence: float = CONFIDENCE
) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion; (nan, nan) with no trials."""
    if trials == 0:
        return (np.nan, np.nan)
    ci = binomtest(successes, trials).proportion_ci(confidence_level=confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def rate_table(
    table: pd.DataFrame,
    by: Sequence[str],
    flag: str = "reached_target",
    confidence: float = CONFIDENCE,
) -> pd.DataFrame:
    """Per group of ``by``: runs, successes (``flag`` true), rate and its Wilson interval."""
    rows = []
    for key, group in table.groupby(list(by), sort=True, dropna=False):
        values = key if isinstance(key, tuple) else (key,)
        k = int(group[flag].fillna(False).astype(bool).sum())
        n = len(group)
        low, high = wilson_interval(k, n, confidence)
        rows.append(
            {
                **dict(zip(by, values, strict=True)),
                "runs": n,
                "successes": k,
                "rate": k / n,
                "ci_low": low,
                "ci_high": high,
            }
        )
    return pd.DataFrame(rows)


def outcome_shares(table: pd.DataFrame, by: Sequence[str]) -> pd.DataFrame:
    """Per group of ``by``: the share of runs ending in each outcome (rows sum to 1)."""
    return pd.crosstab([table[c] for c in by], table["outcome"], normalize="index")
