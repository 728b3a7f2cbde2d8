"""The whole-recording analysis: per axis fit → compare → suggest → refit, Kalibr values, figure.

This is what ``allanrs-cli analyze`` runs; it composes :func:`allanrs.fit`,
:meth:`NoiseModel.compare` and :meth:`Comparison.suggest` and adds nothing numerical of its own.

>>> import allanrs as ar
>>> x = ar.simulate({"white": 1.7e-4, "rrw": 2e-6, "ramp": 3e-7}, fs=100.0, duration=7200.0, seed=11)
>>> res = ar.adev(x, 100.0, n_taus=50, axes=["gyro_z"], units=["rad/s"])
>>> (a,) = ar.analysis.analyze_axes(res, terms=["white", "rrw"])
>>> a.added, a.final_comparison.consistent
(['ramp'], True)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from .exceptions import AllanError
from .model import NoiseModel, fit
from .result import AllanResult

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .diagnose import Comparison, Suggestion

BASE_TERMS = ("white", "flicker", "rrw")
KALIBR_UNITS = {
    "gyroscope_noise_density": "rad/s/sqrt(Hz)",
    "gyroscope_random_walk": "rad/s^2/sqrt(Hz)",
    "accelerometer_noise_density": "m/s^2/sqrt(Hz)",
    "accelerometer_random_walk": "m/s^3/sqrt(Hz)",
}
SENSOR_PREFIX = {"rad/s": "gyroscope", "m/s^2": "accelerometer"}


@dataclass(frozen=True, repr=False, eq=False)
class AxisAnalysis:
    """The diagnosis of one axis: the first model, what was missing, the final model.

    ``steps`` holds one :class:`Suggestion` per round (at most ``max_additions`` terms are added,
    each only when the diagnosis calls it significant); ``added`` lists the terms that were added.
    """

    axis: str
    unit: str
    first: NoiseModel
    first_comparison: Comparison
    final: NoiseModel
    final_comparison: Comparison
    steps: tuple[Suggestion, ...] = ()
    added: list[str] = field(default_factory=list)
    #: τ range fitted: None for the whole curve, else (low, inf) past the sensor's filter region
    #: (:func:`allanrs.diagnose.filter_region`).
    tau_range: tuple[float, float] | None = None

    @property
    def last_suggestion(self) -> Suggestion | None:
        """The last diagnosis made (None when the first model was consistent)."""
        return self.steps[-1] if self.steps else None

    def summary(self) -> str:
        """Plain lines: the fit before, what was added and why, the fit after (or what remains)."""
        head = f"{self.axis}: {'+'.join(self.first.terms)} {self.first_comparison._summary()}"
        lines = [head]
        if self.tau_range is not None:
            lines.append(
                f"  fitted from τ = {self.tau_range[0]:.3g} s: the ADEV rises at the shortest τ, where the "
                "sensor's own low-pass filter dominates (no IEEE 952 term describes it)"
            )
        for s in self.steps:
            if s.best is not None and s.best.name in self.added:
                lines.append(f"  missing: {s.best.name} (ΔIC {s.best.delta_ic:.1f}) — {s.best.meaning}")
            else:
                lines.append(f"  {s.message}")
            lines.extend(f"  hint: {h}" for h in s.hints)
        if self.added:
            lines.append(f"  after: {'+'.join(self.final.terms)} {self.final_comparison._summary()}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy (for result.json)."""
        return {
            "axis": self.axis,
            "unit": self.unit,
            "first_model": self.first.to_dict(),
            "first_comparison": self.first_comparison.to_dict(),
            "suggestions": [s.to_dict() for s in self.steps],
            "added": list(self.added),
            "tau_range": list(self.tau_range) if self.tau_range is not None else None,
            "final_model": self.final.to_dict(),
            "final_comparison": self.final_comparison.to_dict(),
        }

    def __repr__(self) -> str:
        return self.summary()


def analyze_axes(
    result: AllanResult,
    terms: Sequence[str] | None = None,
    *,
    max_additions: int = 2,
) -> list[AxisAnalysis]:
    """Fit ``terms`` to every axis, then let the diagnosis add what is missing.

    An axis whose ADEV rises at its shortest τ and that the loop cannot explain over the whole
    curve (a high-order internal low-pass filter; a vibration line there is explained by the
    sinusoid term and kept) is analysed again from past that region only
    (:func:`allanrs.diagnose.filter_region`; ``AxisAnalysis.tau_range`` and the summary say so).

    Parameters
    ----------
    result : AllanResult
        With confidence intervals (the default of :func:`allanrs.adev`).
    terms : sequence of str, optional
        First model; default white + flicker + rrw (N, B, K).
    max_additions : int
        Largest number of terms added per axis. A term (or the band-limited-white refinement)
        is added only when :meth:`Comparison.suggest` finds it significant.

    Returns
    -------
    list of AxisAnalysis
        One per axis, in the result's order.
    """
    base = tuple(terms) if terms is not None else BASE_TERMS
    if int(max_additions) < 0:
        raise AllanError(f"`max_additions` must be >= 0, got {max_additions!r}")
    from .diagnose import filter_region

    out = []
    for name in result.axes:
        res = result.axis(name)
        a = _analyze_axis(res, base, int(max_additions), None)
        if not a.final_comparison.consistent:
            lo = filter_region(res)
            if lo > res.tau[0]:  # unexplained and rising at its start: fit past the filter
                a = _analyze_axis(res, base, int(max_additions), (lo, math.inf))
        out.append(a)
    return out


