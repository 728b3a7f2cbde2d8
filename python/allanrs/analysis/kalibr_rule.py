"""Kalibr values of a whole recording: which model each axis's N and K come from, the rms per
sensor, and the warnings that teach (the field names and units are :mod:`allanrs.model.kalibr`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..diagnose import term_evidence
from ..exceptions import AllanError
from ..model import NoiseModel, record_length
from ..model import kalibr as kalibr_format
from ..result import AllanResult
from .pipeline import AxisAnalysis, human_duration

#: A written N or K whose relative one-sigma uncertainty exceeds this is not a measurement: at
#: σ/value > 0.5 the value is less than 2σ from zero, so the curve does not tell it from zero at
#: about 95 % confidence (docs/cli.md, "Values the curve does not resolve").
REL_SIGMA_LIMIT = 0.5


def white_density(m: NoiseModel) -> tuple[float, float, str]:
    """White-noise density N of a model (input unit·√s), its σ and where it comes from: the
    ``white`` term and any band-limited white (short Gauss–Markov) in quadrature
    (:meth:`allanrs.NoiseModel.white_level`).

    >>> import allanrs as ar
    >>> m = ar.NoiseModel(["white", "rrw"], params={"white": 2e-4, "rrw": 2e-5})
    >>> ar.analysis.white_density(m)[::2]
    (0.0002, 'white')
    """
    w = m.white_level()
    return w.density, w.sigma, w.source


def kalibr_model(a: AxisAnalysis, result: AllanResult) -> tuple[NoiseModel, str]:
    """The model Kalibr's N and K are read from, and why.

    Kalibr's model has no bias-instability term. When the final model carries a flicker term
    that the data do not support — refitting without it, the diagnosis would not add it back
    (:func:`allanrs.diagnose.term_evidence`: the same IC rule that adds terms) — N and K come
    from that refit: an unsupported term fitted above zero trades off against K (they share the
    τ range around the ADEV minimum) and biases K low. Otherwise the final model is used.
    """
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
        k_why = _k_reasons(a, k, k_sig, k_bound)
        n_rel = n_sig / n if n > 0 else math.inf
        per_axis[a.axis] = {
            "unit": a.unit,
            "N": n,
            "N_sigma": n_sig,
            "N_from": n_from,
            "K": k,
            "K_sigma": k_sig,
            "K_upper_bound": k_bound,
            "K_relative_sigma": k_sig / k if k > 0 and math.isfinite(k_sig) else None,
            "K_resolved": not k_why,
            "K_not_resolved": k_why,
            "K_record_needed_s": _record_needed(a, m, result) if k_why else None,
            "N_relative_sigma": n_rel if math.isfinite(n_rel) else None,
            "N_resolved": n_rel <= REL_SIGMA_LIMIT,
            "B": float(a.final.params.get("flicker", 0.0)),
            "terms": a.final.terms,
            "kalibr_model": k_model,
            "flicker": _flicker_use(a.final, k_model),
            "consistent": a.final_comparison.consistent,
            "p_value": a.final_comparison.p_value,
        }
    out: dict[str, Any] = {
        "method": "weighted fit of the diagnosed noise model (allanrs.fit + compare/suggest); "
        + flicker_sentence(per_axis),
        "axes": per_axis,
    }
    for unit, sensor in kalibr_format.SENSORS.items():
        axes = [ax for ax, v in per_axis.items() if v["unit"] == unit]
        if not axes:
            continue
        out[f"{sensor}_noise_density"] = float(np.sqrt(np.mean([per_axis[x]["N"] ** 2 for x in axes])))
        out[f"{sensor}_random_walk"] = float(np.sqrt(np.mean([per_axis[x]["K"] ** 2 for x in axes])))
        out[f"{sensor}_noise_density_max"] = max(per_axis[x]["N"] for x in axes)
        out[f"{sensor}_random_walk_max"] = max(per_axis[x]["K"] for x in axes)
        if any(not per_axis[x]["K_resolved"] for x in axes):
            warnings.append(k_not_resolved({x: per_axis[x] for x in axes}, result))
        if any(not per_axis[x]["N_resolved"] for x in axes):
            warnings.append(n_not_resolved({x: per_axis[x] for x in axes}))
    out["warnings"] = warnings
    return out


def _k_reasons(a: AxisAnalysis, k: float, k_sig: float, bound: bool) -> list[str]:
    """Why the K written for ``a`` is not a measurement (empty when it is): fitted at zero (its
    1σ upper bound is written), the final model's rrw never dominates over the fitted τ (the
    summary's ``not resolved: rrw``), or its relative 1σ above :data:`REL_SIGMA_LIMIT`."""
    out = []
    if bound:
        out.append("fitted at zero, its 1σ upper bound written")
    for lo in a.left_out:
        if lo.term == "rrw":
            where = f" (τ ≈ {lo.tau_needed:.3g} s)" if math.isfinite(lo.tau_needed) else ""
            out.append(f"the curve ends before the τ where rrw dominates{where}")
    if not bound and k > 0 and math.isfinite(k_sig) and k_sig / k > REL_SIGMA_LIMIT:
        out.append(f"1σ {100 * k_sig / k:.0f} % of the value")
    elif not bound and not math.isfinite(k_sig):
        out.append("no uncertainty")
    return out


