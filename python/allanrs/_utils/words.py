"""Numbers in the summary's words: a share as a percentage that never reads 0 % or 100 % when
it is neither, a statistic left out when it is undefined."""

from __future__ import annotations

import math


def percent(fraction: float) -> str:
    """``fraction`` (0..1) as a whole percentage: ``"< 1 %"`` for a share above 0 that rounds
    to 0, ``"> 99 %"`` for one below 1 that rounds to 100.

    >>> percent(0.0), percent(0.003), percent(0.07), percent(0.998), percent(1.0)
    ('0 %', '< 1 %', '7 %', '> 99 %', '100 %')
    """
    p = 100.0 * fraction
    if 0.0 < p < 0.5:
        return "< 1 %"
    if 99.5 <= p < 100.0:
        return "> 99 %"
    return f"{p:.0f} %"


def lag1_clause(r: float) -> str:
    """``", lag-1 r +0.25"`` of the intervals' lag-1 autocorrelation, or ``""`` when it is
    undefined (NaN: intervals that never vary, or too few of them).

    >>> lag1_clause(-0.5), lag1_clause(float("nan"))
    (', lag-1 r -0.50', '')
    """
    return f", lag-1 r {r:+.2f}" if math.isfinite(r) else ""
