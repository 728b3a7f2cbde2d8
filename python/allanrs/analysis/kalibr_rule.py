"""Kalibr values of a whole recording: which model each axis's N and K come from, the rms per
sensor, and the warnings that teach (the field names and units are :mod:`allanrs.model.kalibr`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..diagnose import term_evidence
from ..exceptions import AllanError
from ..model import NoiseModel
from ..model import kalibr as kalibr_format
from ..result import AllanResult
from .pipeline import AxisAnalysis, human_duration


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
        bounded = [x for x in axes if per_axis[x]["K_upper_bound"]]
        if bounded:
            warnings.append(k_not_resolved(bounded, result))
    out["warnings"] = warnings
    return out


def k_not_resolved(axes: Sequence[str], result: AllanResult) -> str:
    """Teach what to do when K is not resolved: its +1/2 slope only shows at τ beyond the longest
    usable τ (about L/4), and that grows only with the recording length."""
    have = result.n_samples / result.fs
    return (
        f"K (rate random walk) not resolved on {', '.join(axes)}: no +1/2 region up to the longest "
        f"τ = {result.tau[-1]:.4g} s of this {human_duration(have)} recording, so the value used is "
        f"K's 1σ upper bound; record at least {human_duration(4 * have)} (the longest usable τ grows "
        "with the length) to measure it"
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