def _record_needed(a: AxisAnalysis, m: NoiseModel, result: AllanResult) -> float | None:
    """Record length (s) at which K's 1σ falls to :data:`REL_SIGMA_LIMIT` of its value
    (:func:`allanrs.model.record_length` on the model K was read from), or at which rrw shows
    (the summary's ``not resolved`` length), whichever is longer; None when neither is known."""
    need = [lo.record_needed for lo in a.left_out if lo.term == "rrw" and math.isfinite(lo.record_needed)]
    try:
        rows = record_length(
            m, fs=result.fs, duration=result.n_samples / result.fs, target=REL_SIGMA_LIMIT, terms=("rrw",)
        )
    except AllanError:
        rows = []
    need += [r.needed_s for r in rows if math.isfinite(r.needed_s)]
    return max(need) if need else None


def k_not_resolved(per_axis: dict[str, dict[str, Any]], result: AllanResult) -> str:
    """One sentence for one sensor: the axes whose written K is not a measurement, why (per axis)
    and how long a record would measure it (K's 1σ under :data:`REL_SIGMA_LIMIT`)."""
    have = result.n_samples / result.fs
    bad = {ax: v for ax, v in per_axis.items() if not v["K_resolved"]}
    why = "; ".join(f"{ax} K = {v['K']:.3g}: {', '.join(v['K_not_resolved'])}" for ax, v in bad.items())
    # a length the planner finds within this record (its model's curve is smoother than the data)
    # is no advice: only a longer one is quoted
    need = [x for v in bad.values() if (x := v["K_record_needed_s"]) is not None and x > have]
    rec = (
        f"record at least {human_duration(max(need))} to measure it (1σ under {100 * REL_SIGMA_LIMIT:.0f} %)"
        if need
        else "a longer record would measure it"
    )
    return (
        f"K (rate random walk) not resolved on {', '.join(bad)} by this {human_duration(have)} recording "
        f"(longest τ = {result.tau[-1]:.4g} s): {why}; the K written is not a measurement — {rec}"
    )


def n_not_resolved(per_axis: dict[str, dict[str, Any]]) -> str:
    """One sentence for one sensor: the axes whose written N has a relative 1σ above
    :data:`REL_SIGMA_LIMIT`."""
    bad = {ax: v for ax, v in per_axis.items() if not v["N_resolved"]}
    why = "; ".join(
        f"{ax} N = {v['N']:.3g} ± {v['N_sigma']:.2g}"
        + (f" ({100 * r:.0f} %)" if (r := v["N_relative_sigma"]) else "")
        for ax, v in bad.items()
    )
    return (
        f"N (white noise density) not resolved on {', '.join(bad)}: {why}, 1σ above "
        f"{100 * REL_SIGMA_LIMIT:.0f} % of the value; the N written is not a measurement"
    )


def _flicker_use(final: NoiseModel, k_model: str) -> str:
    """What became of the final model's flicker term for Kalibr (see :func:`kalibr_model`):
    ``"none"`` (not in the model), ``"zero"`` (fitted at zero), ``"dropped"`` (not supported: N
    and K from the refit without it), ``"kept"`` (supported) or ``"kept_refit_failed"``."""
    if "flicker" not in final.term_names:
        return "none"
    if final.params.get("flicker", 0.0) <= 0.0:
        return "zero"
    if "flicker not supported" in k_model:
        return "dropped"
    return "kept_refit_failed" if "refit without flicker failed" in k_model else "kept"


_FLICKER_WORDS = {
    "dropped": "dropped as not supported by the data (N, K from the refit without it) on",
    "kept": "kept as supported by the data on",
    "kept_refit_failed": "kept (the refit without it failed) on",
    "zero": "fitted at zero on",
    "none": "not in the model of",
}


def flicker_sentence(per_axis: dict[str, dict[str, Any]]) -> str:
    """What was done with the flicker term on each axis, in one clause (Kalibr has no flicker
    term; :func:`kalibr_model`).

    >>> use = {"x": {"flicker": "dropped"}, "y": {"flicker": "kept"}, "z": {"flicker": "dropped"}}
    >>> for part in flicker_sentence(use).split("; "):
    ...     print(part)
    flicker (Kalibr has none) dropped as not supported by the data (N, K from the refit without it) on x, z
    kept as supported by the data on y
    """
    groups: dict[str, list[str]] = {}
    for ax, v in per_axis.items():
        groups.setdefault(v["flicker"], []).append(ax)
    parts = [f"{_FLICKER_WORDS[k]} {', '.join(groups[k])}" for k in _FLICKER_WORDS if k in groups]
    return "flicker (Kalibr has none) " + "; ".join(parts) if parts else "no axis"
