"""The part of a record a temperature channel covers."""

from __future__ import annotations

import numpy as np

from ..exceptions import AllanError


def covered_span(c: np.ndarray) -> slice:
    """The samples from the first to the last finite temperature (an error if NaN remain
    inside: a gap in the channel, not its ends)."""
    ok = np.isfinite(c)
    idx = np.flatnonzero(ok)
    if idx.size == 0:
        raise AllanError("no sample has a finite temperature")
    span = slice(int(idx[0]), int(idx[-1]) + 1)
    inside = int((~ok[span]).sum())
    if inside:
        raise AllanError(
            f"the temperature is NaN at {inside} sample(s) inside its span: cannot compensate them"
        )
    return span
