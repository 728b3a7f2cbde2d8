"""The timing lines of ``allanrs-cli analyze``: what the repair did and why (docs/theory.md §5.3)."""

from __future__ import annotations

import math

from .. import timing
from .._utils.words import lag1_clause
from ..analysis.outputs import Analysis


def plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def repair_line(a: Analysis) -> str | None:
    """One line that says what the timing repair did and why (docs/theory.md §5.3)."""
    t, r = a.timing, a.repair
    if t is None or r is None:
        return None
    jit = f"interval jitter {100 * t.rel_jitter:.2g} %{lag1_clause(t.dt_lag1_autocorr)}"
    if r["action"] == "none":
        if r["mode"] == "none":
            found = ", ".join(t.defects) or "no defect"
            return (
                f"timing (--repair none): samples used as they are at their mean rate; check found: {found}"
            )
        return f"timing: clean periodic clock ({jit}, no gaps or duplicates): samples used as they are, " + (
            "not resampled"
        )
    rep = t.repair
    if r["action"] == "mean_rate":
        return f"timing: {buffered_text(t, a.result.fs)}"
    what = (
        f"intervals really vary ({jit}): integrated, interpolated onto a uniform "
        f"{a.result.fs:.6g} Hz grid and differenced"
        if r["action"] == "resample"
        else f"uniform clock ({jit}): index time at the fitted {a.result.fs:.6g} Hz, not interpolated"
    )
    if rep is None:
        return f"timing: {what}"
    moved = r.get("sorted_in_chunk", 0) + rep.out_of_order_splits + rep.out_of_order_dropped
    parts = [
        f"{rep.n_in} samples -> {rep.n_out} grid rows in {plural(rep.n_segments, 'segment')}",
        f"{plural(rep.duplicates_dropped + rep.duplicates_merged, 'duplicate')} merged",
        f"{plural(rep.gaps_split, 'gap')} split, {rep.gaps_filled} filled",
        f"{moved} out-of-order handled",
    ]
    if "short_tau_correction" in a.result.extra:
        parts.append("short-τ interpolation bias added back")
    return f"timing: {what}; " + ", ".join(parts)


def buffered_text(t: timing.TimingReport, fs: float) -> str:
    """What the repair of buffered stamps did (docs/theory.md §5.4), for the timing line."""
    drift = t.clock_drift_ppm
    drift_s = (
        f"clock drift {drift:+.1f} ppm" if math.isfinite(drift) else "clock drift n/a (no declared rate)"
    )
    return (
        f"buffered stamps of a uniform clock (bursts {1e3 * t.median_dt_s:.3g} ms apart, "
        f"{plural(t.n_waits, 'wait')} of {1e3 * t.long_dt_mean_s:.3g} ms mean, residual "
        f"{1e3 * t.mean_rate_residual_rms_s:.3g} ms rms about the uniform clock): index time at the "
        f"mean rate {fs:.6g} Hz, {drift_s}; {plural(t.n_samples, 'sample')} used as they are, none "
        "lost, nothing interpolated"
    )
