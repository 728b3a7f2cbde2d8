"""``compare``: predicted vs measured drift, where the prediction fails, and what is missing.

The measured second moment of each channel (velocity, position and, with a gyro, tilt) is split
into a systematic part (the mean over windows, squared: the same in every run, e.g. a temperature
ramp) and a random part (the spread about it). The excess over the prediction is explained by a
greedy non-negative fit of candidate growth laws, each a missing noise term of one sensor with
the prediction's own calibration (docs/theory.md §6). The fit runs in Rust
(``allan_core::drift::compare``: exact Lawson–Hanson NNLS, IRLS with model weights); this module
checks the inputs, assembles them, and words the verdict:

====================  =======================================================  ============
candidate             physical effect                                          part
====================  =======================================================  ============
accel_white           more accelerometer white noise than modelled             random
accel_bias            residual accelerometer bias (random constant per run)    random
accel_flicker         accelerometer bias instability                           random
accel_rrw             accelerometer bias random walk                           random
accel_ramp            temperature ramp of the accelerometer bias               systematic
gyro_*                the same gyro terms acting through tilt (g ∫ δθ)         as above
====================  =======================================================  ============

Gyro candidates also predict a tilt error, which the measured attitude confirms or refutes. When
no candidate brings the prediction inside the measured confidence band, the excess is "more than
any IMU term: estimator or timing" (the seed paper's EKF2 case).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from ..exceptions import AllanError
from .measurement import DriftMeasurement
from .prediction import DriftPrediction

FloatArray = npt.NDArray[np.float64]

EFFECTS = {
    "white": "white noise above the model",
    "bias": "residual bias (not removed by calibration)",
    "flicker": "bias instability",
    "rrw": "bias random walk",
    "ramp": "temperature ramp (bias drift)",
}
UNITS = {
    ("accel", "white"): "m/s/√s",
    ("accel", "bias"): "m/s²",
    ("accel", "flicker"): "m/s²",
    ("accel", "rrw"): "m/s²/√s",
    ("accel", "ramp"): "m/s³",
    ("gyro", "white"): "rad/√s",
    ("gyro", "bias"): "rad/s",
    ("gyro", "flicker"): "rad/s",
    ("gyro", "rrw"): "rad/s/√s",
    ("gyro", "ramp"): "rad/s²",
}
#: Largest fraction of compared points outside the measured band that still counts as agreement
#: (the same constant as ``allan_core::drift::compare::AGREE_FRACTION``, which stops the fit).
AGREE_FRACTION = 0.05
UNEXPLAINED = "more than any IMU term: estimator or timing"


@dataclass(frozen=True)
class FailRange:
    """A contiguous time range where the prediction lies outside the measured confidence band."""

    channel: str
    t_start_s: float
    t_end_s: float
    direction: str  # "under" (measured above prediction) or "over"


@dataclass(frozen=True)
class Explanation:
    """One missing term fitted to the excess, with its amplitude in SI units."""

    term: str
    effect: str
    amplitude: float
    unit: str
    chi2_before: float
    chi2_after: float

    def __str__(self) -> str:
        sensor = "gyro via tilt-gravity coupling" if self.term.startswith("gyro") else "accelerometer"
        return f"{self.effect} ({sensor}): {self.term.split('_', 1)[1]} = {self.amplitude:.3g} {self.unit}"


@dataclass(frozen=True, repr=False, eq=False)
class DriftComparison:
    """Result of :func:`compare`.

    Attributes
    ----------
    t : (n,) ndarray of float
        Measurement times, s.
    ratio_attitude, ratio_velocity, ratio_position : (n,) ndarray of float
        Measured RMS / predicted 1-σ (NaN where the prediction is 0).
    fails : list of FailRange
        Time ranges where the prediction is outside the measured confidence band.
    fail_fraction : float
        Fraction of compared points outside the band (all channels).
    explanations : list of Explanation
        Missing terms, best first, with fitted amplitudes.
    fail_fraction_after : float
        The same fraction once the explanations are added to the prediction.
    verdict : str
        One line: agreement, the missing effect(s), or :data:`UNEXPLAINED`.
    """

    t: FloatArray
    ratio_attitude: FloatArray
    ratio_velocity: FloatArray
    ratio_position: FloatArray
    fails: list[FailRange]
    fail_fraction: float
    explanations: list[Explanation]
    fail_fraction_after: float
    verdict: str

    @property
    def missing(self) -> list[str]:
        """Names of the fitted missing terms (``accel_rrw``, ``gyro_white``, ...)."""
        return [e.term for e in self.explanations]

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable copy."""
        return {
            "t_s": self.t.tolist(),
            "ratio_attitude": np.nan_to_num(self.ratio_attitude, nan=-1.0).tolist(),
            "ratio_velocity": np.nan_to_num(self.ratio_velocity, nan=-1.0).tolist(),
            "ratio_position": np.nan_to_num(self.ratio_position, nan=-1.0).tolist(),
            "fails": [vars(f) for f in self.fails],
            "fail_fraction": self.fail_fraction,
            "explanations": [vars(e) for e in self.explanations],
            "fail_fraction_after": self.fail_fraction_after,
            "verdict": self.verdict,
        }

    def __repr__(self) -> str:
        lines = [f"DriftComparison: {self.verdict}"]
        lines.append(f"{'t [s]':>7} {'meas/pred tilt':>15} {'vel':>8} {'pos':>8}")
        for tt in (1.0, 10.0, 30.0, 60.0, 300.0):
            if tt > self.t[-1] * (1 + 1e-9) or tt < self.t[0]:
                continue
            i = int(np.argmin(np.abs(self.t - tt)))
            lines.append(
                f"{self.t[i]:>7.4g} {self.ratio_attitude[i]:>15.3g} {self.ratio_velocity[i]:>8.3g} "
                f"{self.ratio_position[i]:>8.3g}"
            )
        for f in self.fails:
            lines.append(
                f"  fails ({f.direction}-predicts) {f.channel}: {f.t_start_s:.3g} s to {f.t_end_s:.3g} s"
            )
        for e in self.explanations:
            lines.append(f"  missing: {e}")
        lines.append(f"  points outside the band: {self.fail_fraction:.0%} -> {self.fail_fraction_after:.0%}")
        return "\n".join(lines)


