"""Plain words for a diagnosis: the misfit spans, the verdict message and hints. The meaning of
each candidate term with its fitted values comes with the suggestion from the Rust core
(``allan_core::model::meaning``)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from .. import _core
from .curve import CandidateLike, ComparisonLike, MisfitRange, NoiseModelLike


def corner_frequency(model: NoiseModelLike) -> tuple[float, float]:
    """Corner ``fc = 1/(2π Tc)`` (Hz) and its one-sigma uncertainty of a band-limited-white model
    (white replaced by a Gauss-Markov term).

    Examples
    --------
    >>> import allanrs as ar
    >>> m = ar.NoiseModel.from_params({"gauss_markov_sigma": 1.0, "gauss_markov_tau": 0.02})
    >>> round(corner_frequency(m)[0], 3)
    7.958
    """
    tc = model.params["gauss_markov_tau"]
    return _core.corner_frequency(tc, model.sigmas.get("gauss_markov_tau", math.nan))


def span_text(r: MisfitRange) -> str:
    return f"τ = {r.tau_lo:.3g}–{r.tau_hi:.3g} s ({r.side})"


def hints(base: ComparisonLike) -> list[str]:
    out = []
    sig = base.significant_ranges
    tau0 = 1.0 / base.result.fs
    if sig and all(r.sign > 0 and r.tau_lo <= 1.5 * tau0 and r.tau_hi <= 4.5 * tau0 for r in sig):
        out.append(
            "the excess sits only at the smallest τ: check the timestamps (jitter or mis-paired intervals "
            "times a DC offset add white-angle-like noise) before trusting a quantization term"
        )
    if any(r.sign < 0 and r.tau_lo <= 1.5 * tau0 for r in sig):
        out.append(
            "a deficit at the smallest τ comes from a digital low-pass / decimation filter, resampling or "
            "duplicated samples; fit with tau_range=(8/fs, ...) if band-limited white does not explain it"
        )
    return out


def message(verdict: str, base: ComparisonLike, cands: Sequence[CandidateLike]) -> str:
    if verdict == "nothing_missing":
        return "nothing significant is missing: the model agrees with the measurement within its uncertainty"
    shown = base.significant_ranges or base.ranges
    where = "; ".join(span_text(r) for r in shown) or (
        "no single τ range" if base.consistent else "spread over all τ"
    )
    if verdict == "unexplained":
        return (
            f"the model fails at {where}, and no known term (nor band-limited white) explains it: the "
            "misfit is outside every known term (look for a sensor filter, a timing defect or a "
            "non-stationary recording)"
        )
    best = cands[0]
    head = f"{'missing' if verdict == 'missing' else 'partly explained by'}: {best.name} — {best.meaning}"
    if verdict == "missing":
        why = (
            f" (the base passes the overall test, p = {base.p_value:.2g}, but ΔIC = {best.delta_ic:.1f} "
            "is strong evidence)"
            if base.consistent
            else ""
        )
        return head + f"; with it the fit is consistent (p = {best.comparison.p_value:.2g}){why}"
    left = (
        "; ".join(span_text(r) for r in (best.comparison.significant_ranges or best.comparison.ranges))
        or "all τ"
    )
    return head + f"; a misfit remains at {left}, outside every known term"


def temperature_finding(
    axis: str, span: float, unit: str, t_lo: float, t_hi: float, p_value: float, collinear: bool
) -> str:
    """The "temperature-driven bias" finding of one axis, in the core's words (cause and fix;
    docs/theory.md §16.5). Not ranked with the Allan-variance candidates: it is a regression
    on the temperature channel, a separate finding.

    Examples
    --------
    >>> temperature_finding("gyro_x", 4.2e-3, "rad/s", 25, 55, 1e-30, False)[:62]
    'temperature-driven bias on gyro_x: the bias changes by 0.0042 '
    """
    return _core.temperature_meaning(axis, span, unit, t_lo, t_hi, p_value, collinear)
