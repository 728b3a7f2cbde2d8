"""Diagnosis: compare a noise model with a measured Allan deviation, see where it fails, learn what
is missing, add it, watch the error fall.

::

    model = ar.fit(res, terms=["white", "rrw"])
    cmp = model.compare(res)        # residuals in units of their uncertainty, misfit τ ranges
    sug = cmp.suggest()             # refit with each missing term, ranked by an information criterion
    better = sug.best.model         # or model.add(sug.best.term).fit(res)
    better.compare(res)             # the error falls

The statistics (THEORY.md §2.7, §4.1) are computed in Rust (``allan_core::model::diagnose``):
residuals ``r = (ln(σ̂²/σ²_model) − E) / √V`` with the exact mean ``E = ψ(ν/2) − ln(ν/2)`` and
variance ``V = ψ'(ν/2)`` of ``ln(χ²_ν/ν)``, ν the SP 1065 EDF the model implies at each τ; a
goodness of fit with each point weighted by its octave density (near-independent points, because neighbouring
overlapping-ADEV points are correlated); candidates ranked by ``IC = χ²_eff + k ln n_eff``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from . import _core
from .exceptions import AllanError
from .model import PARAM_KEYS, NoiseModel, _term_tuples
from .result import AllanResult

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FloatArray = npt.NDArray[np.float64]
RESIDUAL_LIMIT, P_REJECT, MIN_EDF, MIN_DELTA_IC, STRONG_DELTA_IC = _core.diagnose_constants()


@dataclass(frozen=True)
class MisfitRange:
    """A contiguous τ range where the model leaves the measurement's uncertainty (|r| > 2).

    ``sign`` is +1 when the measurement lies above the model (model too low), -1 when below
    (model too high). ``significant`` when ``max_abs`` exceeds the family-wise 1 % threshold.
    """

    tau_lo: float
    tau_hi: float
    sign: int
    max_abs: float
    n_points: int
    significant: bool

    @property
    def side(self) -> str:
        """``"model too low"`` or ``"model too high"``."""
        return "model too low" if self.sign > 0 else "model too high"

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy."""
        return {
            "tau_lo_s": self.tau_lo,
            "tau_hi_s": self.tau_hi,
            "sign": self.sign,
            "side": self.side,
            "max_abs_residual": self.max_abs,
            "n_points": self.n_points,
            "significant": self.significant,
        }


def _ranges(d: dict[str, Any], result_tau: np.ndarray, residual: np.ndarray) -> tuple[MisfitRange, ...]:
    used = np.isfinite(residual)
    out = []
    for r in d["ranges"]:
        lo, hi = r["tau_lo"], r["tau_hi"]
        n = int(np.count_nonzero(used & (result_tau >= lo) & (result_tau <= hi)))
        out.append(
            MisfitRange(float(lo), float(hi), int(r["sign"]), float(r["max_abs"]), n, bool(r["significant"]))
        )
    return tuple(out)


_STATS = ("n_used", "n_nonfinite", "n_outside", "n_low_edf", "n_model_zero", "chi2", "n_eff", "chi2_eff")
_STATS2 = ("n_params", "dof_eff", "p_value", "ic", "range_threshold", "consistent")