def _analyze_axis(
    res: AllanResult, base: Sequence[str], max_additions: int, rng: tuple[float, float] | None
) -> AxisAnalysis:
    """fit → compare → (suggest → add) up to ``max_additions`` times, on one axis and τ range."""
    first = cast(NoiseModel, fit(res, terms=list(base), tau_range=rng))  # one axis -> one NoiseModel
    cmp = first.compare(res, tau_range=rng)
    model, final_cmp, steps, added = first, cmp, [], []
    for _ in range(max_additions):
        if final_cmp.consistent:
            break
        sug = final_cmp.suggest()
        steps.append(sug)
        best = sug.best
        if best is None or not best.significant:
            break
        model, final_cmp = best.model, best.comparison
        added.append(best.name)
    return AxisAnalysis(res.axes[0], res.units[0], first, cmp, model, final_cmp, tuple(steps), added, rng)


def white_density(m: NoiseModel) -> tuple[float, float, str]:
    """White-noise density N of a model (input unit·√s), its σ and where it comes from; for
    band-limited white (Gauss–Markov) the low-frequency level σ√(2Tc), with no σ.

    >>> import allanrs as ar
    >>> m = ar.NoiseModel(["white", "rrw"], params={"white": 2e-4, "rrw": 2e-5})
    >>> ar.analysis.white_density(m)[::2]
    (0.0002, 'white')
    """
    p, s = m.params, m.sigmas
    if "white" in p:
        return p["white"], s.get("white", math.nan), "white"
    if "gauss_markov_sigma" in p:
        sig, tc = p["gauss_markov_sigma"], p["gauss_markov_tau"]
        return (
            sig * math.sqrt(2 * tc),
            math.nan,
            f"band-limited white (corner {1 / (2 * math.pi * tc):.3g} Hz)",
        )
    return 0.0, math.nan, "none"


def kalibr_model(a: AxisAnalysis, result: AllanResult) -> tuple[NoiseModel, str]:
    """The model Kalibr's N and K are read from, and why.

    Kalibr's model has no bias-instability term. When the final model carries a flicker term
    that the data do not support — refitting without it, the diagnosis would not add it back
    (:func:`allanrs.diagnose.term_evidence`: the same IC rule that adds terms) — N and K come
    from that refit: an unsupported term fitted above zero trades off against K (they share the
    τ range around the ADEV minimum) and biases K low. Otherwise the final model is used.
    """
    from .diagnose import term_evidence

    m = a.final
    if m.params.get("flicker", 0.0) <= 0.0:
        return m, "final model"
    one = result.axis(a.axis)
    rng = a.final_comparison.tau_range  # the τ range the final model was fitted and judged on
    start = {k: v for k, v in m.params.items() if k != "flicker"}
    terms = tuple(t for t in m.term_names if t != "flicker")
    try:
        reduced = NoiseModel(terms, axis=m.axis, unit=m.unit, fit_info={"start": start}).fit(
            one, tau_range=rng
        )
        delta_ic, significant = term_evidence(reduced, m, one, tau_range=rng)
    except AllanError as exc:
        return m, f"final model (refit without flicker failed: {exc})"
    if significant:
        return m, f"final model (flicker supported, ΔIC = {delta_ic:.1f})"
    return reduced, f"{'+'.join(terms)} (flicker not supported, ΔIC = {delta_ic:.1f})"