def compare(
    prediction: DriftPrediction,
    measurement: DriftMeasurement,
    *,
    t_min: float | None = None,
    max_terms: int = 3,
    confidence: float = 0.997,
) -> DriftComparison:
    """Compare a drift prediction with a measurement and name what the prediction misses.

    Parameters
    ----------
    prediction : DriftPrediction
        From :func:`allanrs.drift.predict` (evaluated again at the measurement times).
    measurement : DriftMeasurement
        From :func:`allanrs.drift.measure`.
    t_min : float, optional
        Earliest time compared, s (default 10/fs: the first samples are discretisation-limited).
    max_terms : int
        Most missing terms to add.
    confidence : float
        Level of the band that decides where the prediction fails (default 99.7 %, "3σ";
        independent of the measurement's own display level, because neighbouring times share
        the same windows and a 68 % band is left by a third of a correct prediction).

    Returns
    -------
    DriftComparison
        Ratios vs time, failing ranges, fitted missing terms and a verdict.

    Notes
    -----
    Fit: for each channel c and time t, the excess of the measured random variance
    (RMS² − mean²) and systematic variance (mean², less its noise V/n) over the prediction is
    fitted as Σ a_j² L_j(t) with a_j ≥ 0 (greedy forward selection, NNLS), weighted by the χ²
    standard deviation √(2/ν) of each measured value. A term is added while it lowers χ² by at
    least 25 % and points remain outside the confidence band.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> rng = np.random.default_rng(2)
    >>> n, fs = 360_000, 100.0
    >>> walk = np.cumsum(rng.standard_normal((n, 3)), axis=0) * 3e-4 / np.sqrt(fs)   # hidden RRW
    >>> acc = 1e-3 * rng.standard_normal((n, 3)) + walk + [0, 0, 9.80665]
    >>> m = ar.drift.measure(acc, None, fs, window=30.0, calibration=30.0, mode="accel")
    >>> p = ar.drift.predict({"white": 1e-3 / np.sqrt(fs)}, t=m.t)
    >>> c = ar.drift.compare(p, m)
    >>> c.missing, round(c.explanations[0].amplitude, 4)  # true K = 3e-4 m/s²/√s
    (['accel_rrw'], 0.0003)
    """

    if not isinstance(prediction, DriftPrediction):
        raise AllanError(f"`prediction` must be a DriftPrediction, got {type(prediction)!r}")
    if not isinstance(measurement, DriftMeasurement):
        raise AllanError(f"`measurement` must be a DriftMeasurement, got {type(measurement)!r}")
    m = measurement
    tc = prediction.calibration_s
    if tc is not None and abs(tc - m.calibration_s) > 0.5 / m.fs:
        import warnings

        warnings.warn(
            f"prediction assumes a {tc:g} s calibration, the measurement used {m.calibration_s:g} s",
            stacklevel=2,
        )
    if m.mode == "accel" and prediction.has_gyro:
        import warnings

        warnings.warn(
            "the measurement integrates the accelerometer only (mode='accel'): the prediction's gyro "
            "terms are left out of the comparison",
            stacklevel=2,
        )
        prediction = replace(prediction, gyro_params={}, gyro_bias=0.0)
    p = prediction.at(m.t)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = {
            c: np.where(getattr(p, c) > 0, getattr(m, c) / getattr(p, c), np.nan)
            for c in ("attitude", "velocity", "position")
        }
    t0 = 10.0 / m.fs if t_min is None else float(t_min)
    if not np.any(m.t >= t0):
        raise AllanError(f"`t_min` = {t0:g} s leaves no measured time (window ends at {m.t[-1]:g} s)")
    nu = 2.0 * max(m.n_eff, 1.0)
    if not (0.0 < float(confidence) < 1.0):
        raise AllanError(f"`confidence` must lie in (0, 1), got {confidence!r}")
    alpha = 1.0 - float(confidence)
    band = (
        math.sqrt(nu / _core.chi2_quantile(1 - alpha / 2, nu)),
        math.sqrt(nu / _core.chi2_quantile(alpha / 2, nu)),
    )

    def measured(c: str) -> tuple[FloatArray, FloatArray]:
        return np.ascontiguousarray(getattr(m, c)), np.ascontiguousarray(m.systematic(c))

    r = _core.drift_compare(
        prediction._model_in(),
        t=np.ascontiguousarray(m.t),
        velocity=measured("velocity"),
        position=measured("position"),
        attitude=measured("attitude") if m.mode == "strapdown" else None,
        n_windows=m.n_windows,
        n_eff=m.n_eff,
        t_min=t0,
        max_terms=max(int(max_terms), 0),
        band=band,
    )
    fails = [FailRange(*f) for f in r["fails"]]
    frac0, frac = r["fail_fraction"], r["fail_fraction_after"]
    expl = []
    for term, amplitude, chi2_before, chi2_after in r["explanations"]:
        sensor, name = term.split("_", 1)
        expl.append(
            Explanation(term, EFFECTS[name], amplitude, UNITS[(sensor, name)], chi2_before, chi2_after)
        )
    n_under = sum(1 for f in fails if f.direction == "under")
    if frac0 <= AGREE_FRACTION:
        verdict = "prediction agrees with the measurement"
    elif frac <= 2 * AGREE_FRACTION and expl:
        verdict = "missing: " + "; ".join(str(e) for e in expl)
    elif n_under == 0:
        verdict = "prediction too pessimistic (measured below it everywhere it fails)"
    elif expl:
        verdict = f"{UNEXPLAINED}; partly " + "; ".join(str(e) for e in expl)
    else:
        verdict = UNEXPLAINED
    return DriftComparison(
        t=m.t,
        ratio_attitude=ratios["attitude"],
        ratio_velocity=ratios["velocity"],
        ratio_position=ratios["position"],
        fails=fails,
        fail_fraction=frac0,
        explanations=expl,
        fail_fraction_after=frac,
        verdict=verdict,
    )