@dataclass(frozen=True, repr=False, eq=False)
class Comparison:
    """A noise model against one axis of a measured Allan deviation.

    Attributes
    ----------
    model : NoiseModel
        The model compared.
    result : AllanResult
        The one-axis measurement.
    residual : (n,) ndarray of float
        Per τ of ``result``: ``(ln(σ̂²/σ²_model) − E)/√V`` in units of the point's own
        uncertainty (NaN where not diagnostic: NaN data, outside ``tau_range``, EDF < 3).
    edf : (n,) ndarray of float
        EDF the model implies at each τ.
    model_adev : (n,) ndarray of float
        Model ADEV at each τ, in the rate unit.
    ranges : tuple of MisfitRange
        Where the model fails, in τ order.
    stats : dict
        ``chi2`` (Σ r²), ``n_eff``, ``chi2_eff`` (Σ d_i r_i², d_i the octave density of point i), ``dof_eff``,
        ``p_value``, ``ic``, ``consistent`` and the counts of skipped points.
    tau_range : (float, float) or None
        The τ range (s) compared.
    """

    model: NoiseModel
    result: AllanResult
    residual: FloatArray
    edf: FloatArray
    model_adev: FloatArray
    ranges: tuple[MisfitRange, ...]
    stats: dict[str, Any]
    tau_range: tuple[float, float] | None = None

    @property
    def consistent(self) -> bool:
        """True when the model agrees with the measurement within its uncertainty
        (p ≥ 0.01 and no significant misfit range)."""
        return bool(self.stats["consistent"])

    @property
    def p_value(self) -> float:
        """Probability of a misfit at least this large if the model were right."""
        return float(self.stats["p_value"])

    @property
    def reduced_chi2(self) -> float:
        """``chi2_eff / dof_eff`` (≈ 1 for a right model)."""
        return float(self.stats["chi2_eff"] / self.stats["dof_eff"])

    @property
    def rms_residual(self) -> float:
        """Root-mean-square residual over the used points, in uncertainty units."""
        r = self.residual[np.isfinite(self.residual)]
        return float(np.sqrt(np.mean(r * r)))

    @property
    def significant_ranges(self) -> tuple[MisfitRange, ...]:
        """The misfit ranges beyond the family-wise threshold."""
        return tuple(r for r in self.ranges if r.significant)

    def suggest(self) -> Suggestion:
        """Refit with each missing term (and refinements), rank by an information criterion.

        Returns
        -------
        Suggestion
            Ranked :class:`Candidate` objects (best first), a verdict and plain-words advice.

        Raises
        ------
        AllanError
            Too few usable octaves to judge a candidate (need the model's parameters + 3).

        Examples
        --------
        >>> import allanrs as ar
        >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-6, "ramp": 3e-6}, fs=100.0, duration=3600.0, seed=2)
        >>> res = ar.adev(x, 100.0, taus="log", n_taus=40)
        >>> sug = ar.fit(res, terms=["white", "rrw"]).compare(res).suggest()
        >>> sug.verdict, sug.best.term
        ('missing', 'ramp')
        """
        return suggest(self)

    def plot(self, path: str | None = None) -> Figure:
        """:func:`allanrs.plot.compare` of this result and model."""
        from . import plot

        return plot.compare(self.result, [self.model], path=path)

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python (JSON-serialisable) copy with units."""
        s = {
            k: (bool(v) if k == "consistent" else float(v) if isinstance(v, float) else v)
            for k, v in self.stats.items()
        }
        return {
            "axis": self.model.axis,
            "unit": self.model.unit,
            "terms": self.model.terms,
            "tau_unit": "s",
            "tau": self.result.tau.tolist(),
            "residual": [None if not math.isfinite(v) else float(v) for v in self.residual],
            "model_adev": [None if not math.isfinite(v) else float(v) for v in self.model_adev],
            "ranges": [r.to_dict() for r in self.ranges],
            "stats": s,
            "consistent": self.consistent,
        }

    def _summary(self) -> str:
        s = self.stats
        state = "consistent" if self.consistent else "INCONSISTENT"
        return (
            f"{state}: χ²_eff = {s['chi2_eff']:.3g} on {s['dof_eff']:.3g} dof "
            f"({s['n_eff']:.3g} octaves, {s['n_used']} τ), p = {s['p_value']:.2g}, "
            f"rms residual {self.rms_residual:.2f}σ"
        )

    def __repr__(self) -> str:
        unit = f" [{self.model.unit}]" if self.model.unit else ""
        lines = [
            f"Comparison(axis={self.model.axis!r}{unit}, terms={self.model.terms})",
            "  " + self._summary(),
        ]
        skipped = {
            k: self.stats[k]
            for k in ("n_nonfinite", "n_outside", "n_low_edf", "n_model_zero")
            if self.stats[k]
        }
        if skipped:
            lines.append("  skipped points: " + ", ".join(f"{k[2:]} {v}" for k, v in skipped.items()))
        if not self.ranges:
            lines.append(f"  no τ range outside ±{RESIDUAL_LIMIT:g}σ")
        else:
            lines.append(f"  {'τ from [s]':>11} {'to [s]':>10} {'points':>6} {'max |r|':>8}  where")
            for r in self.ranges:
                flag = "" if r.significant else "  (within chance)"
                cols = f"{r.tau_lo:>11.4g} {r.tau_hi:>10.4g} {r.n_points:>6d} {r.max_abs:>8.2f}"
                lines.append(f"  {cols}  {r.side}{flag}")
        return "\n".join(lines)


def _model_spec(model: NoiseModel) -> tuple[list[tuple[str, float, float]], int]:
    k = int(model.fit_info.get("n_params", sum(len(PARAM_KEYS[t]) for t in model.terms)))
    return _term_tuples(model.term_names, model.params), k


def _one_axis(model: NoiseModel, result: AllanResult) -> AllanResult:
    if model.axis not in result.axes:
        raise AllanError(
            f"`result` has axes {list(result.axes)} but the model describes axis {model.axis!r}; "
            "compare with the result of that axis (or build the model with axis=...)"
        )
    one = result.axis(model.axis)
    if model.unit and one.units[0] and model.unit != one.units[0]:
        raise AllanError(
            f"`result` axis {model.axis!r} is in {one.units[0]!r} but the model is in {model.unit!r}; "
            "convert one of them first"
        )
    return one


def _curve_args(result: AllanResult, tau_range: tuple[float, float] | None) -> dict[str, Any]:
    lo, hi = (0.0, math.inf) if tau_range is None else (float(tau_range[0]), float(tau_range[1]))
    if not (0 <= lo < hi):
        raise AllanError(f"`tau_range` must be (low, high) seconds with 0 <= low < high, got {tau_range!r}")
    known = result.n_samples > 0 and math.isfinite(result.fs)
    info = (int(result.n_samples) if known else None, float(result.fs) if known else None, lo, hi)
    return {"info": info}


def _comparison(
    model: NoiseModel, one: AllanResult, d: dict[str, Any], tau_range: tuple[float, float] | None
) -> Comparison:
    residual = np.asarray(d["residual"], dtype=np.float64)
    stats = {k: d[k] for k in (*_STATS, *_STATS2)}
    return Comparison(
        model=model,
        result=one,
        residual=residual,
        edf=np.asarray(d["edf"], dtype=np.float64),
        model_adev=np.sqrt(np.asarray(d["model_avar"], dtype=np.float64)),
        ranges=_ranges(d, one.tau, residual),
        stats=stats,
        tau_range=tau_range,
    )


def compare(
    model: NoiseModel, result: AllanResult, *, tau_range: tuple[float, float] | None = None
) -> Comparison:
    """Compare a fitted ``model`` with the same axis of ``result``.

    Parameters
    ----------
    model : NoiseModel
        A fitted model (or one built from datasheet values with :meth:`NoiseModel.from_params`).
    result : AllanResult
        A measurement that has the model's axis (and unit); it must know its record length
        (``allanrs.adev`` results do; :meth:`AllanResult.from_arrays` needs ``n_pairs`` and ``fs``).
    tau_range : (float, float), optional
        Compare only τ in [low, high] s.

    Returns
    -------
    Comparison

    Raises
    ------
    AllanError
        An unfitted model, a result without the model's axis or in another unit, a result
        without record length, fewer than 3 usable points.

    Examples
    --------
    >>> import allanrs as ar
    >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-5}, fs=100.0, duration=3600.0, seed=1)
    >>> res = ar.adev(x, 100.0)
    >>> ar.fit(res, terms=["white", "rrw"]).compare(res).consistent
    True
    """
    model._require_fitted()
    one = _one_axis(model, result)
    d = _rank(one, model, [], tau_range)
    return _comparison(model, one, d["base"], tau_range)


def _rank(
    one: AllanResult, base: NoiseModel, candidates: list[NoiseModel], tau_range: tuple[float, float] | None
) -> dict[str, Any]:
    """``_core.rank_curve`` of ``base`` and ``candidates`` on the one-axis ``one``."""
    return _core.rank_curve(
        np.ascontiguousarray(one.tau, dtype=np.float64),
        np.ascontiguousarray(one.avar_2d[:, 0], dtype=np.float64),
        base=_model_spec(base),
        candidates=[_model_spec(m) for m in candidates],
        **_curve_args(one, tau_range),
    )


def term_evidence(
    reduced: NoiseModel,
    full: NoiseModel,
    result: AllanResult,
    *,
    tau_range: tuple[float, float] | None = None,
) -> tuple[float, bool]:
    """IC gain of ``full`` over ``reduced`` (one more term) on ``result``, and whether it is
    significant by the rule :meth:`Comparison.suggest` uses to add a term (ΔIC ≥ 2 when
    ``reduced`` fails, ≥ 6 when it passes). Both models must be fitted to the same axis (and
    ``tau_range``, in s, the τ range they were fitted on).

    Examples
    --------
    >>> import allanrs as ar
    >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-5}, fs=100.0, duration=3600.0, seed=1)
    >>> res = ar.adev(x, 100.0)
    >>> small, big = ar.fit(res, terms=["white", "rrw"]), ar.fit(res, terms=["white", "flicker", "rrw"])
    >>> term_evidence(small, big, res)[1]
    False
    """
    reduced._require_fitted()
    full._require_fitted()
    (r,) = _rank(_one_axis(reduced, result), reduced, [full], tau_range)["ranked"]
    return float(r["delta_ic"]), bool(r["significant"])


# -- suggestions ------------------------------------------------------------------------------
def _fmt(v: float) -> str:
    return f"{v:.3g}"


def _meaning(name: str, model: NoiseModel, fs: float) -> str:
    p, s = model.params, model.sigmas
    if name == "quantization":
        return (
            f"white angle noise, ADEV slope -1 at the smallest τ (Q = {_fmt(p['quantization'])}): ADC or "
            "timestamp resolution; if it sits only at the smallest τ, check the timestamps first"
        )
    if name == "white":
        return f"white rate noise, slope -1/2 (N = {_fmt(p['white'])}): broadband sensor noise (ARW/VRW)"
    if name == "flicker":
        return (
            f"bias instability, a flat floor (B = {_fmt(p['flicker'])}): "
            "1/f noise of the sensor and its electronics"
        )
    if name == "rrw":
        return (
            f"rate random walk, slope +1/2 (K = {_fmt(p['rrw'])}): "
            "the bias wanders (often temperature-driven)"
        )
    if name == "ramp":
        return (
            f"slow deterministic drift, slope +1 at the largest τ (R = {_fmt(p['ramp'])}): typically a "
            "temperature change during the recording; biases settle only once the sensor (and any heater) "
            "is thermally stable"
        )
    if name == "sinusoid":
        f0 = p["sinusoid_frequency"]
        return (
            f"periodic disturbance at f0 = {_fmt(f0)} ± {_fmt(s.get('sinusoid_frequency', math.nan))} Hz "
            f"(period {_fmt(1 / f0)} s, amplitude {_fmt(p['sinusoid_amplitude'])}): vibration, fan, pump, "
            "heater PWM or thermal cycling"
        )
    if name == "gauss_markov" and _is_band_limited(model, fs):
        fc, fc_sigma = corner_frequency(model)
        return (
            "white noise low-pass filtered inside the sensor (anti-alias / decimation filter): a "
            f"Gauss-Markov term with a short Tc = {_fmt(p['gauss_markov_tau'])} s, corner "
            f"fc = {_fmt(fc)} ± {_fmt(fc_sigma)} Hz, carries the white noise below the corner; a small "
            f"unfiltered white floor N = {_fmt(p['white'])} remains (band_limited_white has no floor)"
        )
    if name == "gauss_markov":
        return (
            f"exponentially correlated noise with Tc = {_fmt(p['gauss_markov_tau'])} ± "
            f"{_fmt(s.get('gauss_markov_tau', math.nan))} s (σ = {_fmt(p['gauss_markov_sigma'])}): "
            "a thermal time constant or internal filtering"
        )
    # band-limited white
    fc, fc_sigma = corner_frequency(model)
    n_eq = p["gauss_markov_sigma"] * math.sqrt(2 * p["gauss_markov_tau"])
    return (
        f"white noise low-pass filtered inside the sensor (anti-alias / decimation filter): corner "
        f"fc = {_fmt(fc)} ± {_fmt(fc_sigma)} Hz, density N = {_fmt(n_eq)} below it; neighbouring samples are "
        "correlated, so the ADEV falls below the -1/2 line at the smallest τ"
    )


def _is_band_limited(model: NoiseModel, fs: float) -> bool:
    """A Gauss-Markov term with Tc under 10 samples that carries more white density than the white term."""
    p = model.params
    if "gauss_markov_tau" not in p or "white" not in p:
        return False
    n_eq = p["gauss_markov_sigma"] * math.sqrt(2 * p["gauss_markov_tau"])
    short = p["gauss_markov_tau"] <= 10.0 / fs if math.isfinite(fs) else False
    return bool(short and n_eq > p["white"])


def corner_frequency(model: NoiseModel) -> tuple[float, float]:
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
    tc_sigma = model.sigmas.get("gauss_markov_tau", math.nan)
    fc = 1.0 / (2 * math.pi * tc)
    return fc, fc * tc_sigma / tc


@dataclass(frozen=True, repr=False, eq=False)
class Candidate:
    """One candidate change of the model, refitted on the measurement.

    Attributes
    ----------
    name : str
        The term added (``quantization`` ... ``gauss_markov``) or ``band_limited_white``
        (white replaced by a first-order low-pass of it: a Gauss-Markov term with short Tc).
    change : {"add", "refine"}
    model : NoiseModel
        The refitted model.
    comparison : Comparison
        Its comparison with the measurement.
    delta_ic : float
        Improvement of the information criterion over the refitted base (> 0: better).
    explains : (float, float) or None
        τ span (s) where the candidate lowers the squared residual by more than 4.
    significant : bool
        ``delta_ic >= 2`` when the base model fails, ``>= 6`` (strong evidence) when it passes.
    meaning : str
        Physical meaning in plain words, with the fitted values.
    """

    name: str
    change: str
    model: NoiseModel
    comparison: Comparison
    delta_ic: float
    explains: tuple[float, float] | None
    significant: bool
    meaning: str

    @property
    def term(self) -> str:
        """The term to add (``gauss_markov`` for ``band_limited_white``, which replaces white)."""
        return "gauss_markov" if self.name == "band_limited_white" else self.name

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy."""
        return {
            "name": self.name,
            "change": self.change,
            "delta_ic": float(self.delta_ic),
            "explains_tau_s": None if self.explains is None else list(self.explains),
            "significant": self.significant,
            "meaning": self.meaning,
            "consistent_after": self.comparison.consistent,
            "p_value_after": self.comparison.p_value,
            "chi2_eff_after": float(self.comparison.stats["chi2_eff"]),
            "model": self.model.to_dict(),
        }