def kalibr(analyses: Sequence[AxisAnalysis], result: AllanResult) -> dict[str, Any]:
    """Kalibr fields: per sensor the rms over its axes, per axis the detail.

    Per axis N and K come from :func:`kalibr_model` (the final model, without a flicker term the
    data do not support). A rate random walk the data do not support (fitted at zero) is
    replaced by its one-sigma upper bound and flagged, and the warning says how long a recording
    would resolve it.
    """
    per_axis: dict[str, dict[str, Any]] = {}
    warnings: list[str] = []
    for a in analyses:
        m, k_model = kalibr_model(a, result)
        n, n_sig, n_from = white_density(m)
        k = float(m.params.get("rrw", 0.0))
        k_sig = float(m.sigmas.get("rrw", math.nan))
        k_bound = "rrw" in m.fit_info.get("at_zero", ()) or k == 0.0
        if k_bound:
            k = k_sig if math.isfinite(k_sig) and k_sig > 0 else float(result.axis(a.axis).adev[-1])
        per_axis[a.axis] = {
            "unit": a.unit,
            "N": n,
            "N_sigma": n_sig,
            "N_from": n_from,
            "K": k,
            "K_sigma": k_sig,
            "K_upper_bound": k_bound,
            "B": float(a.final.params.get("flicker", 0.0)),
            "terms": a.final.terms,
            "kalibr_model": k_model,
            "consistent": a.final_comparison.consistent,
            "p_value": a.final_comparison.p_value,
        }
    out: dict[str, Any] = {
        "method": "weighted fit of the diagnosed noise model (allanrs.fit + compare/suggest), "
        "without a flicker term the data do not support (Kalibr has none)",
        "axes": per_axis,
    }
    for unit, sensor in SENSOR_PREFIX.items():
        axes = [ax for ax, v in per_axis.items() if v["unit"] == unit]
        if not axes:
            continue
        out[f"{sensor}_noise_density"] = float(np.sqrt(np.mean([per_axis[x]["N"] ** 2 for x in axes])))
        out[f"{sensor}_random_walk"] = float(np.sqrt(np.mean([per_axis[x]["K"] ** 2 for x in axes])))
        out[f"{sensor}_noise_density_max"] = max(per_axis[x]["N"] for x in axes)
        out[f"{sensor}_random_walk_max"] = max(per_axis[x]["K"] for x in axes)
        bounded = [x for x in axes if per_axis[x]["K_upper_bound"]]
        if bounded:
            warnings.append(_short_for_k(bounded, per_axis, result))
    out["warnings"] = warnings
    return out


def _short_for_k(axes: list[str], per_axis: dict[str, dict[str, Any]], result: AllanResult) -> str:
    """Teach what to do when K is not resolved: its +1/2 slope only shows at τ beyond the longest
    usable τ (about L/4), and that grows only with the recording length."""
    have = result.n_samples / result.fs
    return (
        f"K (rate random walk) not resolved on {', '.join(axes)}: no +1/2 region up to the longest "
        f"τ = {result.tau[-1]:.4g} s of this {human_duration(have)} recording, so the value used is "
        f"K's 1σ upper bound; record at least {human_duration(4 * have)} (the longest usable τ grows "
        "with the length) to measure it"
    )


def human_duration(seconds: float) -> str:
    """``"45 s"``, ``"25 min"``, ``"8.0 h"``."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def figure(result: AllanResult, analyses: Sequence[AxisAnalysis], path: str | None = None) -> Figure:
    """Per sensor (unit): ADEV with CI band, final model and its terms, residual panel (±2 band,
    significant misfit ranges of the final model shaded), as a matplotlib Figure (saved to
    ``path`` when given, any format matplotlib writes). :func:`save_figure` writes the same
    figure as PNG much faster.

    >>> import allanrs as ar
    >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-5}, 100.0, 600.0, seed=1)
    >>> res = ar.adev(x, 100.0, axes=["gyro_x"], units=["rad/s"])
    >>> fig = ar.analysis.figure(res, ar.analysis.analyze_axes(res))
    >>> [ax.get_xscale() for ax in fig.axes]
    ['log', 'log']
    """
    from . import _report_figure as rf

    return rf.draw_matplotlib(rf.spec(result, analyses), path)


def save_figure(result: AllanResult, analyses: Sequence[AxisAnalysis], path: str | Path) -> None:
    """Write the :func:`figure` to ``path``: a ``.png`` is rendered natively (Rust, plotters:
    ~20 ms, no matplotlib import — what ``allanrs-cli analyze`` writes as allan.png); any other
    extension is drawn by matplotlib.

    >>> import allanrs as ar, pathlib, tempfile
    >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-5}, 100.0, 600.0, seed=1)
    >>> res = ar.adev(x, 100.0, axes=["gyro_x"], units=["rad/s"])
    >>> png = pathlib.Path(tempfile.mkdtemp()) / "allan.png"
    >>> ar.analysis.save_figure(res, ar.analysis.analyze_axes(res), png)
    >>> png.read_bytes()[:4]
    b'\\x89PNG'
    """
    from . import _report_figure as rf

    fig = rf.spec(result, analyses)
    if str(path).lower().endswith(".png"):
        rf.save_png(fig, path)
    else:
        rf.draw_matplotlib(fig, path)