@dataclass(frozen=True, repr=False, eq=False)
class Suggestion:
    """Ranked candidates (best first) and the verdict of a diagnosis.

    ``verdict`` is ``"nothing_missing"`` (the model is consistent and no candidate is strongly
    better), ``"missing"`` (the best candidate is significant and consistent),
    ``"partly_explained"`` (it helps but a misfit remains) or
    ``"unexplained"`` (no known term helps: the misfit is outside every known term).
    ``message`` says it in plain words; ``hints`` adds advice (e.g. check timestamps).
    """

    base: Comparison
    candidates: tuple[Candidate, ...]
    verdict: str
    message: str
    hints: tuple[str, ...]
    n_failed: int = 0

    @property
    def alternatives(self) -> tuple[str, ...]:
        """Other significant candidates within ΔIC 2 of the best: the data cannot tell them apart
        (e.g. a one-octave hump fits a sinusoid, a Gauss-Markov term and flicker alike)."""
        if self.best is None:
            return ()
        top = self.candidates[0].delta_ic
        return tuple(c.name for c in self.candidates[1:] if c.significant and top - c.delta_ic < MIN_DELTA_IC)

    @property
    def best(self) -> Candidate | None:
        """The best candidate when the verdict names one (``missing`` or ``partly_explained``)."""
        return self.candidates[0] if self.verdict in ("missing", "partly_explained") else None

    def __iter__(self) -> Iterator[Candidate]:
        return iter(self.candidates)

    def __len__(self) -> int:
        return len(self.candidates)

    def __getitem__(self, i: int) -> Candidate:
        return self.candidates[i]

    def summary(self) -> str:
        """Three plain lines for a CLI summary: the fit before, the suggestion, the fit after.

        Examples
        --------
        >>> import allanrs as ar
        >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-6, "ramp": 3e-6}, fs=100.0, duration=3600.0, seed=2)
        >>> res = ar.adev(x, 100.0, taus="log", n_taus=40)
        >>> print(ar.fit(res, terms=["white", "rrw"]).compare(res).suggest().summary())
        x: white+rrw INCONSISTENT: χ²_eff = 41.7 on 15 dof (17 octaves, 37 τ), p = 0.00026, rms residual 1.60σ
          suggested: ramp (ΔIC 27.1)
          after: consistent: χ²_eff = 11.8 on 14 dof (17 octaves, 37 τ), p = 0.63, rms residual 0.86σ
        """
        head = f"{self.base.model.axis}: {'+'.join(self.base.model.terms)} {self.base._summary()}"
        best = self.best
        if best is None:
            return head + f"\n  {self.message}"
        return (
            f"{head}\n  suggested: {best.name} (ΔIC {best.delta_ic:.1f})"
            f"\n  after: {best.comparison._summary()}"
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python (JSON-serialisable) copy."""
        return {
            "verdict": self.verdict,
            "message": self.message,
            "hints": list(self.hints),
            "alternatives": list(self.alternatives),
            "base": self.base.to_dict(),
            "candidates": [c.to_dict() for c in self.candidates],
            "n_failed": self.n_failed,
        }

    def __repr__(self) -> str:
        lines = [f"Suggestion for {self.base.model.terms} on axis {self.base.model.axis!r}: {self.verdict}"]
        lines.append("  base: " + self.base._summary())
        lines.append(
            f"  {'rank':>4} {'candidate':<19} {'ΔIC':>8} {'explains τ [s]':>19} {'p after':>8}  consistent"
        )
        for i, c in enumerate(self.candidates, 1):
            span = "-" if c.explains is None else f"{c.explains[0]:.3g}–{c.explains[1]:.3g}"
            ok = "yes" if c.comparison.consistent else "no"
            lines.append(
                f"  {i:>4} {c.name:<19} {c.delta_ic:>8.2f} {span:>19} {c.comparison.p_value:>8.2g}  {ok}"
            )
        lines.append("  " + self.message)
        lines.extend(f"  hint: {h}" for h in self.hints)
        return "\n".join(lines)


def _span(r: MisfitRange) -> str:
    return f"τ = {r.tau_lo:.3g}–{r.tau_hi:.3g} s ({r.side})"


def filter_region(result: AllanResult) -> float:
    """Shortest τ (s) worth fitting on a one-axis curve: past a rising start, if there is one.

    At the shortest τ of a still IMU white noise dominates (slope −1/2; quantization −1). An ADEV
    that *rises* from its first to its second point there is the sensor's own low-pass filter
    (a digital anti-alias / decimation filter of high order, e.g. the DJI A3 / N3 accelerometers:
    slope ≈ +0.9 up to a maximum near 40 ms), which no IEEE 952 term describes — a first-order
    band-limited white only rises as √τ. The fit should start at 4x the τ of that first maximum,
    where a first-order filter's deficit is down to ≈ 10 % in ADEV (Gauss–Markov maximum at
    τ ≈ 1.89 Tc, deficit ≈ 1.5 Tc/τ in AVAR; THEORY.md §2.2). Returns ``result.tau[0]`` when the
    curve does not rise at its start, or does not start within 4 samples of the rate.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> tau = np.geomspace(0.0025, 100.0, 40)
    >>> rising = np.where(tau < 0.04, 1e-3 * tau / 0.04, 1e-3 * np.sqrt(0.04 / tau))
    >>> res = ar.AllanResult.from_arrays(tau, rising, fs=400.0)
    >>> peak = tau[tau < 0.04][-1]  # the last rising point, 0.0377 s
    >>> bool(ar.diagnose.filter_region(res) == 4 * peak)
    True
    """
    tau, a = result.tau, result.adev_2d[:, 0]
    ok = np.isfinite(a)
    tau, a = tau[ok], a[ok]
    starts_at_rate = math.isfinite(result.fs) and tau.size > 0 and tau[0] * result.fs <= 4.0
    if tau.size < 3 or not starts_at_rate or a[1] <= a[0]:
        return float(tau[0]) if tau.size else math.nan
    falling = np.flatnonzero(np.diff(a) < 0)
    if falling.size == 0:
        return float(tau[0])
    return 4.0 * float(tau[falling[0]])


def _hints(base: Comparison) -> list[str]:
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


def suggest(comparison: Comparison) -> Suggestion:
    """Refit with each missing term and each refinement; rank by the information criterion.

    See :meth:`Comparison.suggest`.
    """
    base_model = comparison.model
    one, tau_range = comparison.result, comparison.tau_range
    base_refit = NoiseModel(base_model.term_names, axis=base_model.axis, unit=base_model.unit).fit(
        one, tau_range=tau_range
    )
    base_cmp = compare(base_refit, one, tau_range=tau_range)
    need = base_cmp.stats["n_params"] + 3
    if base_cmp.stats["n_eff"] < need:
        raise AllanError(
            f"`result` spans {base_cmp.stats['n_eff']:.1f} octave(s) of usable τ "
            f"({base_cmp.stats['n_used']} points); judging a candidate against the "
            f"{base_cmp.stats['n_params']} parameter(s) of {base_model.terms} needs at least {need}"
        )
    names: list[str] = []
    models: list[NoiseModel] = []
    n_failed = 0
    for name, terms in _core.candidate_changes(list(base_model.term_names)):
        start = {} if name == "band_limited_white" else dict(base_refit.params)
        try:
            m = NoiseModel(
                tuple(terms), axis=base_model.axis, unit=base_model.unit, fit_info={"start": start}
            ).fit(one, tau_range=tau_range)
        except AllanError:
            n_failed += 1
            continue
        names.append(name)
        models.append(m)
    d = _rank(one, base_refit, models, tau_range)
    cands = []
    for r in d["ranked"]:
        i = r["index"]
        name = names[i]
        cmp_i = _comparison(models[i], one, d["candidates"][i], tau_range)
        cands.append(
            Candidate(
                name=name,
                change="refine" if name == "band_limited_white" else "add",
                model=models[i],
                comparison=cmp_i,
                delta_ic=float(r["delta_ic"]),
                explains=None
                if r["explains"] is None
                else (float(r["explains"][0]), float(r["explains"][1])),
                significant=bool(r["significant"]),
                meaning=_meaning(name, models[i], one.fs),
            )
        )
    verdict = str(d["verdict"])
    message = _message(verdict, base_cmp, cands)
    hints = _hints(base_cmp)
    out = Suggestion(base_cmp, tuple(cands), verdict, message, (), n_failed)
    if out.alternatives:
        hints.append(
            f"{', '.join(out.alternatives)} explain(s) the data almost as well (ΔIC within {MIN_DELTA_IC:g} "
            f"of {cands[0].name}): the curve alone cannot tell them apart; check their physical meaning"
        )
    return Suggestion(base_cmp, tuple(cands), verdict, message, tuple(hints), n_failed)


def _message(verdict: str, base: Comparison, cands: list[Candidate]) -> str:
    if verdict == "nothing_missing":
        return "nothing significant is missing: the model agrees with the measurement within its uncertainty"
    shown = base.significant_ranges or base.ranges
    where = "; ".join(_span(r) for r in shown) or (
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
        "; ".join(_span(r) for r in (best.comparison.significant_ranges or best.comparison.ranges)) or "all τ"
    )
    return head + f"; a misfit remains at {left}, outside every known term"
